"""Visual feedback: the ball seen by NAO's head cameras, tracked in Σ_sup (a ``BallObserver``).

Per frame (``rate_hz``; rendered when the reading's time reaches the next frame time):

1. expose the chosen camera's frame (:class:`~wbc_kick.perception.camera.CameraRenderer`); a frame may
   drop out. It is developed when its detection is due, so the rasteriser draws it meanwhile;
2. detect the ball (:func:`~wbc_kick.perception.detection.detect_ball`), add the pixel noise;
3. after the latency, project it: the camera pose comes from the MEASURED kinematics of the
   capture instant only, the encoders rooted at the support sole and tilted by the IMU like
   :func:`wbc_kick.control.stabilizer.measured_com`; the ray to the sphere's centre meets the plane
   z = r_b; the range along that ray must agree within 30 % with the range from the apparent
   size, r_b / sin α;
4. fuse it at its capture time in the Kalman filter (:mod:`wbc_kick.perception.ball_filter`), whose output
   is predicted to the current time.

The head controller (:mod:`wbc_kick.perception.head`) aims the camera at the estimate; a session copies
:meth:`CameraObserver.head_target` into ``KickController.head_target``. Nothing here reads the
simulator's ground truth except the rendered image.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import cv2
import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.control.stabilizer import measured_com
from wbc_kick.errors import ConfigError
from wbc_kick.geometry import yaw_rotation
from wbc_kick.model.balls import get_ball
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import BallEstimate, SensorReading
from wbc_kick.model.stance import check_foot, root_at_sole
from wbc_kick.perception.ball_filter import BallFilterConfig, BallKalmanFilter
from wbc_kick.perception.camera import (
    CAMERA_NAMES,
    CameraConfig,
    CameraIntrinsics,
    CameraRenderer,
    ImageArray,
    intersect_height,
    optical_pose,
    other_camera,
    project_points,
    sphere_ray,
)
from wbc_kick.perception.detection import Detection, detect_ball
from wbc_kick.perception.head import HeadConfig, HeadController
from wbc_kick.sim.world import Simulation

#: Pixel error of rendering + circle fit, added to the configured pixel noise [px].
DETECTION_NOISE_PX = 0.3
#: Largest relative disagreement of the ray range and the apparent-size range.
MAX_RANGE_DISAGREEMENT = 0.3
#: Step of the finite differences that propagate pixel noise to the ground [px].
_PIXEL_STEP = 0.5
#: Smallest measurement variance [m²] (keeps R positive definite straight below the camera).
_MIN_VARIANCE = 1e-8


@dataclass(frozen=True)
class MeasuredPoses:
    """Poses in the gravity-aligned Σ_sup from encoders + IMU: torso and camera link frames."""

    torso: pin.SE3
    cameras: dict[str, pin.SE3]


class MeasuredKinematics:
    """Torso and camera poses in Σ_sup from a sensor reading, never from ground truth."""

    def __init__(self, kin: NaoKinematics) -> None:
        self.kin = kin
        self._data = kin.model.createData()
        self._camera_frames = {c: kin.frame_id(f"{c}_frame") for c in CAMERA_NAMES}

    def poses(self, joint_positions: FloatArray, imu_quaternion: FloatArray, support: str) -> MeasuredPoses:
        """Encoder kinematics rooted at the ``support`` sole, rotated by the IMU's tilt about it."""
        tilted, torso = self._tilted_torso(joint_positions, imu_quaternion, support)
        # Only the two camera frames are placed (the same numbers as placing all ~100 frames).
        model, data = self.kin.model, self._data
        cameras = {c: tilted * pin.updateFramePlacement(model, data, fid) for c, fid in self._camera_frames.items()}
        return MeasuredPoses(tilted * torso, cameras)

    def torso(self, joint_positions: FloatArray, imu_quaternion: FloatArray, support: str) -> pin.SE3:
        """The torso pose of :meth:`poses` alone (no camera frame placed: the head control's every-tick need)."""
        tilted, torso = self._tilted_torso(joint_positions, imu_quaternion, support)
        return tilted * torso

    def _tilted_torso(self, joint_positions: FloatArray, imu_quaternion: FloatArray,
                      support: str) -> tuple[pin.SE3, pin.SE3]:
        """(the IMU's tilt about the support sole, the encoder torso pose rooted at the sole); the joint
        placements of ``self._data`` are left at that configuration."""
        q = root_at_sole(self.kin, self.kin.q_from_naoqi(joint_positions), support)
        pin.forwardKinematics(self.kin.model, self._data, q)
        torso = self._data.oMi[1]
        # measured_com is p ↦ tilt · p; applied to the identity it yields the tilt itself.
        tilt = measured_com(np.eye(3), torso.rotation, imu_quaternion)
        return pin.SE3(tilt, np.zeros(3)), torso


@dataclass(frozen=True)
class BallSighting:
    """A detection projected onto the ball-centre plane z = r_b of the frame of the camera pose.

    Attributes:
        position: ball centre (x, y) [m].
        covariance: 2×2 covariance of ``position`` [m²], the pixel noise propagated.
        range_ray: camera → ball centre along the ray [m].
        range_size: the same from the apparent size, r_b / sin α [m].
    """

    position: FloatArray
    covariance: FloatArray
    range_ray: float
    range_size: float

    @property
    def plausible(self) -> bool:
        """The two ranges agree within :data:`MAX_RANGE_DISAGREEMENT`."""
        return abs(self.range_size - self.range_ray) <= MAX_RANGE_DISAGREEMENT * self.range_ray


def locate_ball(detection: Detection, optical: pin.SE3, intrinsics: CameraIntrinsics, ball_radius: float,
                pixel_sigma: float) -> BallSighting | None:
    """Project a detection: the ray to the sphere's centre meets the plane z = ``ball_radius``.

    ``optical`` is the optical frame's pose in the target frame (z up), ``pixel_sigma`` the
    detection's standard deviation [px] (scaled up by 1/confidence). The covariance is
    σ² J Jᵀ with J = ∂(x, y)/∂(u, v) by finite differences of the ground intersection (it grows
    roughly with the squared distance). None when the ray does not reach the plane.
    """
    d = detection
    ray, alpha = sphere_ray(intrinsics, d.u, d.v, d.radius)
    origin = optical.translation
    hit = intersect_height(origin, optical.rotation @ ray, ball_radius)
    if hit is None or not alpha > 0.0:
        return None
    pixels = np.array([[d.u, d.v], [d.u + _PIXEL_STEP, d.v], [d.u, d.v + _PIXEL_STEP]])
    hits = [intersect_height(origin, optical.rotation @ r, ball_radius) for r in intrinsics.rays(pixels)]
    if any(h is None for h in hits):
        return None
    base, du, dv = (np.asarray(h)[:2] for h in hits if h is not None)
    jacobian = np.column_stack([du - base, dv - base]) / _PIXEL_STEP
    sigma2 = pixel_sigma**2 / max(d.confidence, 0.1)
    covariance = sigma2 * jacobian @ jacobian.T + _MIN_VARIANCE * np.eye(2)
    return BallSighting(np.asarray(hit[:2]), covariance, float(np.linalg.norm(hit - origin)),
                        ball_radius / math.sin(alpha))


@dataclass(frozen=True)
class _Pending:
    """A detection waiting for its latency to pass, with the kinematics of its capture."""

    capture_time: float
    release_time: float
    camera: str
    detection: Detection
    joint_positions: FloatArray
    imu_quaternion: FloatArray


@dataclass(frozen=True)
class _Exposure:
    """A frame handed to the rasteriser and not yet developed: what its detection needs."""

    reading: SensorReading
    support: str
    camera: str
    qpos: FloatArray
    noise: FloatArray


@dataclass
class VisionStats:
    """Counters of the camera pipeline."""

    frames_captured: int = 0
    frames_dropped: int = 0
    frames_processed: int = 0
    detections_missed: int = 0
    detections_rejected: int = 0
    measurements_gated: int = 0
    errors: int = 0
    frames_per_camera: dict[str, int] = field(default_factory=lambda: dict.fromkeys(CAMERA_NAMES, 0))


class CameraObserver:
    """The ball from NAO's cameras (implements :class:`wbc_kick.perception.ground_truth.BallObserver`).

    Args:
        sim: the simulation to render (its ``qpos`` poses the scene; nothing else is read).
        kin: the controller's kinematic model (the measured camera pose).
        ball_name: which ball to look for (must be the simulated one).
        config: the camera.
        filter_config: the Kalman filter (``lost_timeout_s``...).
        head_config: the head controller.
        keep_frames: keep :attr:`last_frame`, the last image with the detection and estimate drawn.
    """

    def __init__(self, sim: Simulation, kin: NaoKinematics, ball_name: str, config: CameraConfig | None = None,
                 filter_config: BallFilterConfig | None = None, head_config: HeadConfig | None = None,
                 keep_frames: bool = False) -> None:
        self.ball = get_ball(ball_name)
        if ball_name != sim.config.ball:
            raise ConfigError(f"the observer looks for ball {ball_name!r} but the simulation has "
                              f"{sim.config.ball!r}; pass the simulated ball's name")
        self.config = config or CameraConfig()
        self.renderer = CameraRenderer(sim, self.config)
        self.kinematics = MeasuredKinematics(kin)
        self.filter = BallKalmanFilter(filter_config)
        self.head = HeadController(head_config, self.config.camera)
        self.keep_frames = keep_frames
        self.last_frame: ImageArray | None = None
        self.last_detection: Detection | None = None
        self.last_error: str | None = None
        self._stats = VisionStats()
        self._rng = np.random.default_rng(self.config.seed)
        self._pending: deque[_Pending] = deque()
        self._exposure: _Exposure | None = None
        self._next_frame: float | None = None
        self._support: str | None = None

    # ---------------------------------------------------------------- public

    @property
    def stats(self) -> VisionStats:
        """The pipeline's counters, the frame in flight developed and counted first."""
        self._develop()
        return self._stats

    @property
    def frames_processed(self) -> int:
        """Frames rendered and searched for the ball (dropped frames excluded)."""
        return self.stats.frames_processed

    @property
    def detections_missed(self) -> int:
        """Processed frames in which no ball was found."""
        return self.stats.detections_missed

    def head_target(self) -> tuple[float, float]:
        """(HeadYaw, HeadPitch) [rad] that keep the ball in view, within the head limits."""
        return self.head.target

    def observe(self, reading: SensorReading, support: str) -> BallEstimate:
        """The ball in Σ_sup of ``support`` at ``reading.time``; never raises, never NaN."""
        try:
            check_foot(support)
            return self._observe(reading, support)
        except Exception as exc:  # the control loop must go on; the error is counted and kept
            self._count_error(exc)
            return self._estimate(reading.time if math.isfinite(reading.time) else 0.0)

    def close(self) -> None:
        """Develop the frame in flight (the counters include it, as a frame processed at capture
        would be), then free the renderer."""
        self._develop()
        self.renderer.close()

    def _count_error(self, exc: Exception) -> None:
        self._stats.errors += 1
        self.last_error = f"{type(exc).__name__}: {exc}"

    # ---------------------------------------------------------------- pipeline

    def _observe(self, reading: SensorReading, support: str) -> BallEstimate:
        now = reading.time
        if self._support is not None and support != self._support:
            self._change_support(reading, self._support, support)
        self._support = support
        if self._next_frame is None:
            self._next_frame = now
        if now >= self._next_frame - 1e-9:
            self._next_frame += self.config.period_s
            if self._next_frame <= now:  # fell behind (a jump in time): restart the frame clock
                self._next_frame = now + self.config.period_s
            self._capture(reading, support)
        if self._exposure is not None and self._exposure.reading.time + self.config.latency_s <= now + 1e-9:
            self._develop()
        while self._pending and self._pending[0].release_time <= now + 1e-9:
            self._fuse(self._pending.popleft(), support)
        estimate = self._estimate(now)
        self._point_head(now, reading, support, estimate)
        return estimate

    def _change_support(self, reading: SensorReading, old: str, new: str) -> None:
        """Re-express the track in Σ_sup of the new support foot (both soles from the encoders now)."""
        torso_old = self.kinematics.torso(reading.joint_positions, reading.imu_orientation, old)
        torso_new = self.kinematics.torso(reading.joint_positions, reading.imu_orientation, new)
        new_from_old = torso_new * torso_old.inverse()
        yaw = math.atan2(new_from_old.rotation[1, 0], new_from_old.rotation[0, 0])
        self.filter.change_frame(yaw_rotation(yaw)[:2, :2], np.asarray(new_from_old.translation[:2]))

    def _capture(self, reading: SensorReading, support: str) -> None:
        """Take one frame: dropout, then expose it; it is developed when its detection is due.

        While the rasteriser draws the frame the control tick and the physics go on: the
        detection waits out its latency anyway, and the image depends only on the ``qpos`` it
        was exposed at, so developing it later gives the same pixels. With no latency (or
        ``keep_frames``) it is developed at once.
        """
        s = self._stats
        s.frames_captured += 1
        dropped = self._rng.random() < self.config.dropout_probability
        noise = self._rng.normal(0.0, self.config.pixel_noise_px, 3)
        if dropped:
            s.frames_dropped += 1
            return
        self._develop()  # one frame in flight: the renderer's buffer is reused
        qpos = self.renderer.sim.data.qpos.copy()
        camera = self.head.camera
        self.renderer.expose(camera, qpos)
        self._exposure = _Exposure(reading, support, camera, qpos, noise)
        if self.keep_frames or self.config.latency_s <= 0.0:
            self._develop()

    def _develop(self) -> None:
        """Detect the ball in the frame in flight (falling back to the other camera) and queue the
        detection for its release time; never raises (an error is counted)."""
        exposure, self._exposure = self._exposure, None
        if exposure is None:
            return
        try:
            self._detect(exposure)
        except Exception as exc:  # called from the stats too: the pipeline must go on
            self._count_error(exc)

    def _detect(self, exposure: _Exposure) -> None:
        s, reading, camera = self._stats, exposure.reading, exposure.camera
        image = self.renderer.develop()
        detection = detect_ball(image, self.ball.name)
        if detection is None and self.config.camera == "auto":
            camera = other_camera(camera)
            image = self.renderer.render(camera, exposure.qpos)
            detection = detect_ball(image, self.ball.name)
        s.frames_processed += 1
        s.frames_per_camera[camera] += 1
        self.last_detection = detection
        if detection is None:
            s.detections_missed += 1
        else:
            noise = exposure.noise
            noisy = Detection(detection.u + noise[0], detection.v + noise[1], max(detection.radius + noise[2], 0.5),
                              detection.confidence, detection.clipped)
            self._pending.append(_Pending(reading.time, reading.time + self.config.latency_s, camera, noisy,
                                          np.array(reading.joint_positions, dtype=float),
                                          np.array(reading.imu_orientation, dtype=float)))
        if self.keep_frames:
            self.last_frame = self._annotate(image, camera, detection, reading, exposure.support)

    def _fuse(self, item: _Pending, support: str) -> None:
        measurement = self._measure(item, support)
        if measurement is None:
            self._stats.detections_rejected += 1
            return
        status = self.filter.update(item.capture_time, *measurement)
        if status == "gated":
            self._stats.measurements_gated += 1

    def _measure(self, item: _Pending, support: str) -> tuple[FloatArray, FloatArray] | None:
        poses = self.kinematics.poses(item.joint_positions, item.imu_quaternion, support)
        located = locate_ball(item.detection, optical_pose(poses.cameras[item.camera]),
                              self.renderer.intrinsics(item.camera), self.ball.radius,
                              math.hypot(self.config.pixel_noise_px, DETECTION_NOISE_PX))
        return None if located is None or not located.plausible else (located.position, located.covariance)

    def _estimate(self, now: float) -> BallEstimate:
        r_b = self.ball.radius
        state, _ = self.filter.predict(now)
        if not (self.filter.initialized and np.all(np.isfinite(state))):
            if self.filter.initialized:
                self.filter.reset()
            return BallEstimate(np.zeros(3), np.zeros(3), False, math.inf)
        age = self.filter.age(now)
        return BallEstimate(np.array([state[0], state[1], r_b]), np.array([state[2], state[3], 0.0]),
                            not self.filter.lost(now), age)

    def _point_head(self, now: float, reading: SensorReading, support: str, estimate: BallEstimate) -> None:
        """Aim at the estimate while the track is recent, else at the search pose."""
        target = None
        recent = self.filter.initialized and self.filter.age(now) <= 2.0 * self.filter.config.lost_timeout_s
        if recent:
            torso = self.kinematics.torso(reading.joint_positions, reading.imu_orientation, support)
            target = np.asarray(torso.actInv(estimate.position))
        self.head.update(now, target)

    def _annotate(self, image: ImageArray, camera: str, detection: Detection | None, reading: SensorReading,
                  support: str) -> ImageArray:
        """The frame with the detection (green circle) and the filter's estimate (red cross)."""
        frame = np.ascontiguousarray(image.copy())
        if detection is not None:
            cv2.circle(frame, (round(detection.u), round(detection.v)), max(1, round(detection.radius)),
                       (0, 255, 0), 1)
        if self.filter.initialized:
            state, _ = self.filter.predict(reading.time)
            poses = self.kinematics.poses(reading.joint_positions, reading.imu_orientation, support)
            pixel = project_points(np.array([[state[0], state[1], self.ball.radius]]),
                                   optical_pose(poses.cameras[camera]), self.renderer.intrinsics(camera))[0]
            if np.all(np.isfinite(pixel)) and np.all(np.abs(pixel) < 1e4):
                cv2.drawMarker(frame, (round(pixel[0]), round(pixel[1])), (255, 0, 0), cv2.MARKER_CROSS, 10, 1)
        return frame
