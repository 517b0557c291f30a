"""The adaptive kick (paper §II.A): four phases, break-off into wrap-up at any tick.

    preparation → retraction → execution → wrap-up → done
          └───────────┴──────────┴─→ wrap-up (break-off, with a reason)

Each tick :meth:`KickController.tick` reads the sensors and the ball estimate, lets the current phase
set the targets (:class:`~wbc_kick.control.phase.Targets`), builds one QP (:mod:`~wbc_kick.control.tasks`,
:mod:`~wbc_kick.control.limits`) and solves it with the configured formulation. The command is
u ← u + Δu on the commanded joint targets (the kinematics are evaluated there, once per tick). Nothing
in here raises: a failed solve holds the last command and is counted; repeated failures break it off.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wbc_kick.arrays import FloatArray, clip
from wbc_kick.control.aimed_planning import AimedPlanner
from wbc_kick.control.cell_posture import LEGS, CellPostures
from wbc_kick.control.config import KickConfig
from wbc_kick.control.execution import across_lean, execution_route
from wbc_kick.control.feedforward import ServoFeedforward
from wbc_kick.control.foot_yaw import FootYawTarget
from wbc_kick.control.formulation import Formulation, TickSolution
from wbc_kick.control.kick_grids import KickGrids, SwingGridChoice
from wbc_kick.control.kinematics_backend import tick_kinematics_backend
from wbc_kick.control.phase import BREAKABLE, Phase, Targets, TickRecord, tick_record
from wbc_kick.control.plan_memo import PlanMemo
from wbc_kick.control.problem import TickQP
from wbc_kick.control.proprioception import Proprioception
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.sources import HeadTargetSource, ToeTargetSource
from wbc_kick.control.stabilizer import BodyInclinationController
from wbc_kick.control.tick import TickKinematics
from wbc_kick.control.toe_route import ToeRoute, smooth
from wbc_kick.control.wrapup import TOE_ABOVE_SOLE, BothFeetPolygon, WrapUp
from wbc_kick.errors import InvalidRequestError
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import BallEstimate, SensorReading
from wbc_kick.model.stance import arms_out, other_foot, single_support_stance
from wbc_kick.model.support import SupportPolygon, sole_footprint
from wbc_kick.reach.aim import AimedKick, aim_in_grid
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.kick_model import KickModel
from wbc_kick.reach.obstacle import Obstacle
from wbc_kick.reach.planner import KickPlan
from wbc_kick.reach.request import KickGeometry
from wbc_kick.reach.retraction import MAX_RETRACTION_DISTANCE, HillClimb, f_delta_gradient, g_hat, layer_height

#: The ball counts as lying still below this speed [m/s] (the execution starts only then).
BALL_AT_REST = 0.05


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
        dt: control period [s].
        obstacle: an opponent's leg on the floor (the grid's cells it blocks are masked), or None.
        toe_source: a toe target replacing the planned retraction (no ball is planned for; the stage-2
            grid generator, the stabiliser experiment).
        head_source: the head's (yaw, pitch) target [rad], asked every tick (a camera observer keeping the
            ball in view), or None to hold the stance's.
        posture_grid: the grid whose stage-1 postures guide the legs (None: the kicking foot's; the stage-2
            generator passes the grid it verifies).
        kick_model: aims the swing when the execution starts (:mod:`~wbc_kick.reach.aim`), or None.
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
    toe_source: ToeTargetSource | None = None
    head_source: HeadTargetSource | None = None
    posture_grid: ReachableGrid | None = None
    kick_model: KickModel | None = None

    def __post_init__(self) -> None:
        self.support = other_foot(self.foot)
        self.cells = KickGrids.build(self.grids[self.foot], self.obstacle, self.config)
        self.grid = self.cells.planning  # the grid this tick's plan and swing move in
        self.turned_in_needed = False  # the request is reachable only in the turned-in cells (turned_in_fallback)
        self.phase, self.phase_start = Phase.PREPARATION, 0.0
        self.phases: list[dict[str, Any]] = []
        self.abort_reason: str | None = None
        self.withdrawn, self.qp_failures = False, 0
        #: Ticks that raised inside the controller (each held the last command), and the last message.
        self.tick_errors, self._consecutive_failures = 0, 0
        self.error_message: str | None = None
        self.stabilizer = BodyInclinationController(self.config.stabilizer)
        self._feedforward = ServoFeedforward(self.kin)
        self.kinematics = tick_kinematics_backend(self.kin, self.support, self.config.kinematics)
        self.sensing = Proprioception(self.kin, self.support, self.kinematics)
        c = self.config
        self.foot_yaw = FootYawTarget(c.max_foot_yaw, c.max_foot_yaw_in, self.foot, c.max_foot_yaw_in_lateral,
                                      c.far_reach_yaw, c.far_reach_lateral)
        self.swing_grid = SwingGridChoice(self.cells, self.foot_yaw, self.foot)
        self.cell_postures = CellPostures(self.kin, (self.posture_grid or self.cells.free).prepare(), self.foot)
        # The one-leg stance with the arms as they stand (the posture once the kick is done):
        self._u_arms_in = self.kin.actuated_from_q(single_support_stance(self.kin, self.support, c.lift_height))
        self.u_stance = arms_out(self._u_arms_in, c.arm_abduction)
        tk = self.kinematics(self.u_stance)
        self.toe_stance, self.com_support = tk.toe.copy(), tk.com[:2].copy()
        self.support_polygon = SupportPolygon.from_points(sole_footprint(self.support))
        self.qp = TickQP(self.kin, c, self.u_stance, self.support, self.dt, self.head_source,
                         self.kinematics.qp_function)
        self.lower, self.upper, self.max_step = self.qp.lower, self.qp.upper, self.qp.max_step
        self.u: FloatArray | None = None
        self.last_step = np.zeros(len(self.u_stance))  # the last tick's Δu [rad] (the step_change term)
        self.plan: KickPlan | None = None
        self.plans = PlanMemo(self.config.replan_distance)
        self.planner = AimedPlanner(self.config, self.foot, self.ball_radius, self.kick_model)
        #: The execution's toe route (grid path to p_f and on through the ball).
        self.route: ToeRoute | None = None
        self.both_feet = BothFeetPolygon(self.support, self.foot)
        self.wrapup = WrapUp(c, self.foot, self.dt, self.toe_stance, self.com_support, self.support_polygon,
                             self.both_feet)
        self._toe_history: list[FloatArray] = []
        self.climb = HillClimb()  # the retraction's hill-climb, its scores kept per plan
        #: Times the f_δ ascent stalled on a poor local optimum and handed over to the grid argmax.
        self.retraction_handovers = 0
        #: The commanded toe [m, Σ_sup] when execution started (None before).
        self.execution_start_toe: FloatArray | None = None
        #: The swing's command from the kick model (None without a model or before execution).
        self.aim: AimedKick | None = None
        #: The swing's p_f and v_h from execution start on: the plan's, or the aimed ones.
        self.swing: KickGeometry | None = None
        self.last_ball: BallEstimate | None = None
        self._now, self.t0, self._tracking_argmax = 0.0, 0.0, False
        self._tk: TickKinematics | None = None
        #: Whether this tick's targets keep the robot on the support foot alone.
        self.single_support = False
        self.toe0, self.com0 = self.toe_stance.copy(), self.com_support.copy()
        self.com_height = float(tk.com[2])
        if self.kick_model is not None:
            self.kick_model.prepare()  # its one-off solve belongs to the set-up, not to the execution's first tick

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
        """One control tick: 25 servo targets [rad]. Never raises: a tick that fails (a bug, an
        impossible number) holds the last command, keeps the message and breaks the kick off."""
        try:
            return self._tick(reading, ball)
        except Exception as exc:  # nothing may raise inside the control loop
            self.tick_errors += 1
            self.error_message = f"{type(exc).__name__}: {exc}"
            self._break_off("error")
            held = self.u if self.u is not None else self.sensing.actuated(reading)
            return np.asarray(held, dtype=float).copy()

    def _tick(self, reading: SensorReading, ball: BallEstimate) -> FloatArray:
        t_start = time.perf_counter()
        if self.u is None:
            self.u, self.t0 = self.sensing.actuated(reading), reading.time
            self.wrapup.stand_posture = self.u.copy()
            tk0 = self.kinematics(self.u)
            self.toe0 = tk0.toe.copy()
            self.com0 = self.both_feet.at(tk0).centroid
            self.com_height = float(tk0.com[2])
            self._enter(Phase.PREPARATION, 0.0)
        t = self._now = reading.time - self.t0
        self.last_ball = ball
        clock = time.perf_counter
        marks = [t_start]  # the start of each stage (TICK_STAGES); the first includes the first tick's set-up
        com_meas = self.sensing.com(reading)
        marks.append(clock())
        tk = self.kinematics(self.u)
        self._tk = tk
        marks.append(clock())
        targets = self._phase_targets(t, tk, ball)
        self._apply_cell_posture(tk, targets)
        marks.append(clock())
        self.single_support = targets.polygon is self.support_polygon
        if self.single_support:
            # A sole rocking after the kick pins the CoP at an edge (Proprioception.support_cop).
            cop = self.sensing.support_cop(reading, flat_only=self.phase is Phase.WRAP_UP)
            inclination, offset = self.stabilizer.update(com_meas, targets.com_xy, cop)
        else:
            inclination, offset = self.stabilizer.relax()
        targets.com_xy = targets.com_xy + offset
        self._check_balance(t, com_meas, targets)
        torso_target = BodyInclinationController.rotation(inclination)
        marks.append(clock())
        problem = self.build_problem(tk, targets, torso_target)
        marks.append(clock())
        solution = self._solve(problem)
        marks.append(clock())
        self.u, self.last_step = self.u + solution.x, solution.x.copy()  # x may be a solver's buffer
        command = self._servo_command(tk, reading)
        self.records.append(tick_record(t, self.phase, tk, targets, com_meas, solution, self.plan,
                                        self.config.delta, marks))
        return command

    # ------------------------------------------------------------------ the QP

    def build_problem(self, tk: TickKinematics, targets: Targets, torso_target: FloatArray) -> TickProblem:
        """Assemble this tick's QP from the phase's targets (:class:`~wbc_kick.control.problem.TickQP`)."""
        return self.qp.build(tk, targets, torso_target, self.com_height, self.plan, self.phase is Phase.RETRACTION,
                             self.last_step)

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
        if self._consecutive_failures >= self.config.max_qp_failures and self.phase in BREAKABLE:
            self._break_off("qp_failure")
        return TickSolution(np.zeros(problem.n), solution.status, solution.build_time_s, solution.solve_time_s,
                            solution.iterations, solution.primal_residual, solution.constraint_violation,
                            solution.message)

    # ------------------------------------------------------------------ phases

    def _phase_targets(self, t: float, tk: TickKinematics, ball: BallEstimate) -> Targets:
        if self.toe_source is not None and self.phase is Phase.RETRACTION:
            return Targets(toe=self.toe_source.toe_target(self.toe_stance), com_xy=self.com_support,
                           polygon=self.support_polygon, toe_step=self.config.retraction_speed * self.dt, grid=None,
                           toe_height_min=TOE_ABOVE_SOLE + self.config.clearance)
        if self.phase in (Phase.PREPARATION, Phase.RETRACTION) and self.active and self.toe_source is None:
            self._check_request(t, ball)
        elapsed = t - self.phase_start
        if self.phase is Phase.PREPARATION:
            return self._preparation(t, elapsed, tk)
        if self.phase is Phase.RETRACTION:
            return self._retraction(t, elapsed, tk)
        if self.phase is Phase.EXECUTION:
            return self._execution(t, elapsed, tk)
        if self.phase is Phase.WRAP_UP:  # the foot back over its stand place, down, the CoM back between the feet
            targets, done = self.wrapup.targets(t, tk, self.toe0, self.com0)
            if done:
                self._enter(Phase.DONE, t)
            return targets
        return Targets(toe=self.toe0, com_xy=self.com0, polygon=self.both_feet.at(tk), toe_height_min=-1.0,
                       posture_reference=self._u_arms_in)

    def _preparation(self, t: float, elapsed: float, tk: TickKinematics) -> Targets:
        """Shift the CoM over the support foot, lift the kicking foot, hold."""
        c = self.config
        s_shift = smooth(elapsed / c.shift_time)
        com_xy = (1 - s_shift) * self.com0 + s_shift * self.com_support
        if elapsed < c.shift_time:
            return Targets(toe=self.toe0, com_xy=com_xy, polygon=self.both_feet.at(tk))
        s_lift = smooth((elapsed - c.shift_time) / c.lift_time)
        toe = (1 - s_lift) * self.toe0 + s_lift * self.toe_stance
        if elapsed >= c.shift_time + c.lift_time + c.hold_time:
            self._enter(Phase.RETRACTION, t)
        return Targets(toe=toe, com_xy=com_xy, polygon=self.support_polygon)

    def _retraction(self, t: float, elapsed: float, tk: TickKinematics) -> Targets:
        """Adapt to the current request: per-cycle hill-climb of f_δ over the grid cells ("climb"),
        f_δ gradient ascent inside the QP ("ascent"), or track the grid argmax ("argmax")."""
        c = self.config
        plan = self.plan
        assert plan is not None  # _check_request set it or broke off
        p_f, v_h = plan.geometry.foot_target, plan.geometry.hit_direction
        height = layer_height(self.grid, p_f)
        step = c.retraction_speed * self.dt
        targets = Targets(toe=np.array([*plan.retraction.point[:2], height]), com_xy=self.com_support,
                          polygon=self.support_polygon, foot_yaw=self.foot_yaw(self.grid, plan.geometry),
                          toe_step=step, grid=self.grid, toe_height_min=TOE_ABOVE_SOLE + c.clearance,
                          foot_tilt=c.weights.foot_tilt if self.turned_in_needed else c.weights.foot_tilt_retraction,
                          foot_weight=c.weights.foot_retraction, step_change=c.weights.step_change)
        if c.retraction_mode == "ascent" and not self._tracking_argmax:
            targets.ascent_gradient = f_delta_gradient(tk.toe, p_f, v_h, c.delta)
            targets.ascent_step = step
        elif c.retraction_mode == "climb" and not self._tracking_argmax:
            cell = self.climb.step(self.grid, tk.toe, p_f, v_h, c.delta, height, max_distance=MAX_RETRACTION_DISTANCE)
            if cell is not None:
                targets.toe = np.array([cell[0], cell[1], height])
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
        # The swing is planned for where the ball lies: while it rolls, the foot keeps adapting (it
        # either comes to rest within reach, or leaves it and the kick breaks off as unreachable).
        ball_at_rest = self.last_ball is None or float(np.linalg.norm(self.last_ball.velocity[:2])) < BALL_AT_REST
        due = settled or elapsed >= c.retraction_max_time
        if not c.hold_retraction and elapsed >= c.retraction_min_time and due and ball_at_rest:
            self._start_execution(t, tk)
        return targets

    def _start_execution(self, t: float, tk: TickKinematics) -> None:
        assert self.plan is not None
        self.swing = geometry = self.swing_geometry(tk.toe)
        if self.aim is not None and self.aim.error_deg > self.config.precision_max_deg:
            return self._break_off("low_precision")  # the kick model expects this swing to miss its direction
        self.execution_start_toe = tk.toe.copy()
        turned_in = self.cells.turned_in if self.config.turned_in_cells or self.turned_in_needed else None
        self.route = execution_route(self.grid, tk.toe, geometry, self.config, self.obstacle is not None, self.foot,
                                     turned_in)
        self._arrival: float | None = None
        self._enter(Phase.EXECUTION, t)

    def swing_geometry(self, toe: FloatArray) -> KickGeometry:
        """The swing's p_f and v_h: the plan's, or with a kick model the aimed ones (the commanded
        direction whose predicted ball direction is the request, :func:`~wbc_kick.reach.aim.aim_kick`)."""
        assert self.plan is not None
        if self.kick_model is None:
            return self.plan.geometry
        self.aim = aim_in_grid(self.kick_model, self.plan.request, toe, self.foot, self.ball_radius, self.grid,
                               self.config.follow_through, self.config.toe_lift)
        return self.aim.geometry

    def _execution(self, t: float, elapsed: float, tk: TickKinematics) -> Targets:
        """Move the toe along the grid's shortest path to p_f and through the ball."""
        assert self.route is not None and self.plan is not None and self.swing is not None
        c = self.config
        target = self.route.advance(self.dt)
        yaw = self.foot_yaw(self.grid, self.swing)
        arrived = self.route.finished and np.linalg.norm(tk.toe - self.route.points[-1]) < 0.015
        if arrived and self._arrival is None:
            self._arrival = elapsed
        # The servos lag the commanded toe: dwell at the end so the real foot gets through the ball.
        dwelt = self._arrival is not None and elapsed - self._arrival >= c.execution_dwell
        if dwelt or elapsed > c.execution_timeout:
            self._enter(Phase.WRAP_UP, t)
        lean = across_lean(self.swing.hit_direction, self.foot, c.across_lean)
        return Targets(toe=target, com_xy=self.com_support + lean, polygon=self.support_polygon,
                       foot_yaw=yaw, foot_weight=c.weights.foot_execution, toe_step=0.05,
                       toe_height_min=TOE_ABOVE_SOLE + c.clearance)

    # ------------------------------------------------------------------ break-off

    def _check_request(self, t: float, ball: BallEstimate) -> None:
        if self.withdrawn or not ball.valid:
            return self._break_off("withdrawn" if self.withdrawn else "ball_lost")
        position = np.asarray(ball.position, dtype=float)
        if self.config.planar:  # the paper's 2-D case: the ball rests on the floor
            position = np.array([position[0], position[1], self.ball_radius])
        try:
            plan = self._plan(position, self.cells.planning)
        except InvalidRequestError:  # an impossible estimate (e.g. below ground) is an unreachable ball
            return self._break_off("unreachable")
        except Exception as exc:  # a bug: break off with reason "error", keep the message (never raise here)
            self.error_message = f"{type(exc).__name__}: {exc}"
            return self._break_off("error")
        needed = self.cells.reach is not None and plan.reachable and not self.plans.plan(
            position, self.direction, self.foot, self.cells.reach, self.planner.reference).reachable
        if needed and not self.config.turned_in_fallback:
            return self._break_off("unreachable")  # turned_in_swing: the request may not need turned-in cells
        self.turned_in_needed = needed
        self.grid = self.swing_grid(plan, needed)
        if self.grid is not self.cells.planning:
            plan = self._plan(position, self.grid)
        if not plan.reachable or plan.retraction.g_hat < self.config.g_hat_min:
            # With an obstacle, the reason is the obstacle when the unmasked grid would do.
            free = self._plan(position, self.cells.free) if self.obstacle is not None else None
            if not plan.reachable:
                return self._break_off("obstacle" if free is not None and free.reachable else "unreachable")
            blocked = free is not None and free.retraction.g_hat >= self.config.g_hat_min
            return self._break_off("obstacle" if blocked else "low_precision")
        if plan is not self.plan and self.config.retraction_mode == "climb":  # on this tick, slow anyway
            p_f, v_h = plan.geometry.foot_target, plan.geometry.hit_direction
            self.climb.prepare(self.grid, p_f, v_h, self.config.delta, float(p_f[2]), MAX_RETRACTION_DISTANCE)
        self.plan = plan
        return None

    def _plan(self, position: FloatArray, grid: ReachableGrid) -> KickPlan:
        """The plan for the ball at ``position`` [m] in ``grid``: the reference plan, or aimed with
        ``aim_in_planning`` (:mod:`~wbc_kick.control.aimed_planning`; no path search: it runs every tick)."""
        return self.plans.plan(position, self.direction, self.foot, grid, self.planner)

    def _check_balance(self, t: float, com_meas: FloatArray, targets: Targets) -> None:
        if self.single_support and self.phase in (Phase.PREPARATION, Phase.RETRACTION, Phase.EXECUTION) and \
                targets.polygon.signed_distance(com_meas[:2]) < -self.config.com_margin_lost:
            self._break_off("com_margin")

    def _break_off(self, reason: str) -> None:
        if self.abort_reason is None and self.phase in BREAKABLE:
            self.abort_reason = reason
            self._enter(Phase.WRAP_UP, self._now)
            if reason == "com_margin" and self.wrapup.stage == 0 and self._tk is not None:
                # Balance is being lost: the foot down right below it widens the support polygon at once.
                self.wrapup.land_here(self._now, self._tk.toe, self.toe0)

    def _enter(self, phase: Phase, t: float) -> None:
        if self.phases:
            self.phases[-1]["end_s"] = round(t, 4)
        self.phase, self.phase_start, self._now = phase, t, t
        if phase is Phase.WRAP_UP:
            self.wrapup.begin(t, self._tk, self.toe0)
        self.phases.append({"name": phase.value, "start_s": round(t, 4), "end_s": None})

    def _apply_cell_posture(self, tk: TickKinematics, targets: Targets) -> None:
        """On one leg (retraction, execution, wrap-up until the foot is down; ``config.cell_posture``)
        the legs, the foot's yaw, the CoM height and the torso follow the stage-1 posture of the
        cell ahead of the toe (:mod:`~wbc_kick.control.cell_posture`)."""
        on_one_leg = self.phase in (Phase.RETRACTION, Phase.EXECUTION) or (
            self.phase is Phase.WRAP_UP and self.wrapup.stage < 2)
        guided = self.phase is Phase.RETRACTION
        pose = self.cell_postures.ahead(tk.toe, targets.toe) if self.config.cell_posture and guided else None
        if pose is None:
            if not on_one_leg:
                self.cell_postures.forget()
            return
        targets.posture_reference = np.where(LEGS, pose.posture, self.u_stance)
        targets.posture_legs = self.config.weights.posture_cell
        targets.foot_yaw, targets.com_height, targets.torso_attitude = pose.foot_yaw, pose.com_height, pose.torso

    def _servo_command(self, tk: TickKinematics, reading: SensorReading) -> FloatArray:
        """The servo targets: u, or with ``servo_feedforward`` u led by the servos' static sag (:mod:`.feedforward`)."""
        assert self.u is not None
        if not self.config.servo_feedforward:
            return self.u.copy()
        return clip(self.u + self._feedforward.offset(tk.J_com[2], self.sensing.support_share(reading)),
                    self.lower, self.upper)
