"""Driving a simulated kick from a script: :class:`KickSession` (tick by tick) and :func:`run_kick`.

A session owns the simulation, the ball observer and the controller. Scripts can step it,
change the requested direction or move the ball mid-kick, withdraw the request, and read the
state. :func:`run_kick` runs one kick to the end and returns the result dictionary whose keys
are stable (they are the CLI's JSON).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

import formulations
from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.controller import KickController, Phase
from wbc_kick.errors import InvalidRequestError, UnknownNameError
from wbc_kick.geometry import direction_vector
from wbc_kick.model import nao_data as nd
from wbc_kick.model.balls import get_ball
from wbc_kick.model.frames import STAND_HALF_WIDTH, support_from_world, transform_point
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import BallObserver
from wbc_kick.model.stance import other_foot
from wbc_kick.model.support import SupportPolygon, transform_footprint
from wbc_kick.perception.camera import CameraConfig
from wbc_kick.perception.camera_observer import CameraObserver
from wbc_kick.perception.ground_truth import GroundTruthObserver
from wbc_kick.reach.grid import GRID_STAGES
from wbc_kick.reach.obstacle import START_CLEARANCE, Obstacle
from wbc_kick.reach.planner import load_grids, plan_kick
from wbc_kick.reach.request import KickRequest
from wbc_kick.session.metrics import ball_outcome
from wbc_kick.sim.mismatch import MismatchConfig, apply_mismatch, mismatch_preset
from wbc_kick.sim.recording import TrajectoryRecorder, VideoRecorder
from wbc_kick.sim.world import NoiseConfig, SensorReading, SimConfig, Simulation
from wbc_kick.stats import percentiles

#: Default ball: in front of the left foot, in Σ_sup of the right (support) foot [m].
DEFAULT_BALL_XY = (0.16, 0.10)
VISIONS = ("camera", "truth")
#: Longest time the camera may take to find the ball before the kick starts [s].
ACQUISITION_TIME = 1.0
#: After the kick the ball is tracked until it rests, at most this long after contact [s].
BALL_TRACK_TIME = 4.0
MAX_KICK_TIME = 12.0


@dataclass(frozen=True)
class KickSetup:
    """One kick's set-up.

    Attributes:
        ball_xy: ball centre x, y [m] in Σ_sup of the support foot (with foot "auto": in the stand
            frame midway between the soles).
        direction_deg: requested direction [deg], 0 = straight ahead, positive to the left.
        foot: kicking foot: "left", "right" or "auto".
        formulation: registered formulation name.
        mismatch: model-mismatch preset name, or a MismatchConfig.
        seed: seed of the sensor noise and of the model mismatch.
        ball: ball model name.
        noise: sensor noise.
        grid_stage: which committed reachable grids to use ("physical": verified in simulation,
            stage 2; "kinematic": stage 1).
        vision: "camera" (the robot's camera sees the ball) or "truth" (the simulator's ball).
        camera: camera settings when vision is "camera".
        obstacle: an opponent's leg standing on the floor, in the frame of ``ball_xy``, or None.
    """

    ball_xy: tuple[float, float] = DEFAULT_BALL_XY
    direction_deg: float = 0.0
    foot: str = "left"
    formulation: str = formulations.DEFAULT
    config: KickConfig = field(default_factory=KickConfig)
    mismatch: str | MismatchConfig = "none"
    seed: int = 0
    ball: str = "orange"
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    grid_stage: str = "physical"
    vision: str = "truth"
    camera: CameraConfig = field(default_factory=CameraConfig)
    obstacle: Obstacle | None = None

    def __post_init__(self) -> None:
        values = (*self.ball_xy, self.direction_deg)
        if len(self.ball_xy) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise InvalidRequestError(f"ball_xy must be two finite numbers and direction_deg finite, "
                                      f"got ball_xy={self.ball_xy!r}, direction_deg={self.direction_deg!r}")
        if self.foot not in ("left", "right", "auto"):
            raise InvalidRequestError(f"foot must be 'left', 'right' or 'auto', got {self.foot!r}")
        get_ball(self.ball)
        formulations.get(self.formulation)
        if isinstance(self.mismatch, str):
            mismatch_preset(self.mismatch)
        if self.vision not in VISIONS:
            raise UnknownNameError("vision", self.vision, VISIONS)
        if self.grid_stage not in GRID_STAGES:
            raise UnknownNameError("grid stage", self.grid_stage, GRID_STAGES)
        if self.obstacle is not None and not isinstance(self.obstacle, Obstacle):
            raise InvalidRequestError(f"obstacle must be a wbc_kick.reach.obstacle.Obstacle or None, "
                                      f"got {self.obstacle!r}")


class KickSession:
    """A simulated kick that a script steps tick by tick.

    Example::

        session = KickSession(KickSetup(ball_xy=(0.17, 0.1), direction_deg=-20))
        while not session.finished:
            session.step()
        print(session.result())
    """

    def __init__(self, setup: KickSetup | None = None, observer: BallObserver | None = None,
                 video: Path | None = None, trajectory: Path | None = None,
                 camera_video: Path | None = None) -> None:
        self.setup = setup or KickSetup()
        s = self.setup
        self.ball = get_ball(s.ball)
        self.sim = Simulation(SimConfig(ball=s.ball, seed=s.seed, noise=s.noise))
        mismatch = mismatch_preset(s.mismatch) if isinstance(s.mismatch, str) else s.mismatch
        apply_mismatch(self.sim.model, mismatch, seed=s.seed + 7919)
        self.kin = NaoKinematics()
        self.grids = load_grids(s.grid_stage)
        self.foot = self._choose_foot()
        self.support = other_foot(self.foot)
        # Σ_sup at the start, fixed in the world: the frame of the ball trace and the figures.
        rotation, position = self.sim.sole_pose(self.support)
        self.frame0 = pin.SE3(rotation, position)
        self._place_ball(self._ball_in_support())
        self.obstacle = self._obstacle_in_support()
        if self.obstacle is not None:
            world = transform_point(self.frame0, [self.obstacle.x, self.obstacle.y, 0.0])
            self.sim.place_obstacle(float(world[0]), float(world[1]), self.obstacle.radius)
        self.obstacle_clearance = math.inf
        prefix = ("l_ankle", "LTibia") if self.foot == "left" else ("r_ankle", "RTibia")
        model = self.sim.model
        self._kick_geoms = [g for g in range(model.ngeom) if (model.geom(g).name or "").startswith(prefix)]
        self.camera: CameraObserver | None = None
        if observer is None and s.vision == "camera":
            self.camera = CameraObserver(self.sim, self.kin, s.ball, s.camera, keep_frames=camera_video is not None)
            observer = self.camera
        self.observer = observer or GroundTruthObserver(self.sim)
        self.camera_video = camera_video
        self._camera_frames: list[Any] = []
        self.estimate_errors: list[float] = []
        self.controller = KickController(
            kin=self.kin, grids=self.grids, formulation=formulations.create(s.formulation), config=s.config,
            ball_radius=self.ball.radius, foot=self.foot, direction=direction_vector(s.direction_deg),
            dt=self.sim.config.control_dt, obstacle=self.obstacle)
        self.direction_deg = s.direction_deg
        self.reading: SensorReading = self.sim.read_sensors()
        self.acquired = self._acquire_ball()
        self.fell = False
        self.com_margin_min = math.inf
        self.trace_t: list[float] = []
        self.trace_ball: list[FloatArray] = []
        self.trace_speed: list[float] = []
        self.initial_ball = self.ball_position()
        self._rest_ticks = 0
        self._wall = 0.0
        self._push: tuple[float, FloatArray] | None = None
        self.recorder = TrajectoryRecorder() if trajectory is not None else None
        self.trajectory_path = trajectory
        self.video = VideoRecorder(self.sim, video) if video is not None else None

    # ------------------------------------------------------------------ set-up

    def _acquire_ball(self) -> bool:
        """Let the camera find the ball before the first controller tick (the head turns to it)."""
        if self.camera is None:
            return True
        head = [nd.ACTUATED_JOINT_NAMES.index("HeadYaw"), nd.ACTUATED_JOINT_NAMES.index("HeadPitch")]
        while self.sim.time < ACQUISITION_TIME:
            if self.camera.observe(self.reading, self.support).valid:
                return True
            command = self.sim.target.copy()
            command[head] = self.camera.head_target()
            self.reading = self.sim.step(command)
        return False

    def _choose_foot(self) -> str:
        s = self.setup
        if s.foot != "auto":
            return s.foot
        request = KickRequest.planar(*s.ball_xy, s.direction_deg, self.ball.radius, foot="auto")
        return plan_kick(request, self.grids, self.ball.radius, s.config.delta, toe_lift=s.config.toe_lift).foot

    def _stand_shift(self) -> float:
        """y [m] to add to a stand-frame point for Σ_sup (0 when the set-up is in Σ_sup)."""
        if self.setup.foot != "auto":
            return 0.0
        return STAND_HALF_WIDTH if self.support == "right" else -STAND_HALF_WIDTH

    def _ball_in_support(self) -> FloatArray:
        x, y = self.setup.ball_xy
        return np.array([x, y + self._stand_shift(), self.ball.radius])

    def _obstacle_in_support(self) -> Obstacle | None:
        o = self.setup.obstacle
        if o is None:
            return None
        obstacle = Obstacle(o.x, o.y + self._stand_shift(), o.radius)
        for side in ("left", "right"):  # the robot must not start standing in it
            sole = self.frame0.actInv(pin.SE3(*self.sim.sole_pose(side)))
            footprint = SupportPolygon.from_points(transform_footprint(side, sole.rotation, sole.translation))
            if footprint.signed_distance(np.array([obstacle.x, obstacle.y])) > -(obstacle.radius + START_CLEARANCE):
                raise InvalidRequestError(
                    f"the obstacle at ({o.x:g}, {o.y:g}) m, radius {o.radius:g} m, overlaps the {side} foot or is "
                    f"within {START_CLEARANCE * 1000:.0f} mm of it; place it clear of both feet")
        return obstacle

    def _track_obstacle_clearance(self) -> None:
        """Least distance [m] from the kicking foot and shank to the obstacle, so far."""
        m = self.sim.model
        obstacle = m.geom("obstacle").id
        fromto = np.zeros(6)
        for g in self._kick_geoms:
            distance = mujoco.mj_geomDistance(m, self.sim.data, g, obstacle, 0.5, fromto)
            self.obstacle_clearance = min(self.obstacle_clearance, float(distance))

    def _place_ball(self, point_sup: FloatArray, velocity_sup: FloatArray | None = None) -> None:
        world = transform_point(self.frame0, point_sup)
        velocity = None if velocity_sup is None else self.frame0.rotation @ np.asarray(velocity_sup, dtype=float)
        self.sim.set_ball(world, velocity)

    # ------------------------------------------------------------------ scripting

    @property
    def time(self) -> float:
        return self.sim.time

    @property
    def phase(self) -> str:
        return self.controller.phase.value

    @property
    def finished(self) -> bool:
        """True once the kick is done and the ball has rested (or been tracked long enough), or on a fall."""
        if self.fell or self.sim.time > MAX_KICK_TIME + BALL_TRACK_TIME:
            return True
        if self.controller.active:
            return False
        contact = self._contact_time()
        tracked_enough = not math.isnan(contact) and self.sim.time - contact > BALL_TRACK_TIME
        return self._rest_ticks >= 20 or tracked_enough

    def set_direction(self, direction_deg: float) -> None:
        """Request a new kick direction [deg] (takes effect next tick)."""
        if not math.isfinite(direction_deg):
            raise InvalidRequestError(f"direction must be a finite number of degrees, got {direction_deg!r}")
        self.direction_deg = float(direction_deg)
        self.controller.set_direction(direction_vector(direction_deg))

    def move_ball(self, xy: Sequence[float], velocity_xy: Sequence[float] | None = None) -> None:
        """Teleport the ball to x, y [m] in the start Σ_sup, optionally rolling at velocity [m/s]."""
        point = np.array([*xy, self.ball.radius], dtype=float)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            raise InvalidRequestError(f"ball position must be two finite numbers, got {xy!r}")
        velocity = None if velocity_xy is None else np.array([*velocity_xy, 0.0], dtype=float)
        self._place_ball(point, velocity)

    def push(self, impulse_ns: ArrayLike, duration_s: float = 0.05) -> None:
        """Push the torso from now on: a constant force impulse / duration, ``impulse_ns`` [N·s]
        in the start Σ_sup (x forward, y left, z up), for ``duration_s`` [s]."""
        impulse = np.asarray(impulse_ns, dtype=float)
        if impulse.shape != (3,) or not np.all(np.isfinite(impulse)):
            raise InvalidRequestError(f"push impulse must be three finite numbers [N·s], got {impulse_ns!r}")
        if not (math.isfinite(duration_s) and duration_s > 0.0):
            raise InvalidRequestError(f"push duration must be a finite number > 0 s, got {duration_s!r}")
        self._push = (self.sim.time + duration_s, self.frame0.rotation @ impulse / duration_s)

    def withdraw(self) -> None:
        """Withdraw the request: the kick breaks off into wrap-up."""
        self.controller.withdraw()

    def ball_position(self) -> FloatArray:
        """Ground-truth ball centre in the start Σ_sup [m]."""
        return np.asarray(self.frame0.actInv(self.sim.ball_position()))

    def state(self) -> dict[str, Any]:
        """A snapshot for scripts: time, phase, toe, toe target, retraction point, ĝ, ball."""
        last = self.controller.records[-1] if self.controller.records else None
        return {
            "time_s": self.sim.time, "phase": self.phase, "abort_reason": self.controller.abort_reason,
            "toe_m": None if last is None else last.toe.tolist(),
            "toe_target_m": None if last is None else last.toe_target.tolist(),
            "retraction_point_m": None if last is None else last.retraction_point.tolist(),
            "g_hat": None if last is None else last.g_hat,
            "ball_m": self.ball_position().tolist(), "fell": self.fell,
        }

    def step(self) -> SensorReading:
        """One control tick: observe, control, simulate, score."""
        started = time.perf_counter()
        ball = self.observer.observe(self.reading, self.support)
        if self.camera is not None:
            self.controller.head_target = self.camera.head_target()
            self._score_estimate(ball)
        command = self.controller.tick(self.reading, ball)
        if self._push is not None:
            until, force = self._push
            active = self.sim.time < until - 1e-9
            self.sim.set_torso_force(force if active else np.zeros(3))
            self._push = self._push if active else None
        self.reading = self.sim.step(command)
        if self.controller.single_support:  # the support sole's polygon
            footprint = transform_footprint(self.support, *self.sim.sole_pose(self.support))
            margin = SupportPolygon.from_points(footprint).signed_distance(self.sim.com()[:2])
            self.com_margin_min = min(self.com_margin_min, margin)
        position = self.ball_position()
        speed = float(np.linalg.norm(self.sim.ball_velocity()[:2]))
        self.trace_t.append(self.sim.time)
        self.trace_ball.append(position)
        self.trace_speed.append(speed)
        self._rest_ticks = self._rest_ticks + 1 if (speed < 0.01 and not math.isnan(self._contact_time())) else 0
        if self.recorder is not None:
            self.recorder.record(self.sim, self.reading, command)
        if self.video is not None:
            self.video.maybe_capture()
        if self.obstacle is not None:
            self._track_obstacle_clearance()
        if self.sim.fallen():
            self.fell = True
        self._wall += time.perf_counter() - started
        return self.reading

    def _score_estimate(self, ball: Any) -> None:
        """Estimate error while the ball rests before contact (truth is used for scoring only)."""
        if self.camera_video is not None and self.camera is not None and self.camera.last_frame is not None:
            if not self._camera_frames or self._camera_frames[-1] is not self.camera.last_frame:
                self._camera_frames.append(self.camera.last_frame)
        resting = math.isnan(self._contact_time()) and float(np.linalg.norm(self.sim.ball_velocity()[:2])) < 0.01
        if ball.valid and resting:
            truth = transform_point(support_from_world(*self.sim.sole_pose(self.support)), self.sim.ball_position())
            self.estimate_errors.append(float(np.linalg.norm(ball.position[:2] - truth[:2])))

    def run(self) -> dict[str, Any]:
        """Step until :attr:`finished`; write video/trajectory; return :meth:`result`."""
        while not self.finished:
            self.step()
        self.close()
        return self.result()

    def close(self) -> None:
        """Write the trajectory and the video, if requested."""
        if self.recorder is not None and self.trajectory_path is not None:
            self.recorder.save(self.trajectory_path)
        if self.video is not None:
            self.video.close()
            self.video = None
        if self.camera is not None:
            if self.camera_video is not None and self._camera_frames:
                import imageio.v2 as imageio

                self.camera_video.parent.mkdir(parents=True, exist_ok=True)
                imageio.mimsave(self.camera_video, self._camera_frames, fps=int(self.setup.camera.rate_hz),
                                macro_block_size=8)
            self.camera.close()

    # ------------------------------------------------------------------ result

    def _contact_time(self) -> float:
        speeds = np.asarray(self.trace_speed)
        moving = np.flatnonzero(speeds > 0.05)
        return float(self.trace_t[moving[0]]) if moving.size else math.nan

    def result(self) -> dict[str, Any]:
        """The result dictionary (stable keys; see the README)."""
        c = self.controller
        records = c.records
        outcome_ball = ball_outcome(np.asarray(self.trace_t) if self.trace_t else np.zeros(1),
                                    np.asarray(self.trace_ball) if self.trace_ball else self.initial_ball[None],
                                    np.asarray(self.trace_speed) if self.trace_speed else np.zeros(1),
                                    self.direction_deg)
        reason: str | None
        if not self.acquired:
            outcome, reason = "aborted", "ball_lost"
        elif self.fell:
            outcome, reason = "fell", c.abort_reason
        elif c.abort_reason is not None:
            outcome, reason = "aborted", c.abort_reason
        elif outcome_ball.kicked:
            outcome, reason = "kicked", None
        else:
            outcome, reason = "aborted", "missed"
        tick_us = np.array([r.controller_time_s for r in records]) * 1e6 if records else np.zeros(1)
        retraction = [r for r in records if r.phase == "retraction"]
        last_ret = retraction[-1] if retraction else None
        gaps = np.array([r.fdelta_gap for r in retraction if math.isfinite(r.fdelta_gap)])
        wall = sum(r.controller_time_s for r in records)
        return {
            "outcome": outcome,
            "abort_reason": reason,
            "fell": self.fell,
            "foot": self.foot,
            "formulation": self.setup.formulation,
            "seed": self.setup.seed,
            "phases": c.phases,
            "g_hat": None if last_ret is None else _round(last_ret.g_hat),
            "retraction_point_m": None if last_ret is None else _vec(last_ret.retraction_point),
            "ball_initial_m": _vec(self.initial_ball),
            "direction_requested_deg": _round(self.direction_deg),
            "direction_actual_deg": _round(outcome_ball.direction_actual_deg),
            "direction_error_deg": _round(outcome_ball.direction_error_deg),
            "ball_distance_m": _round(outcome_ball.distance_m),
            "lateral_deviation_max_m": _round(outcome_ball.lateral_deviation_max_m),
            "ball_speed_mps": _round(outcome_ball.speed_after_contact_mps),
            "com_margin_min_m": _round(self.com_margin_min) if math.isfinite(self.com_margin_min) else None,
            "qp_failures": c.qp_failures,
            "tick_us": percentiles(tick_us, digits=1),
            "realtime_factor": _round(self.sim.time / max(self._wall, 1e-9), 2),
            "fdelta_gap_median": _round(float(np.median(gaps))) if gaps.size else None,
            "controller_time_s": _round(wall),
            "duration_s": _round(self.sim.time),
            "mismatch": self.setup.mismatch if isinstance(self.setup.mismatch, str) else "custom",
            "stabilizer": self.setup.config.stabilizer.enabled,
            "vision": self.setup.vision,
            "obstacle_clearance_m": None if self.obstacle is None else _round(self.obstacle_clearance),
            **self._vision_result(),
        }

    def _vision_result(self) -> dict[str, Any]:
        if self.camera is None:
            return {}
        errors = np.asarray(self.estimate_errors)
        return {
            "ball_estimate_error_m": {"median": _round(float(np.median(errors))), "max": _round(float(errors.max()))}
            if errors.size else None,
            "frames_processed": self.camera.frames_processed,
            "detections_missed": self.camera.detections_missed,
        }


def _round(value: float, digits: int = 6) -> float | None:
    return None if value is None or not math.isfinite(value) else round(float(value), digits)


def _vec(v: Any) -> list[float] | None:
    arr = np.asarray(v, dtype=float)
    return None if not np.all(np.isfinite(arr)) else [round(float(x), 6) for x in arr]


def run_kick(setup: KickSetup | None = None, video: Path | None = None, trajectory: Path | None = None,
             observer: BallObserver | None = None, camera_video: Path | None = None) -> dict[str, Any]:
    """Run one kick to the end; the same dictionary as ``wbc-kick kick --json``."""
    return KickSession(setup, observer=observer, video=video, trajectory=trajectory, camera_video=camera_video).run()


__all__ = ["KickSession", "KickSetup", "Phase", "run_kick"]
