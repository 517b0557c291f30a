"""Driving a simulated kick from a script: :class:`KickSession` (tick by tick) and :func:`run_kick`.

A session owns the simulation, the ball observer and the controller. Scripts can step it,
change the requested direction or move the ball mid-kick, withdraw the request, and read the
state. :func:`run_kick` runs one kick to the end and returns the result dictionary whose keys
are stable (they are the CLI's JSON).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

import formulations
from wbc_kick.arrays import FloatArray
from wbc_kick.control.controller import KickController
from wbc_kick.control.limits import GRAVITY
from wbc_kick.control.sources import ToeTargetSource
from wbc_kick.errors import InvalidRequestError, SessionFinishedError
from wbc_kick.geometry import direction_vector
from wbc_kick.model import nao_data as nd
from wbc_kick.model.balls import get_ball
from wbc_kick.model.frames import STAND_HALF_WIDTH, support_from_world, transform_point
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import BallObserver, SensorReading
from wbc_kick.model.stance import other_foot
from wbc_kick.model.support import SupportPolygon, sole_polygon, transform_footprint
from wbc_kick.paths import TRAJECTORY_SUFFIXES, VIDEO_SUFFIXES, check_output_path
from wbc_kick.perception.camera_observer import CameraObserver
from wbc_kick.perception.ground_truth import GroundTruthObserver
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.kick_model import resolve_kick_model
from wbc_kick.reach.obstacle import START_CLEARANCE, Obstacle
from wbc_kick.reach.planner import load_grids, plan_kick, without_turned_in
from wbc_kick.reach.request import KickRequest
from wbc_kick.session.decorations import kick_video
from wbc_kick.session.result import kick_result
from wbc_kick.session.setup import (
    ACQUISITION_TIME,
    BALL_TRACK_TIME,
    FIELD_HALF_SIZE,
    MAX_KICK_TIME,
    KickSetup,
    real_number,
)
from wbc_kick.sim.loop import ClosedLoop
from wbc_kick.sim.mismatch import apply_mismatch, mismatch_preset
from wbc_kick.sim.recording import TrajectoryRecorder
from wbc_kick.sim.world import SimConfig, Simulation

_HEAD = [nd.ACTUATED_JOINT_NAMES.index("HeadYaw"), nd.ACTUATED_JOINT_NAMES.index("HeadPitch")]
#: Largest torso push :meth:`KickSession.push` takes [N·s]: 10 N·s gives the 5.3 kg robot about
#: 1.9 m/s, far beyond any push it can stand (the robustness experiment's bisection tops out at 4).
MAX_PUSH_IMPULSE = 10.0
#: Fastest ball :meth:`KickSession.move_ball` sets rolling [m/s].
MAX_BALL_SPEED = 20.0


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
                 camera_video: Path | None = None, toe_source: ToeTargetSource | None = None,
                 posture_grid: ReachableGrid | None = None) -> None:
        self.setup = setup or KickSetup()
        s = self.setup
        # Bad output paths fail here, before the simulation, so a finished kick is never lost to them.
        for path, suffixes, what in ((video, VIDEO_SUFFIXES, "video"), (camera_video, VIDEO_SUFFIXES, "camera video"),
                                     (trajectory, TRAJECTORY_SUFFIXES, "trajectory")):
            if path is not None:
                check_output_path(Path(path), suffixes, what)
        self.ball = get_ball(s.ball)
        self.sim = Simulation(SimConfig(ball=s.ball, seed=s.seed, noise=s.noise))
        mismatch = mismatch_preset(s.mismatch) if isinstance(s.mismatch, str) else s.mismatch
        apply_mismatch(self.sim.model, mismatch, seed=s.seed + 7919)
        self.kin = NaoKinematics()
        # With turned_in_swing the swing may pass the turned-in cells, but the foot is chosen (and
        # the request judged, by the controller) without them.
        self.grids = load_grids(s.grid_stage, turned_in=s.config.turned_in_cells or s.config.turned_in_swing)
        self._choice_grids = self.grids if s.config.turned_in_cells else {
            side: without_turned_in(grid) for side, grid in self.grids.items()}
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
        self._toe_site = model.site("l_toe" if self.foot == "left" else "r_toe").id
        self.camera: CameraObserver | None = None
        if observer is None and s.vision == "camera":
            self.camera = CameraObserver(self.sim, self.kin, s.ball, s.camera, keep_frames=camera_video is not None)
            observer = self.camera
        self.observer = observer or GroundTruthObserver(self.sim)
        self.camera_video = camera_video
        self._camera_frames: list[Any] = []
        self.estimate_errors: list[float] = []
        self.kick_model = resolve_kick_model(s.kick_model, self.foot)
        self.controller = KickController(
            kin=self.kin, grids=self.grids, formulation=formulations.create(s.formulation), config=s.config,
            ball_radius=self.ball.radius, foot=self.foot, direction=direction_vector(s.direction_deg),
            dt=self.sim.config.control_dt, obstacle=self.obstacle, toe_source=toe_source, posture_grid=posture_grid,
            head_source=self.camera.head_target if self.camera is not None else None, kick_model=self.kick_model)
        self.direction_deg = s.direction_deg
        self.loop = ClosedLoop(self.sim, self._acquisition_command, track_margin=False)
        self.reading: SensorReading = self.loop.reading
        self.acquired = self._acquire_ball()
        # From the first controller tick on: the kick, recorded.
        self.loop.controller = self._control
        self.loop.recorder = TrajectoryRecorder() if trajectory is not None else None
        self.loop.video = None if video is None else kick_video(self, video)
        self.com_margin_min = math.inf
        #: Least signed distance of the real capture point to the support sole's polygon [m].
        self.capture_point_margin_min = math.inf
        self._last_com: FloatArray | None = None
        self.trace_t: list[float] = []
        self.trace_ball: list[FloatArray] = []
        self.trace_speed: list[float] = []
        #: Speed of the real (MuJoCo) kicking toe after each tick [m/s].
        self.trace_toe_speed: list[float] = []
        self.initial_ball = self.ball_position()
        self._rest_ticks = 0
        self.trajectory_path = trajectory
        #: MuJoCo warnings (name → count) once the physics went wrong; the kick then ends as "error".
        self.physics_warnings: dict[str, int] = self.sim.warnings()
        self._result: dict[str, Any] | None = None

    # ------------------------------------------------------------------ set-up

    def _acquire_ball(self) -> bool:
        """Let the camera find the ball before the first controller tick (the head turns to it)."""
        if self.camera is None:
            return True
        camera = self.camera
        self.loop.run(until=lambda: self.sim.time >= ACQUISITION_TIME
                      or camera.observe(self.loop.reading, self.support).valid)
        self.reading = self.loop.reading
        return self.sim.time < ACQUISITION_TIME

    def _acquisition_command(self, reading: SensorReading) -> FloatArray:
        """Before the kick: hold the stand pose, the head turned where the camera observer looks."""
        assert self.camera is not None
        command = self.sim.target.copy()
        command[_HEAD] = self.camera.head_target()
        return command

    def _choose_foot(self) -> str:
        s = self.setup
        if s.foot != "auto":
            return s.foot
        request = KickRequest.planar(*s.ball_xy, s.direction_deg, self.ball.radius, foot="auto")
        plan = plan_kick(request, self._choice_grids, self.ball.radius, s.config.delta, toe_lift=s.config.toe_lift)
        if not plan.reachable and s.config.plans_in_turned_in_cells and self._choice_grids is not self.grids:
            # No foot reaches it without the turned-in cells: the foot that reaches it in them.
            plan = plan_kick(request, self.grids, self.ball.radius, s.config.delta, toe_lift=s.config.toe_lift)
        return plan.foot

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
        """True once the kick is done and the ball has rested (or been tracked long enough), on a
        fall, on a physics warning, or as soon as a kick that never touched the ball is done (an
        abort at t = 0 ends at once, not at the time limit)."""
        if self.fell or self.physics_warnings or self.sim.time > MAX_KICK_TIME + BALL_TRACK_TIME:
            return True
        if self.controller.active:
            return False
        contact = self.contact_time()
        if math.isnan(contact):
            return True
        return self._rest_ticks >= 20 or self.sim.time - contact > BALL_TRACK_TIME

    def _check_open(self, action: str) -> None:
        """A finished kick (or one whose controller is done) is final: its result does not change."""
        if self.finished or not self.controller.active:
            raise SessionFinishedError(f"cannot {action}: the kick is done (phase {self.phase!r}, t = "
                                       f"{self.time:.2f} s) and its result is final; start a new KickSession")

    def set_direction(self, direction_deg: float) -> None:
        """Request a new kick direction [deg] (takes effect next tick); a :class:`SessionFinishedError`
        once the kick is done."""
        direction = real_number("direction [deg]", direction_deg)
        self._check_open("change the direction")
        self.direction_deg = direction
        self.controller.set_direction(direction_vector(direction))

    def move_ball(self, xy: Sequence[float], velocity_xy: Sequence[float] | None = None) -> None:
        """Teleport the ball to x, y [m] in the start Σ_sup (|x|, |y| ≤ FIELD_HALF_SIZE), optionally
        rolling at ``velocity_xy`` [m/s] (at most MAX_BALL_SPEED); a :class:`SessionFinishedError`
        once the kick is done."""
        x, y = _two_numbers("ball position [m]", xy)
        if max(abs(x), abs(y)) > FIELD_HALF_SIZE:
            raise InvalidRequestError(f"ball position ({x:g}, {y:g}) m is outside the field: |x| and |y| must be "
                                      f"at most {FIELD_HALF_SIZE:g} m")
        velocity = None
        if velocity_xy is not None:
            vx, vy = _two_numbers("ball velocity [m/s]", velocity_xy)
            if math.hypot(vx, vy) > MAX_BALL_SPEED:
                raise InvalidRequestError(f"ball velocity ({vx:g}, {vy:g}) m/s is faster than "
                                          f"{MAX_BALL_SPEED:g} m/s")
            velocity = np.array([vx, vy, 0.0])
        self._check_open("move the ball")
        self._place_ball(np.array([x, y, self.ball.radius]), velocity)

    def push(self, impulse_ns: ArrayLike, duration_s: float = 0.05) -> None:
        """Push the torso from now on: a constant force impulse / duration, ``impulse_ns`` [N·s]
        in the start Σ_sup (x forward, y left, z up), for ``duration_s`` [s].

        The impulse's norm is at most :data:`MAX_PUSH_IMPULSE` (10 N·s) and the duration in
        (0, 1] s; a :class:`SessionFinishedError` once the kick is done."""
        try:
            impulse = np.asarray(impulse_ns, dtype=float)
        except (TypeError, ValueError):
            impulse = np.full(1, np.nan)
        if impulse.shape != (3,) or not np.all(np.isfinite(impulse)):
            raise InvalidRequestError(f"push impulse must be three finite numbers [N·s], got {impulse_ns!r}")
        if float(np.linalg.norm(impulse)) > MAX_PUSH_IMPULSE:
            raise InvalidRequestError(f"push impulse {impulse.tolist()} N·s is stronger than the maximum "
                                      f"{MAX_PUSH_IMPULSE:g} N·s")
        duration = real_number("push duration [s]", duration_s)
        if not 0.0 < duration <= 1.0:
            raise InvalidRequestError(f"push duration must be a number within (0, 1] s, got {duration_s!r}")
        self._check_open("push the robot")
        self.loop.push(self.frame0.rotation @ impulse / duration, duration)

    def withdraw(self) -> None:
        """Withdraw the request: the kick breaks off into wrap-up (a no-op once the kick is done)."""
        if self.controller.active and not self.finished:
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

    @property
    def fell(self) -> bool:
        """Whether the robot has fallen (ground truth)."""
        return self.loop.fell

    @property
    def realtime_factor(self) -> float:
        """Simulated time / wall time of the ticks so far (controller, physics, scoring)."""
        return self.sim.time / max(self.loop.wall_s, 1e-9)

    def _control(self, reading: SensorReading) -> FloatArray:
        """The closed loop's controller: observe the ball, then one controller tick."""
        ball = self.observer.observe(reading, self.support)
        if self.camera is not None:
            self._score_estimate(ball)
        return self.controller.tick(reading, ball)

    def step(self) -> SensorReading:
        """One control tick: observe, control, simulate (:class:`~wbc_kick.sim.loop.ClosedLoop`), score."""
        self.reading = self.loop.step()
        self.physics_warnings = self.sim.warnings()
        com = self.sim.com()
        com_velocity = (com - self._last_com) / self.sim.config.control_dt if self._last_com is not None else None
        self._last_com = com
        if self.controller.single_support:  # the support sole's polygon
            rotation, sole = self.sim.sole_pose(self.support)
            polygon = sole_polygon(self.support, rotation, sole)
            self.com_margin_min = min(self.com_margin_min, polygon.signed_distance(com[:2]))
            if com_velocity is not None:  # ξ = c + ċ/ω, ω = sqrt(g / CoM height above the sole)
                omega = math.sqrt(GRAVITY / max(float(com[2] - sole[2]), 1e-3))
                xi = com[:2] + com_velocity[:2] / omega
                self.capture_point_margin_min = min(self.capture_point_margin_min, polygon.signed_distance(xi))
        position = self.ball_position()
        speed = float(np.linalg.norm(self.sim.ball_velocity()[:2]))
        self.trace_t.append(self.sim.time)
        self.trace_ball.append(position)
        self.trace_speed.append(speed)
        self.trace_toe_speed.append(self._toe_speed())
        self._rest_ticks = self._rest_ticks + 1 if (speed < 0.01 and not math.isnan(self.contact_time())) else 0
        if self.obstacle is not None:
            self._track_obstacle_clearance()
        return self.reading

    def _score_estimate(self, ball: Any) -> None:
        """Estimate error while the ball rests before contact (truth is used for scoring only)."""
        if self.camera_video is not None and self.camera is not None and self.camera.last_frame is not None:
            if not self._camera_frames or self._camera_frames[-1] is not self.camera.last_frame:
                self._camera_frames.append(self.camera.last_frame)
        resting = math.isnan(self.contact_time()) and float(np.linalg.norm(self.sim.ball_velocity()[:2])) < 0.01
        if ball.valid and resting:
            truth = transform_point(support_from_world(*self.sim.sole_pose(self.support)), self.sim.ball_position())
            self.estimate_errors.append(float(np.linalg.norm(ball.position[:2] - truth[:2])))

    def run(self, max_ticks: int | None = None) -> dict[str, Any]:
        """Step until :attr:`finished` (or ``max_ticks``); write video/trajectory; return :meth:`result`."""
        self.loop.run(until=lambda: self.finished, step=self.step, max_ticks=max_ticks, stop_on_fall=False)
        self.close()
        return self.result()

    def close(self) -> None:
        """Write the trajectory and the video, if requested."""
        self.loop.close(self.trajectory_path)
        if self.camera is not None:
            if self.camera_video is not None and self._camera_frames:
                import imageio.v2 as imageio

                self.camera_video.parent.mkdir(parents=True, exist_ok=True)
                imageio.mimsave(self.camera_video, self._camera_frames, fps=int(self.setup.camera.rate_hz),
                                macro_block_size=8)
            self.camera.close()

    # ------------------------------------------------------------------ result

    def _toe_speed(self) -> float:
        """Speed of the kicking foot's toe site in the simulation [m/s]."""
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(self.sim.model, self.sim.data, mujoco.mjtObj.mjOBJ_SITE, self._toe_site, velocity, 0)
        return float(np.linalg.norm(velocity[3:]))

    def foot_speed_at_contact(self) -> float:
        """The real toe's speed [m/s] at the last tick before the ball starts to move (the tick in
        which the foot meets it); NaN without contact."""
        moving = np.flatnonzero(np.asarray(self.trace_speed) > 0.05)
        if not moving.size or not self.trace_toe_speed:
            return math.nan
        return self.trace_toe_speed[max(int(moving[0]) - 1, 0)]

    def contact_time(self) -> float:
        speeds = np.asarray(self.trace_speed)
        moving = np.flatnonzero(speeds > 0.05)
        return float(self.trace_t[moving[0]]) if moving.size else math.nan

    def result(self) -> dict[str, Any]:
        """The result dictionary (stable keys; see the README). Once :attr:`finished` it is computed
        once and never changes."""
        if self._result is not None:
            return self._result
        result = kick_result(self)
        if self.finished:
            self._result = result
        return result


def _two_numbers(what: str, values: Any) -> tuple[float, float]:
    """Two finite numbers (a sequence or a NumPy array); else an :class:`InvalidRequestError`."""
    if isinstance(values, (str, bytes)) or np.ndim(values) != 1 or len(values) != 2:
        raise InvalidRequestError(f"{what} must be two finite numbers, got {values!r}")
    return real_number(what, values[0]), real_number(what, values[1])


def run_kick(setup: KickSetup | None = None, video: Path | None = None, trajectory: Path | None = None,
             observer: BallObserver | None = None, camera_video: Path | None = None) -> dict[str, Any]:
    """Run one kick to the end; the same dictionary as ``wbc-kick kick --json``."""
    return KickSession(setup, observer=observer, video=video, trajectory=trajectory, camera_video=camera_video).run()


__all__ = ["KickSession", "run_kick"]
