"""Ball detection in images, and the projection of rendered detections back onto the ground."""

from __future__ import annotations

import math

import cv2
import mujoco
import numpy as np
import pytest

from wbc_kick.errors import UnknownNameError
from wbc_kick.model.frames import support_from_world, transform_point
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.perception.camera import CameraConfig, CameraRenderer, optical_pose
from wbc_kick.perception.camera_observer import MeasuredKinematics, locate_ball
from wbc_kick.perception.detection import MIN_CONFIDENCE, detect_ball
from wbc_kick.perception.head import aim, limits_for_yaw
from wbc_kick.sim.world import SimConfig, Simulation

ORANGE_RGB = (255, 115, 13)
CARPET_RGB = (38, 120, 48)

# ---------------------------------------------------------------- synthetic images


def _disc_image(u: float, v: float, radius: float, size: tuple[int, int] = (240, 320)) -> np.ndarray:
    image = np.zeros((*size, 3), dtype=np.uint8)
    image[:] = CARPET_RGB
    cv2.circle(image, (round(u * 16), round(v * 16)), round(radius * 16), ORANGE_RGB, cv2.FILLED, cv2.LINE_8, 4)
    return image


def test_whole_disc_is_found_to_a_fraction_of_a_pixel() -> None:
    detection = detect_ball(_disc_image(150.3, 100.7, 12.0), "orange")
    assert detection is not None and not detection.clipped
    assert abs(detection.u - 150.3) < 0.1 and abs(detection.v - 100.7) < 0.1
    assert abs(detection.radius - 12.0) < 0.5
    assert detection.confidence > 0.9


@pytest.mark.parametrize("u, v", [(3.0, 120.0), (316.0, 60.0), (160.0, 2.0), (100.0, 236.0)])
def test_disc_cut_by_the_border_is_fitted_and_less_confident(u: float, v: float) -> None:
    whole = detect_ball(_disc_image(160.0, 120.0, 15.0), "orange")
    clipped = detect_ball(_disc_image(u, v, 15.0), "orange")
    assert whole is not None and clipped is not None
    assert clipped.clipped
    assert math.hypot(clipped.u - u, clipped.v - v) < 1.0
    assert abs(clipped.radius - 15.0) < 1.0
    assert MIN_CONFIDENCE <= clipped.confidence < whole.confidence


def test_disc_partly_hidden_by_an_object_keeps_its_centre() -> None:
    image = _disc_image(160.0, 120.0, 15.0)
    image[120:, 150:200] = (200, 200, 205)  # a grey box over a quarter of the ball
    detection = detect_ball(image, "orange")
    assert detection is not None
    assert math.hypot(detection.u - 160.0, detection.v - 120.0) < 1.0
    assert abs(detection.radius - 15.0) < 1.0


def _full_image_confidence(blob: np.ndarray, u: float, v: float, radius: float) -> float:
    """The confidence counted in the whole image (what the detector's window must reproduce)."""
    disc = np.zeros_like(blob)
    cv2.circle(disc, (round(u * 16), round(v * 16)), round((radius - 0.5) * 16), 255, cv2.FILLED, cv2.LINE_8, 4)
    inside, union = cv2.countNonZero(disc), cv2.countNonZero(cv2.bitwise_or(disc, blob))
    iou = cv2.countNonZero(cv2.bitwise_and(disc, blob)) / union
    return float(np.clip(iou * min(1.0, inside / (np.pi * radius**2)), 0.0, 1.0))


@pytest.mark.parametrize("u, v, radius", [(150.3, 100.7, 12.0), (2.4, 120.2, 15.0), (318.6, 3.1, 20.0),
                                          (160.0, 238.5, 30.0), (-6.0, 50.0, 14.0), (330.0, 250.0, 25.0)])
def test_windowed_confidence_matches_the_whole_image(u: float, v: float, radius: float) -> None:
    """Blob and disc are compared in a window around them: the same number as in the whole image,
    for discs inside, cut by the border, and centred outside the image."""
    from wbc_kick.perception.detection import _confidence, _Window

    blob = np.zeros((240, 320), dtype=np.uint8)
    cv2.circle(blob, (round(150.0 * 16), round(100.0 * 16)), round(12.0 * 16), 255, cv2.FILLED, cv2.LINE_8, 4)
    rows, columns = np.nonzero(blob)
    top, left = int(rows.min()), int(columns.min())
    window = _Window(blob[top:rows.max() + 1, left:columns.max() + 1], left, top, blob.shape)
    assert _confidence(window, u, v, radius) == _full_image_confidence(blob, u, v, radius)


def test_no_ball_no_detection() -> None:
    image = np.zeros((240, 320, 3), dtype=np.uint8)
    image[:] = CARPET_RGB
    assert detect_ball(image, "orange") is None
    assert detect_ball(image, "spl") is None
    assert detect_ball(np.zeros((240, 320), dtype=np.uint8), "orange") is None  # not RGB
    assert detect_ball(np.zeros((0, 0, 3), dtype=np.uint8), "orange") is None


def test_unknown_ball_name_is_an_error() -> None:
    with pytest.raises(UnknownNameError, match="orange"):
        detect_ball(_disc_image(100.0, 100.0, 10.0), "tennis")


# ---------------------------------------------------------------- rendered images


class _Scene:
    """A standing robot with a ball, its renderer, and the measured kinematics."""

    def __init__(self, ball: str) -> None:
        self.sim = Simulation(SimConfig(ball=ball))
        self.renderer = CameraRenderer(self.sim, CameraConfig())
        self.kinematics = MeasuredKinematics(NaoKinematics())
        self.ball = ball

    def place(self, ball_sup: np.ndarray, camera: str, offset: tuple[float, float]) -> None:
        """Ball at ``ball_sup`` (Σ_sup of the right sole); head aimed with ``camera`` plus an offset."""
        sim = self.sim
        sim.reset()
        to_world = support_from_world(*sim.sole_pose("right")).inverse()
        sim.set_ball(transform_point(to_world, ball_sup))
        rotation, position = sim.torso_pose()
        yaw, pitch = aim(rotation.T @ (sim.ball_position() - position), camera)
        yaw += offset[0]
        low, high = limits_for_yaw(yaw)
        pitch = min(max(pitch + offset[1], low), high)
        sim.data.qpos[sim.model.joint("HeadYaw").qposadr[0]] = yaw
        sim.data.qpos[sim.model.joint("HeadPitch").qposadr[0]] = pitch
        mujoco.mj_forward(sim.model, sim.data)

    def locate(self, camera: str) -> tuple[np.ndarray | None, float]:
        """Projected ball (x, y) and the relative range disagreement, from measured kinematics."""
        detection = detect_ball(self.renderer.render(camera), self.ball)
        if detection is None:
            return None, math.nan
        reading = self.sim.read_sensors()
        poses = self.kinematics.poses(reading.joint_positions, reading.imu_orientation, "right")
        sighting = locate_ball(detection, optical_pose(poses.cameras[camera]), self.renderer.intrinsics(camera),
                               self.sim.ball.radius, 0.5)
        assert sighting is not None
        return sighting.position, abs(sighting.range_size / sighting.range_ray - 1.0)

    def close(self) -> None:
        self.renderer.close()


# Ball (x, y) in Σ_sup [m], head offset from aiming straight at it (yaw, pitch) [rad]. Near balls
# far to the side are hidden behind the hanging arms, so the near ones are in front of the feet.
ROUND_TRIP_CASES = [
    ((0.15, 0.05), (0.0, 0.0)),
    ((0.18, 0.10), (0.15, 0.05)),
    ((0.25, -0.05), (-0.2, -0.1)),
    ((0.30, 0.15), (0.1, 0.12)),
    ((0.40, -0.05), (-0.3, 0.0)),
    ((0.45, 0.20), (0.0, -0.15)),
    ((0.50, 0.00), (0.25, 0.1)),
]


@pytest.fixture(scope="module", params=["orange", "spl"])
def scene(request: pytest.FixtureRequest) -> _Scene:
    s = _Scene(request.param)
    yield s
    s.close()


@pytest.mark.parametrize("ball_xy, offset", ROUND_TRIP_CASES)
def test_rendered_ball_projects_back_within_2_mm(scene: _Scene, ball_xy: tuple[float, float],
                                                 offset: tuple[float, float]) -> None:
    radius = scene.sim.ball.radius
    truth = np.array([*ball_xy, radius])
    scene.place(truth, "CameraBottom", offset)
    position, disagreement = scene.locate("CameraBottom")
    assert position is not None, "ball not detected"
    assert np.linalg.norm(position - truth[:2]) < 0.002
    assert disagreement < 0.15


def test_far_ball_in_the_top_camera(scene: _Scene) -> None:
    truth = np.array([1.2, 0.2, scene.sim.ball.radius])
    scene.place(truth, "CameraTop", (0.05, 0.03))
    position, disagreement = scene.locate("CameraTop")
    assert position is not None
    assert np.linalg.norm(position - truth[:2]) < 0.02  # 1 px ≈ 1.3 cm along the ground here
    assert disagreement < 0.3


def test_orange_detector_ignores_the_spl_ball() -> None:
    s = _Scene("spl")
    try:
        s.place(np.array([0.25, 0.0, s.sim.ball.radius]), "CameraBottom", (0.0, 0.0))
        image = s.renderer.render("CameraBottom")
        assert detect_ball(image, "spl") is not None
        assert detect_ball(image, "orange") is None
    finally:
        s.close()
