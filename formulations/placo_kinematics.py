"""``placo``: Rhoban's PlaCo ``KinematicsSolver`` on the tick's tasks and constraints.

A peer, not a port: PlaCo builds and solves its own weighted QP over Δq (all 32 velocity
coordinates, free flyer included) from its own Pinocchio model of the same URDF. Each tick the
robot state is set to the tick's configuration rooted at the support sole (``context.kinematics.q``:
joint angles from u, both HipYawPitch joints at u's one value, base such that the support sole is
the world origin, i.e. Σ_sup) and the persistent tasks get the tick's targets:

* support sole: hard frame task at the identity (the base follows the joints);
* kicking toe: soft position tasks (xy and z masks, the target clipped to the tick's toe step);
* kicking sole: soft orientation tasks, tilt (xy mask) and yaw (z mask); torso: soft orientation;
* CoM: soft xy and height tasks; posture: a joints task for the legs and one for the rest; L2
  regularisation of the joints (the coupled RHipYawPitch is not counted twice); the step change:
  a joints task towards u + Δu_last (the last tick's step);
* HipYawPitch: the URDF's ``mimic`` tag is not used by PlaCo (it loads RHipYawPitch as a free
  joint), so a hard gear task keeps ΔRHipYawPitch = ΔLHipYawPitch;
* constraints: PlaCo's CoM polygon constraint (hard, same polygon and margin), the same
  constraint in its DCM form for the capture-point rows (ω of the tick), its joint and
  velocity limits (dt = 0.01 s, limits = the context's), and one joint-space half-space
  constraint holding the toe clearance and the reachable-grid box (rows from the tick's
  linearised toe Jacobian, as the QP has them).

PlaCo has no task on the centroidal angular momentum, so the QP's yaw-momentum term (the arms
swinging against the kicking leg) is absent here: placo's kicks twist the support foot more.

Soft task weights are the TaskWeights as they are (PlaCo adds w ‖A Δq − b‖², the QP's
:class:`~wbc_kick.control.qp.LeastSquares` convention). One ``solver.solve(True)`` per tick; Δu is read back
from the integrated joint angles (HipYawPitch from LHipYawPitch).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import placo
from numpy.typing import NDArray

from wbc_kick.arrays import FloatArray
from wbc_kick.control.formulation import TickSolution, checked_solution
from wbc_kick.control.limits import INF, capture_point_gain, reachable_box_constraint
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.tick import TickContext, clipped_toe_target, toe_weights
from wbc_kick.errors import ConfigError
from wbc_kick.geometry import yaw_rotation
from wbc_kick.model import nao_data as nd
from wbc_kick.model.files import model_file
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import SOLE_FRAME, TOE_FRAME


@dataclass(frozen=True)
class PlacoSettings:
    """Settings of the PlaCo formulation.

    Attributes:
        dt: solver time step for the velocity limits [s] (the control period).
    """

    dt: float = 0.01

    def __post_init__(self) -> None:
        for name in ("dt",):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"placo {name} must be a finite number > 0, got {value!r}")


def placo_robot(context: TickContext, dt: float) -> tuple[Any, Any]:
    """placo's robot of ``nao.urdf`` at the tick's rooted configuration and a ``KinematicsSolver``
    with the context's joint limits [rad] and velocity limits (step / ``dt`` [rad/s]), both HipYawPitch
    joints included (shared by this formulation and the benchmark's native placo peer)."""
    robot = placo.RobotWrapper(str(model_file("nao.urdf")), placo.Flags.ignore_collisions)
    robot.state.q = context.kinematics.q
    robot.update_kinematics()
    solver = placo.KinematicsSolver(robot)
    solver.dt = dt
    solver.enable_joint_limits(True)
    solver.enable_velocity_limits(True)
    for name, lower, upper, step in zip(nd.ACTUATED_JOINT_NAMES, context.joint_lower, context.joint_upper,
                                        context.max_step, strict=True):
        for joint in ((name, nd.COUPLED_JOINT) if name == nd.COUPLING_MASTER else (name,)):
            robot.set_joint_limits(joint, float(lower), float(upper))
            robot.set_velocity_limit(joint, float(step) / dt)
    return robot, solver


class _PlacoTasks:
    """The persistent PlaCo robot, solver, tasks and constraints of one support foot."""

    def __init__(self, kin: NaoKinematics, support: str, kick: str, context: TickContext, dt: float) -> None:
        self.robot, solver = placo_robot(context, dt)
        if list(self.robot.model.names) != list(kin.model.names):
            raise RuntimeError("placo's model of nao.urdf orders its joints unlike NaoKinematics")
        self.support = support
        self.limits = {n: (float(lo), float(hi)) for n, lo, hi in
                       zip(nd.ACTUATED_JOINT_NAMES, context.joint_lower, context.joint_upper, strict=True)}
        self.steps = [float(step) for step in context.max_step]
        self.widened: set[str] = set()

        sole = solver.add_frame_task(SOLE_FRAME[support], np.eye(4))
        sole.configure("support_sole", "hard", 1.0)
        gear = solver.add_gear_task()
        gear.set_gear(nd.COUPLED_JOINT, nd.COUPLING_MASTER, 1.0)
        gear.configure("hip_yaw_pitch", "hard", 1.0)

        self.toe_xy = self._masked(solver.add_position_task(TOE_FRAME[kick], np.zeros(3)), "toe_xy", "xy")
        self.toe_z = self._masked(solver.add_position_task(TOE_FRAME[kick], np.zeros(3)), "toe_z", "z")
        self.tilt = self._masked(solver.add_orientation_task(SOLE_FRAME[kick], np.eye(3)), "foot_tilt", "xy")
        self.yaw = self._masked(solver.add_orientation_task(SOLE_FRAME[kick], np.eye(3)), "foot_yaw", "z")
        self.torso = solver.add_orientation_task("torso", np.eye(3))
        self.com_xy = self._masked(solver.add_com_task(np.zeros(3)), "com_xy", "xy")
        self.com_z = self._masked(solver.add_com_task(np.zeros(3)), "com_height", "z")
        self.posture: list[tuple[Any, NDArray[np.int_]]] = []
        # One joints task per group of the controller's posture weights: the legs and the rest.
        # The weights are set every tick (the legs' weight changes near a grid cell's posture).
        legs = np.array([("Hip" in n or "Knee" in n or "Ankle" in n) for n in nd.ACTUATED_JOINT_NAMES])
        for name, group in (("posture_legs", legs), ("posture_upper", ~legs)):
            task = solver.add_joints_task()
            task.configure(name, "soft", 1.0)
            self.posture.append((task, np.flatnonzero(group)))
        regularisation = solver.add_regularization_task(float(context.weights.regularisation))
        regularisation.set_joint_weight(nd.COUPLED_JOINT, 0.0)  # the pair is one coordinate of u
        # w_s ‖Δq − Δu_last‖²: a joints task whose target is where the last tick's step would go on to.
        self.step_change = solver.add_joints_task()
        self.step_change.configure("step_change", "soft", float(context.step_change))
        self.polygon = solver.add_com_polygon_constraint(self._clockwise(context), context.com_margin)
        self.polygon.configure("com_polygon", "hard", 1.0)
        # The QP's capture-point rows: PlaCo's DCM variant of the same polygon constraint,
        # ξ = c + J Δq / (ω dt) (it leaves out the QP's J Δq term, which is ω dt ≈ 6 % of ξ's move).
        self.capture_point = solver.add_com_polygon_constraint(self._clockwise(context), context.capture_point_margin)
        self.capture_point.dcm = True
        self.capture_point.configure("capture_point", "hard", 1.0)
        self.half_spaces = solver.add_joint_space_half_spaces_constraint(np.zeros((1, self.robot.model.nq)),
                                                                         np.ones(1))
        self.half_spaces.configure("toe_clearance_and_grid", "hard", 1.0)
        self.solver = solver
        #: q index of each actuated coordinate (its master's for the hip pair).
        self.q_index = kin.q_index[[nd.JOINT_NAMES.index(n) for n in nd.ACTUATED_JOINT_NAMES]]

    @staticmethod
    def _masked(task: Any, name: str, axes: str) -> Any:
        task.configure(name, "soft", 1.0)
        task.mask.set_axises(axes)
        return task

    @staticmethod
    def _clockwise(context: TickContext) -> list[FloatArray]:
        """The polygon's vertices clockwise (PlaCo's convention; ours are counter-clockwise)."""
        return [np.array(v, dtype=float) for v in context.polygon.vertices[::-1]]

    def update(self, context: TickContext, toe_target: FloatArray, toe_weights: FloatArray) -> None:
        """Set the robot state and every task and constraint to this tick's numbers."""
        tk = context.kinematics
        w = context.weights
        self._widen_limits(tk.u)
        self.robot.state.q = tk.q
        self.robot.update_kinematics()
        self.toe_xy.target_world = toe_target
        self.toe_z.target_world = toe_target
        self.toe_xy.configure("toe_xy", "soft", float(toe_weights[0]))
        self.toe_z.configure("toe_z", "soft", float(toe_weights[2]))
        foot = yaw_rotation(context.foot_yaw)
        self.tilt.R_world_frame = foot
        self.yaw.R_world_frame = foot
        self.tilt.configure("foot_tilt", "soft", float(w.foot_tilt))
        self.yaw.configure("foot_yaw", "soft", float(w.foot_yaw))
        self.torso.R_world_frame = np.asarray(context.torso_target, dtype=float)
        self.torso.configure("torso", "soft", float(w.torso))
        self.com_xy.target_world = context.com_target
        self.com_z.target_world = context.com_target
        self.com_xy.configure("com_xy", "soft", float(w.com))
        self.com_z.configure("com_height", "soft", float(w.com_height))
        weights = np.asarray(context.posture_weights, dtype=float)
        for (task, indices), name in zip(self.posture, ("posture_legs", "posture_upper"), strict=True):
            # The controller's weights are uniform within each group; a mixed group takes its mean.
            task.configure(name, "soft", float(weights[indices].mean()))
            for k in indices:
                task.set_joint(nd.ACTUATED_JOINT_NAMES[k], float(context.posture_reference[k]))
        self.step_change.configure("step_change", "soft", float(context.step_change))
        for k, name in enumerate(nd.ACTUATED_JOINT_NAMES):
            self.step_change.set_joint(name, float(tk.u[k] + context.last_step[k]))
        self.polygon.polygon = self._clockwise(context)
        self.polygon.margin = float(context.com_margin)
        self.capture_point.polygon = self._clockwise(context)
        self.capture_point.margin = float(context.capture_point_margin)
        self.capture_point.omega = capture_point_gain(tk, context.dt)[0]
        self.half_spaces.A, self.half_spaces.b = self._toe_half_spaces(context)

    def _widen_limits(self, u: FloatArray) -> None:
        """A joint more than one velocity step outside its limit gets the limit moved to one step
        back from u for this tick (PlaCo's position and velocity rows would contradict each other);
        closer to the limit PlaCo's own rows already move it back, as the QP does."""
        for k, name in enumerate(nd.ACTUATED_JOINT_NAMES):
            lower, upper = self.limits[name]
            step = self.steps[k]
            lo, hi = min(lower, float(u[k]) + step), max(upper, float(u[k]) - step)
            widened = (lo, hi) != (lower, upper)
            if widened or name in self.widened:
                for joint in ((name, nd.COUPLED_JOINT) if name == nd.COUPLING_MASTER else (name,)):
                    self.robot.set_joint_limits(joint, lo, hi)
                (self.widened.add if widened else self.widened.discard)(name)

    def _toe_half_spaces(self, context: TickContext) -> tuple[FloatArray, FloatArray]:
        """Rows A q ≤ b: toe height ≥ min and the grid box, linearised with the tick's J_toe."""
        tk = context.kinematics
        box = reachable_box_constraint(tk, context.grid)
        rows: list[FloatArray] = []
        bounds: list[float] = []
        lower = box.lower.copy()
        lower[2] = max(lower[2], context.toe_height_min - tk.toe[2])
        q_u = tk.u  # the rows act on the actuated angles: J Δu ≤ r  ⇔  J u' ≤ r + J u
        for axis in range(3):
            J = tk.J_toe[axis]
            if box.upper[axis] < INF:
                rows.append(J)
                bounds.append(float(box.upper[axis] + J @ q_u))
            if lower[axis] > -INF:
                rows.append(-J)
                bounds.append(float(-lower[axis] - J @ q_u))
        A = np.zeros((max(len(rows), 1), self.robot.model.nq))
        b = np.ones(max(len(rows), 1))
        for i, (row, bound) in enumerate(zip(rows, bounds, strict=True)):
            A[i, self.q_index] = row
            b[i] = bound
        return A, b

    def joint_targets(self) -> FloatArray:
        """The 25 actuated joint angles after the last applied solve [rad]."""
        return np.asarray(self.robot.state.q, dtype=float)[self.q_index]

    def hip_gap(self) -> float:
        """|RHipYawPitch − LHipYawPitch| after the last applied solve [rad] (the gear keeps it 0)."""
        return abs(self.robot.get_joint(nd.COUPLED_JOINT) - self.robot.get_joint(nd.COUPLING_MASTER))


class PlacoFormulation:
    """PlaCo's kinematics solver as a per-tick formulation."""

    name = "placo"

    def __init__(self, **settings: object) -> None:
        self.settings = PlacoSettings(**settings)  # type: ignore[arg-type]
        self._kin: NaoKinematics | None = None
        self._tasks: dict[str, _PlacoTasks] = {}
        #: |RHipYawPitch − LHipYawPitch| in PlaCo's robot after the last solve [rad].
        self.last_hip_gap = 0.0

    def reset(self) -> None:
        """PlaCo keeps no warm start; the robot and tasks are kept (they are reset every tick)."""

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        context = problem.context
        if not isinstance(context, TickContext):
            return checked_solution(problem, None, "error", 0.0, 0.0, None, "placo needs problem.context (TickContext)")
        try:
            tasks = self._tasks_for(context)
            tasks.update(context, clipped_toe_target(context), toe_weights(context))
            t1 = time.perf_counter()
            tasks.solver.solve(True)
            t2 = time.perf_counter()
            x = tasks.joint_targets() - context.kinematics.u
            self.last_hip_gap = tasks.hip_gap()
        except Exception as exc:  # PlaCo raises on an infeasible QP; a failed tick, not a crash
            message = str(exc) or type(exc).__name__
            status = "infeasible" if "infeasible" in message.lower() else "error"
            return checked_solution(problem, None, status, time.perf_counter() - t0, 0.0, None, message)
        # placo does not report an iteration count (one solve of its QP per tick, not counted).
        return checked_solution(problem, x, "solved", t1 - t0, t2 - t1, None, "placo solve")

    def _tasks_for(self, context: TickContext) -> _PlacoTasks:
        support = context.kinematics.support
        if support not in self._tasks:
            if self._kin is None:
                self._kin = NaoKinematics()
            self._tasks[support] = _PlacoTasks(self._kin, support, context.kinematics.kick, context,
                                               self.settings.dt)
        return self._tasks[support]



def create(**settings: object) -> PlacoFormulation:
    """Registry factory."""
    return PlacoFormulation(**settings)
