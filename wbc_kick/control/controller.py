"""The adaptive kick (paper §II.A): four phases, break-off into wrap-up at any tick.

    preparation → retraction → execution → wrap-up → done
          └───────────┴──────────┴─→ wrap-up (break-off, with a reason)

Each tick :meth:`KickController.tick` reads the sensors and the ball estimate, lets the current
phase set the targets (:class:`Targets`), builds one QP (:mod:`wbc_kick.control.tasks`) and solves it
with the configured formulation. The command is u ← u + Δu on the commanded joint targets
(the kinematics are evaluated there, once per tick). Nothing in here raises: a failed solve
holds the last command and is counted; repeated failures break the kick off.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.feedforward import ServoFeedforward
from wbc_kick.control.formulation import Formulation, TickSolution
from wbc_kick.control.qp import TickProblem, assemble
from wbc_kick.control.stabilizer import BodyInclinationController, measured_com
from wbc_kick.control.tasks import (
    TickContext,
    TickKinematics,
    clearance_constraint,
    com_objective,
    com_polygon_constraint,
    foot_orientation_objective,
    foot_position_objective,
    joint_bounds,
    posture_objective,
    reachable_box_constraint,
    regularisation,
    retraction_objective,
    tick_kinematics,
    torso_objective,
)
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import BallEstimate
from wbc_kick.model.stance import other_foot, root_at_sole, single_support_stance
from wbc_kick.model.support import SupportPolygon, sole_footprint, transform_footprint
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_path import pull_string, shortest_path
from wbc_kick.reach.obstacle import Obstacle, mask_obstacle
from wbc_kick.reach.planner import KickPlan, plan_for_foot
from wbc_kick.reach.request import KickRequest
from wbc_kick.reach.retraction import f_delta, f_delta_gradient, g_hat
from wbc_kick.sim.world import FSR_NAMES, SensorReading

#: Toe height of the kick point above the sole [m].
TOE_ABOVE_SOLE = nd.TOE_LEFT[2] + nd.FOOT_HEIGHT


class Phase(StrEnum):
    PREPARATION = "preparation"
    RETRACTION = "retraction"
    EXECUTION = "execution"
    WRAP_UP = "wrap-up"
    DONE = "done"


@dataclass
class Targets:
    """What the current phase asks of the QP at this tick (all in Σ_sup)."""

    toe: FloatArray
    com_xy: FloatArray
    polygon: SupportPolygon
    foot_yaw: float = 0.0
    foot_weight: float = 0.0
    toe_step: float = 0.01
    ascent_gradient: FloatArray | None = None
    ascent_step: float = 0.0
    grid: ReachableGrid | None = None
    toe_height_min: float = -1.0


@dataclass
class TickRecord:
    """One tick's record (what the session stores and the benchmark reads)."""

    time: float
    phase: str
    status: str
    build_time_s: float
    solve_time_s: float
    iterations: int
    toe: FloatArray
    toe_target: FloatArray
    com_model: FloatArray
    com_measured: FloatArray
    retraction_point: FloatArray
    g_hat: float
    fdelta_gap: float
    violation: float
    controller_time_s: float


@dataclass
class KickController:
    """The per-tick whole-body kick controller.

    Args:
        kin: Pinocchio model (the controller's own, nominal).
        grids: kicking foot → reachable grid.
        formulation: per-tick solver.
        config: settings.
        ball_radius: r_b [m].
        foot: kicking foot ("left"/"right").
        direction: requested kick direction v_b in Σ_sup (unit, z = 0).
    """

    kin: NaoKinematics
    grids: dict[str, ReachableGrid]
    formulation: Formulation
    config: KickConfig
    ball_radius: float
    foot: str
    direction: FloatArray
    dt: float = 0.01
    records: list[TickRecord] = field(default_factory=list)
    obstacle: Obstacle | None = None

    def __post_init__(self) -> None:
        self.support = other_foot(self.foot)
        self._free_grid = self.grids[self.foot]
        # With an obstacle the kick plans in the grid without the cells whose foot would touch it.
        self.grid = self._free_grid if self.obstacle is None else mask_obstacle(self._free_grid, self.obstacle)
        self.phase = Phase.PREPARATION
        self.phase_start = 0.0
        self.phases: list[dict[str, Any]] = []
        self.abort_reason: str | None = None
        self.withdrawn = False
        self.qp_failures = 0
        self._consecutive_failures = 0
        self.stabilizer = BodyInclinationController(self.config.stabilizer)
        self._feedforward = ServoFeedforward(self.kin, self.support)
        self._meas_data = self.kin.model.createData()
        stance = single_support_stance(self.kin, self.support, self.config.lift_height)
        self.u_stance = self.kin.actuated_from_q(stance)
        tk = tick_kinematics(self.kin, self.u_stance, self.support)
        self.toe_stance = tk.toe.copy()
        self.com_support = tk.com[:2].copy()
        self.support_polygon = SupportPolygon.from_points(sole_footprint(self.support))
        self.max_step = np.array([j.velocity for j in nd.ACTUATED_JOINTS]) * self.dt
        self.lower = self.kin.actuated_from_q(self.kin.model.lowerPositionLimit)
        self.upper = self.kin.actuated_from_q(self.kin.model.upperPositionLimit)
        w = self.config.weights
        upper_body = [n.startswith(("Head", "LShoulder", "RShoulder", "LElbow", "RElbow", "LWrist", "RWrist",
                                    "LHand", "RHand")) for n in nd.ACTUATED_JOINT_NAMES]
        self.posture_weights = np.where(upper_body, w.posture_upper, w.posture_legs)
        #: A toe target [m] that replaces the planned retraction (the physical reachable-space
        #: experiment moves the foot cell by cell); the ball is then not needed.
        self.toe_target_override: FloatArray | None = None
        #: (HeadYaw, HeadPitch) [rad] for the head, set by a camera observer to keep the ball in view.
        self.head_target: tuple[float, float] | None = None
        self._head = [nd.ACTUATED_JOINT_NAMES.index("HeadYaw"), nd.ACTUATED_JOINT_NAMES.index("HeadPitch")]
        self.u: FloatArray | None = None
        self.plan: KickPlan | None = None
        #: The execution's toe route (grid path to p_f and on through the ball).
        self.route: ToeRoute | None = None
        self.wrapup_stage = 0
        self.wrapup_stage_start = 0.0
        self.wrapup_com_start = self.com_support.copy()
        self.wrapup_landing: FloatArray | None = None
        self._wrapup_hold = self.toe_stance.copy()
        self._return_route: ToeRoute | None = None
        self._toe_history: list[FloatArray] = []
        self._tracking_argmax = False
        #: Times the f_δ ascent stalled on a poor local optimum and handed over to the grid argmax.
        self.retraction_handovers = 0
        self.last_ball: BallEstimate | None = None
        self._now = 0.0
        self._double: SupportPolygon | None = None
        self._tk: TickKinematics | None = None
        #: Whether this tick's targets keep the robot on the support foot alone.
        self.single_support = False
        prefix = "L" if self.support == "left" else "R"
        self._support_fsr = np.array([i for i, n in enumerate(FSR_NAMES) if n.startswith(prefix)])
        frames = {f.name: f for f in nd.FRAMES}
        self._support_fsr_xy = np.array([frames[FSR_NAMES[i]].xyz[:2] for i in self._support_fsr])
        self._weight = float(sum(link.inertial.mass for link in nd.LINKS)) * 9.81
        self.t0 = 0.0
        self.toe0 = self.toe_stance.copy()
        self.com0 = self.com_support.copy()
        self.com_height = float(tk.com[2])

    # ------------------------------------------------------------------ public

    @property
    def active(self) -> bool:
        return self.phase is not Phase.DONE

    def set_direction(self, direction: FloatArray) -> None:
        """Change the requested kick direction (takes effect at the next tick)."""
        self.direction = np.asarray(direction, dtype=float)

    def withdraw(self) -> None:
        """Withdraw the request: the kick breaks off into wrap-up (reason ``withdrawn``)."""
        self.withdrawn = True

    def tick(self, reading: SensorReading, ball: BallEstimate) -> FloatArray:
        """One control tick: 25 servo targets [rad]."""
        t_start = time.perf_counter()
        if self.u is None:
            self.u = self._actuated_from_reading(reading)
            self.t0 = reading.time
            self.toe0 = tick_kinematics(self.kin, self.u, self.support).toe.copy()
            self.com0 = self._com_midpoint()
            self.com_height = float(tick_kinematics(self.kin, self.u, self.support).com[2])
            self._enter(Phase.PREPARATION, 0.0)
        t = reading.time - self.t0
        self._now = t
        self.last_ball = ball
        com_meas = self._measured_com(reading)
        tk = tick_kinematics(self.kin, self.u, self.support)
        self._tk = tk
        targets = self._phase_targets(t, tk, ball)
        self.single_support = targets.polygon is self.support_polygon
        if self.single_support:
            inclination, offset = self.stabilizer.update(com_meas, targets.com_xy, self._support_cop(reading))
        else:
            inclination, offset = self.stabilizer.relax()
        targets.com_xy = targets.com_xy + offset
        self._check_balance(t, com_meas, targets)
        problem = self.build_problem(tk, targets, BodyInclinationController.rotation(inclination))
        solution = self._solve(problem)
        self.u = self.u + solution.x
        command = self._servo_command(tk, reading)
        self._record(t, tk, targets, com_meas, solution, time.perf_counter() - t_start)
        return command

    # ------------------------------------------------------------------ the QP

    def build_problem(self, tk: TickKinematics, targets: Targets, torso_target: FloatArray) -> TickProblem:
        """Assemble this tick's QP from the phase's targets."""
        w = self.config.weights
        posture_reference = self.u_stance
        if self.head_target is not None:
            posture_reference = posture_reference.copy()
            posture_reference[self._head] = self.head_target
        objectives = [
            foot_orientation_objective(tk, targets.foot_yaw, w.foot_tilt, w.foot_yaw),
            torso_objective(tk, torso_target, w.torso),
            com_objective(tk, targets.com_xy, self.com_height, w.com, w.com_height),
            posture_objective(tk.u, posture_reference, self.posture_weights),
            regularisation(len(tk.u), w.regularisation),
        ]
        foot_weight = targets.foot_weight or w.foot
        if targets.ascent_gradient is not None:
            # The toe's height is tracked; its horizontal motion follows the f_δ ascent.
            height_target = np.array([tk.toe[0], tk.toe[1], targets.toe[2]])
            objectives.append(foot_position_objective(tk, height_target, w.foot, targets.toe_step))
            ascent = retraction_objective(tk, targets.ascent_gradient, targets.ascent_step, w.retraction)
            objectives.append(ascent)
            g = targets.ascent_gradient[:2]
            step_xy = targets.ascent_step * g / max(float(np.linalg.norm(g)), 1e-12)
            toe_target = np.array([tk.toe[0] + step_xy[0], tk.toe[1] + step_xy[1], targets.toe[2]])
        else:
            objectives.append(foot_position_objective(tk, targets.toe, foot_weight, targets.toe_step))
            toe_target = targets.toe
        constraints = [
            joint_bounds(tk.u, self.lower, self.upper, self.max_step),
            com_polygon_constraint(tk, targets.polygon, self.config.com_margin),
            clearance_constraint(tk, targets.toe_height_min),
            reachable_box_constraint(tk, targets.grid),
        ]
        nan3 = np.full(3, np.nan)
        plan = self.plan
        context = TickContext(
            kinematics=tk, toe_target=toe_target, foot_yaw=targets.foot_yaw, torso_target=torso_target,
            com_target=np.array([*targets.com_xy, self.com_height]), polygon=targets.polygon,
            com_margin=self.config.com_margin, toe_height_min=targets.toe_height_min, joint_lower=self.lower,
            joint_upper=self.upper, max_step=self.max_step, posture_reference=posture_reference,
            posture_weights=self.posture_weights, weights=w, foot_weight=foot_weight,
            retraction_point=plan.retraction.point if plan is not None and self.phase is Phase.RETRACTION else nan3,
            foot_target=plan.geometry.foot_target if plan is not None else nan3,
            hit_direction=plan.geometry.hit_direction if plan is not None else nan3,
            delta=self.config.delta, grid=targets.grid, toe_step=targets.toe_step,
            ascent=targets.ascent_gradient is not None)
        return assemble(objectives, constraints, len(tk.u), x_scale=self.max_step, context=context)

    def _solve(self, problem: TickProblem) -> TickSolution:
        try:
            solution = self.formulation.solve(problem)
        except Exception as exc:  # a formulation must not raise; if it does, it is a failed tick
            solution = TickSolution(np.zeros(problem.n), "error", 0.0, 0.0, 0, math.inf, math.inf, str(exc))
        if solution.ok and np.all(np.isfinite(solution.x)):
            self._consecutive_failures = 0
            return solution
        # Fallback: hold the last command (Δu = 0 is always feasible for the joint rows).
        self.qp_failures += 1
        self._consecutive_failures += 1
        if self._consecutive_failures >= self.config.max_qp_failures and self.phase in (
                Phase.PREPARATION, Phase.RETRACTION, Phase.EXECUTION):
            self._break_off("qp_failure")
        return TickSolution(np.zeros(problem.n), solution.status, solution.build_time_s, solution.solve_time_s,
                            solution.iterations, solution.primal_residual, solution.constraint_violation,
                            solution.message)

    # ------------------------------------------------------------------ phases

    def _phase_targets(self, t: float, tk: TickKinematics, ball: BallEstimate) -> Targets:
        if self.toe_target_override is not None and self.phase is Phase.RETRACTION:
            return Targets(toe=self.toe_target_override, com_xy=self.com_support, polygon=self.support_polygon,
                           toe_step=self.config.retraction_speed * self.dt, grid=None,
                           toe_height_min=TOE_ABOVE_SOLE + self.config.clearance)
        if self.phase in (Phase.PREPARATION, Phase.RETRACTION) and self.active and self.toe_target_override is None:
            self._check_request(t, ball)
        elapsed = t - self.phase_start
        if self.phase is Phase.PREPARATION:
            return self._preparation(t, elapsed, tk)
        if self.phase is Phase.RETRACTION:
            return self._retraction(t, elapsed, tk)
        if self.phase is Phase.EXECUTION:
            return self._execution(t, elapsed, tk)
        if self.phase is Phase.WRAP_UP:
            return self._wrap_up(t, tk)
        return Targets(toe=self.toe0, com_xy=self.com0, polygon=self._double_polygon(tk), toe_height_min=-1.0)

    def _preparation(self, t: float, elapsed: float, tk: TickKinematics) -> Targets:
        """Shift the CoM over the support foot, lift the kicking foot, hold."""
        c = self.config
        s_shift = _smooth(elapsed / c.shift_time)
        com_xy = (1 - s_shift) * self.com0 + s_shift * self.com_support
        if elapsed < c.shift_time:
            return Targets(toe=self.toe0, com_xy=com_xy, polygon=self._double_polygon(tk))
        s_lift = _smooth((elapsed - c.shift_time) / c.lift_time)
        toe = (1 - s_lift) * self.toe0 + s_lift * self.toe_stance
        if elapsed >= c.shift_time + c.lift_time + c.hold_time:
            self._enter(Phase.RETRACTION, t)
        return Targets(toe=toe, com_xy=com_xy, polygon=self.support_polygon)

    def _retraction(self, t: float, elapsed: float, tk: TickKinematics) -> Targets:
        """Adapt to the current request: f_δ ascent inside the QP (or track the grid argmax)."""
        c = self.config
        plan = self.plan
        assert plan is not None  # _check_request set it or broke off
        p_f, v_h = plan.geometry.foot_target, plan.geometry.hit_direction
        height = float(np.clip(p_f[2], self.grid.bounds[2, 0], self.grid.bounds[2, 1]))
        yaw = self._foot_yaw(v_h)
        step = c.retraction_speed * self.dt
        targets = Targets(toe=np.array([*plan.retraction.point[:2], height]), com_xy=self.com_support,
                          polygon=self.support_polygon, foot_yaw=yaw, toe_step=step, grid=self.grid,
                          toe_height_min=TOE_ABOVE_SOLE + c.clearance)
        if c.retraction_mode == "ascent" and not self._tracking_argmax:
            targets.ascent_gradient = f_delta_gradient(tk.toe, p_f, v_h, c.delta)
            targets.ascent_step = step
        self._toe_history = [*self._toe_history[-9:], tk.toe.copy()]
        settled = len(self._toe_history) == 10 and np.linalg.norm(self._toe_history[-1] - self._toe_history[0]) < 2e-3
        if settled and not self._tracking_argmax and elapsed >= c.retraction_min_time:
            # The ascent is local: stalled on a poor local optimum of f_δ, it hands over to the argmax.
            aligned = float(g_hat(tk.toe, p_f, v_h)) >= plan.retraction.g_hat - c.ascent_tolerance
            if not aligned:
                self._tracking_argmax = True
                self.retraction_handovers += 1
                self._toe_history = []
                settled = False
        if not c.hold_retraction and elapsed >= c.retraction_min_time and (settled or elapsed >= c.retraction_max_time):
            self._start_execution(t, tk)
        return targets

    def _grid_route(self, start: FloatArray, goal: FloatArray, tail: FloatArray) -> FloatArray:
        """Toe route points [m] from ``start`` to ``goal`` through the reachable grid, pulled taut,
        on through the points ``tail``, kept above the clearance."""
        path = shortest_path(self.grid, start, goal)
        middle = [*path.waypoints[1:-1]] if path.reachable else []
        pts = np.vstack([pull_string(self.grid, np.array([start, *middle, goal])), np.atleast_2d(tail)])
        pts[:, 2] = np.maximum(pts[:, 2], TOE_ABOVE_SOLE + self.config.clearance)
        return pts

    def _start_execution(self, t: float, tk: TickKinematics) -> None:
        assert self.plan is not None
        c = self.config
        p_f, v_h = self.plan.geometry.foot_target, self.plan.geometry.hit_direction
        # The ball leaves along the line from the toe centre to the ball centre at contact, so the
        # last stretch before p_f runs along v_h even when the retraction ended off that line.
        approach = self._approach_point(tk.toe, p_f, v_h)
        follow = c.follow_through
        if self.obstacle is not None:  # the follow-through must not carry the foot into it either
            near = self.grid.resolution * math.sqrt(3.0)
            while follow > 0.0 and self.grid.nearest_reachable(p_f + v_h * follow, near) is None:
                follow = max(follow - 0.01, 0.0)
        points = self._grid_route(tk.toe, approach, np.array([p_f, p_f + v_h * follow]))
        self.route = ToeRoute(points, c.execution_speed * c.power, c.execution_acceleration)
        self._arrival: float | None = None
        self._enter(Phase.EXECUTION, t)

    def _approach_point(self, toe: FloatArray, p_f: FloatArray, v_h: FloatArray) -> FloatArray:
        """p_f − d v_h for the longest d ≤ ``approach_distance`` whose point is within a cell
        diagonal of a reachable cell and not ahead of the toe along v_h; p_f itself if none is."""
        c = self.config
        near = self.grid.resolution * math.sqrt(3.0)
        for d in np.linspace(c.approach_distance, 0.0, 6)[:-1]:
            point = p_f - d * v_h
            if float((point - toe) @ v_h) >= 0.0 and self.grid.nearest_reachable(point, near) is not None:
                return point
        return p_f

    def _execution(self, t: float, elapsed: float, tk: TickKinematics) -> Targets:
        """Move the toe along the grid's shortest path to p_f and through the ball."""
        assert self.route is not None and self.plan is not None
        c = self.config
        target = self.route.advance(self.dt)
        v_h = self.plan.geometry.hit_direction
        yaw = self._foot_yaw(v_h)
        arrived = self.route.finished and np.linalg.norm(tk.toe - self.route.points[-1]) < 0.015
        if arrived and self._arrival is None:
            self._arrival = elapsed
        # The servos lag the commanded toe: dwell at the end so the real foot gets through the ball.
        dwelt = self._arrival is not None and elapsed - self._arrival >= c.execution_dwell
        if dwelt or elapsed > c.execution_timeout:
            self._enter(Phase.WRAP_UP, t)
        return Targets(toe=target, com_xy=self.com_support, polygon=self.support_polygon, foot_yaw=yaw,
                       foot_weight=c.weights.foot_execution, toe_step=0.05,
                       toe_height_min=TOE_ABOVE_SOLE + c.clearance)

    def _wrap_up(self, t: float, tk: TickKinematics) -> Targets:
        """Foot back over its stand place, down, CoM back between the feet; then done."""
        c = self.config
        step = c.wrapup_speed * self.dt
        lifted_over_stand = np.array([self.toe0[0], self.toe0[1], self.toe_stance[2]])
        elapsed = t - self.wrapup_stage_start
        if self.wrapup_stage == 0 and elapsed < c.wrapup_settle_time:  # let the body settle after the kick
            return Targets(toe=self._wrapup_hold, com_xy=self.com_support, polygon=self.support_polygon,
                           toe_step=step, toe_height_min=TOE_ABOVE_SOLE + c.clearance)
        if self.wrapup_stage == 0:  # back over the stand place, lifted: first away from the support leg
            if self._return_route is None:
                outward = 1.0 if self.foot == "left" else -1.0
                aside_y = self.toe0[1] if outward * (self.toe0[1] - tk.toe[1]) > 0 else tk.toe[1]
                aside = np.array([tk.toe[0], aside_y, max(tk.toe[2], self.toe_stance[2])])
                self._return_route = ToeRoute(np.array([tk.toe, aside, lifted_over_stand]), c.wrapup_speed,
                                              c.execution_acceleration)
            target = self._return_route.advance(self.dt)
            if np.linalg.norm(tk.toe - lifted_over_stand) < 0.01 or elapsed > 2.0 + c.wrapup_settle_time:
                self._next_wrapup_stage(t)
            return Targets(toe=target, com_xy=self.com_support,
                           polygon=self.support_polygon, toe_step=step, toe_height_min=TOE_ABOVE_SOLE + c.clearance)
        if self.wrapup_stage == 1:  # foot down (where it is, when balance was lost)
            landing = self.toe0 if self.wrapup_landing is None else self.wrapup_landing
            if np.linalg.norm(tk.toe - landing) < 0.003 or elapsed > 1.0:
                self._double = None if self.wrapup_landing is not None else self._double
                self._next_wrapup_stage(t)
            return Targets(toe=landing, com_xy=self.com_support, polygon=self.support_polygon,
                           toe_step=step if self.wrapup_landing is not None else step * 0.5)
        s = _smooth(elapsed / c.shift_time)  # CoM back between the feet
        if elapsed >= c.shift_time + 0.2:
            self._enter(Phase.DONE, t)
        polygon = self._double_polygon(tk)
        feet = self.com0 if self.wrapup_landing is None else polygon.centroid
        landing = self.toe0 if self.wrapup_landing is None else self.wrapup_landing
        return Targets(toe=landing, com_xy=(1 - s) * self.wrapup_com_start + s * feet, polygon=polygon)

    def _next_wrapup_stage(self, t: float, stage: int | None = None) -> None:
        self.wrapup_stage = self.wrapup_stage + 1 if stage is None else stage
        self.wrapup_stage_start = t
        if self.wrapup_stage == 2:
            self.wrapup_com_start = self.com_support.copy()

    # ------------------------------------------------------------------ break-off

    def _check_request(self, t: float, ball: BallEstimate) -> None:
        if self.withdrawn:
            return self._break_off("withdrawn")
        if not ball.valid:
            return self._break_off("ball_lost")
        position = np.asarray(ball.position, dtype=float)
        if self.config.planar:  # the paper's 2-D case: the ball rests on the floor
            position = np.array([position[0], position[1], self.ball_radius])
        try:
            request = KickRequest(position, self.direction, self.foot)
        except Exception:  # an impossible estimate (e.g. below ground) is an unreachable ball
            return self._break_off("unreachable")
        plan = self._plan(request, self.grid)
        g_hat_min = self.config.g_hat_min
        if not plan.reachable or plan.retraction.g_hat < g_hat_min:
            # With an obstacle, the reason is the obstacle when the unmasked grid would do.
            free = self._plan(request, self._free_grid) if self.obstacle is not None else None
            if not plan.reachable:
                return self._break_off("obstacle" if free is not None and free.reachable else "unreachable")
            blocked = free is not None and free.retraction.g_hat >= g_hat_min
            return self._break_off("obstacle" if blocked else "low_precision")
        self.plan = plan
        return None

    def _plan(self, request: KickRequest, grid: ReachableGrid) -> KickPlan:
        """The reference plan of ``request`` in ``grid`` (no path search: it runs every tick)."""
        c = self.config
        return plan_for_foot(request, self.foot, grid, self.ball_radius, c.delta, c.planar, with_path=False,
                             toe_lift=c.toe_lift)

    def _check_balance(self, t: float, com_meas: FloatArray, targets: Targets) -> None:
        single_support = targets.polygon is self.support_polygon
        if single_support and self.phase in (Phase.PREPARATION, Phase.RETRACTION, Phase.EXECUTION):
            if targets.polygon.signed_distance(com_meas[:2]) < -self.config.com_margin_lost:
                self._break_off("com_margin")

    def _break_off(self, reason: str) -> None:
        if self.abort_reason is None and self.phase in (Phase.PREPARATION, Phase.RETRACTION, Phase.EXECUTION):
            self.abort_reason = reason
            self._enter(Phase.WRAP_UP, self._now)
            if reason == "com_margin" and self.wrapup_stage == 0 and self._tk is not None:
                # Balance is being lost: put the foot down right below it to widen the support
                # polygon, instead of first carrying it back to its stand place.
                toe = self._tk.toe
                self.wrapup_landing = np.array([toe[0], toe[1], self.toe0[2]])
                self._next_wrapup_stage(self._now, stage=1)

    # ------------------------------------------------------------------ helpers

    def _enter(self, phase: Phase, t: float) -> None:
        if self.phases:
            self.phases[-1]["end_s"] = round(t, 4)
        self.phase = phase
        self.phase_start = t
        self._now = t
        if phase is Phase.WRAP_UP:
            self.wrapup_stage = 0
            self._return_route = None
            self.wrapup_stage_start = t
            self._wrapup_hold = self._tk.toe.copy() if self._tk is not None else self.toe_stance
            if self._tk is not None and self._tk.toe[2] < self.toe0[2] + 0.005:
                # Broken off before the foot left the ground: only bring the CoM back.
                self.wrapup_stage = 2
                self.wrapup_com_start = self._tk.com[:2].copy()
        self.phases.append({"name": phase.value, "start_s": round(t, 4), "end_s": None})

    def _foot_yaw(self, hit_direction: FloatArray) -> float:
        """Toe yaw target [rad]: along v_h, clipped to ``max_foot_yaw``."""
        limit = self.config.max_foot_yaw
        return float(np.clip(math.atan2(hit_direction[1], hit_direction[0]), -limit, limit))

    def _servo_command(self, tk: TickKinematics, reading: SensorReading) -> FloatArray:
        """The servo targets: the planned joints u, or with ``servo_feedforward`` u led by the
        servos' static sag (:mod:`wbc_kick.control.feedforward`, at this tick's rooted configuration)."""
        assert self.u is not None
        if not self.config.servo_feedforward:
            return self.u.copy()
        forces = reading.fsr
        total = float(forces.sum())
        share = float(forces[self._support_fsr].sum()) / total if total > 0.1 * self._weight else 0.0
        offset = self._feedforward.offset(tk.q, share)
        return np.clip(self.u + offset, self.lower, self.upper)

    def _actuated_from_reading(self, reading: SensorReading) -> FloatArray:
        return self.kin.actuated_from_q(self.kin.q_from_naoqi(reading.joint_positions))

    def _measured_com(self, reading: SensorReading) -> FloatArray:
        """CoM from encoders + IMU in the gravity-aligned Σ_sup [m]."""
        q = root_at_sole(self.kin, self.kin.q_from_naoqi(reading.joint_positions), self.support)
        com = pin.centerOfMass(self.kin.model, self._meas_data, q)
        torso = self._meas_data.oMi[1].rotation
        return measured_com(np.asarray(com), torso, reading.imu_orientation)

    def _support_cop(self, reading: SensorReading) -> FloatArray | None:
        """Centre of pressure of the support sole's FSRs in Σ_sup [m]; None unless it carries at
        least half the robot's weight (the sole is then flat and Σ_sup is the sole's frame)."""
        forces = reading.fsr[self._support_fsr]
        total = float(forces.sum())
        if total < 0.5 * self._weight:
            return None
        return np.asarray(forces @ self._support_fsr_xy / total)

    def _com_midpoint(self) -> FloatArray:
        tk = tick_kinematics(self.kin, self.u if self.u is not None else self.u_stance, self.support)
        return self._double_polygon(tk).centroid

    def _double_polygon(self, tk: TickKinematics) -> SupportPolygon:
        """Both soles' hull; the kicking sole is on the ground only at its stand place, so it is
        computed once."""
        if self._double is None:
            pts = np.vstack([sole_footprint(self.support),
                             transform_footprint(self.foot, tk.kick_rotation, tk.kick_sole)])
            self._double = SupportPolygon.from_points(pts)
        return self._double

    def _record(self, t: float, tk: TickKinematics, targets: Targets, com_meas: FloatArray,
                solution: TickSolution, elapsed: float) -> None:
        self._now = t
        p_r = self.plan.retraction.point if self.plan is not None else np.full(3, np.nan)
        g_hat = self.plan.retraction.g_hat if self.plan is not None else math.nan
        gap = math.nan
        if self.plan is not None and self.phase is Phase.RETRACTION:
            geometry = self.plan.geometry
            f_toe = float(f_delta(tk.toe, geometry.foot_target, geometry.hit_direction, self.config.delta))
            gap = self.plan.retraction.f_delta - f_toe
        self.records.append(TickRecord(
            time=t, phase=self.phase.value, status=solution.status, build_time_s=solution.build_time_s,
            solve_time_s=solution.solve_time_s, iterations=solution.iterations, toe=tk.toe, toe_target=targets.toe,
            com_model=tk.com, com_measured=com_meas, retraction_point=p_r, g_hat=g_hat, fdelta_gap=gap,
            violation=solution.constraint_violation, controller_time_s=elapsed))


@dataclass
class ToeRoute:
    """A polyline [m] the toe target runs along from rest to rest: trapezoidal speed, at most
    ``speed`` [m/s], speeding up and braking at ``acceleration`` [m/s²]. A step in foot speed
    would jerk the support foot off its contact, at the start and at the end of a swing."""

    points: FloatArray
    speed: float
    acceleration: float

    def __post_init__(self) -> None:
        self.arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.points, axis=0), axis=1))])
        self.s = 0.0
        self.velocity = 0.0

    @property
    def finished(self) -> bool:
        return self.s >= self.arc[-1]

    def advance(self, dt: float) -> FloatArray:
        """Move on by one tick of ``dt`` [s]; the new target point."""
        a = self.acceleration
        braking = math.sqrt(2.0 * a * max(self.arc[-1] - self.s, 0.0)) + a * dt
        self.velocity = min(self.velocity + a * dt, self.speed, braking)
        self.s = min(self.s + self.velocity * dt, float(self.arc[-1]))
        return np.array([np.interp(self.s, self.arc, self.points[:, k]) for k in range(self.points.shape[1])])


def _smooth(s: float) -> float:
    """Cosine ramp 0 → 1 on s ∈ [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * s)
