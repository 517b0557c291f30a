"""One tick's QP (paper §IV): the tasks and limits the phase's targets ask for, over Δu of the 25 joints.

:class:`TickQP` holds what stays fixed over a kick (joint limits [rad], velocity steps [rad per
tick], the posture reference and its weights [1/rad²], the row layout) and builds each tick's
:class:`~wbc_kick.control.qp.TickProblem`, with the :class:`~wbc_kick.control.tick.TickContext`
that formulations solving their own version read.

The problem is the sum of the typed tasks of :mod:`~wbc_kick.control.tasks` and the stack of the
typed limits of :mod:`~wbc_kick.control.limits` (a test checks it against
:func:`~wbc_kick.control.qp.assemble` of them), built the way a 10 ms loop can afford: the
least-squares tasks share one stacked residual (the tick's ``task_rows``), so their Hessian is one
product 2 Jᵀ W J, and the limits are written into a copy of a fixed-shape template (the joint
limits' identity rows never change). Their errors and bounds come from the same functions the
typed pieces use. With the compiled library (:mod:`~wbc_kick.control.compiled_build`) the same
numbers come from one C call instead; this numpy build stays its tested reference and its fallback.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.compiled_build import CompiledQPBuild
from wbc_kick.control.config import KickConfig, TaskWeights
from wbc_kick.control.limits import (
    INF,
    POLYGON_ROWS,
    capture_point_gain,
    joint_step_bounds,
    polygon_rows,
    polygon_upper,
    reachable_box_bounds,
)
from wbc_kick.control.phase import Targets
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.sources import HeadTargetSource
from wbc_kick.control.tasks import (
    ascent_direction,
    com_error,
    foot_orientation_error,
    foot_position_error,
    torso_error,
)
from wbc_kick.control.tick import TickContext, TickKinematics, tick_kinematics
from wbc_kick.model import nao_data as nd
from wbc_kick.model.compiled import CompiledFunction
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.reach.planner import KickPlan

#: Joints the ``posture_upper`` weight applies to (the rest: ``posture_legs``).
UPPER_BODY_PREFIXES = ("Head", "LShoulder", "RShoulder", "LElbow", "RElbow", "LWrist", "RWrist", "LHand", "RHand")


#: The least-squares tasks in the order of their rows in ``TickKinematics.task_rows``, then the
#: ascent term (retraction_mode "ascent" only) and the three diagonal terms.
RESIDUAL_TASKS = ("foot_position", "foot_orientation", "torso_orientation", "com", "yaw_momentum")
DIAGONAL_TASKS = ("posture", "regularisation", "step_change")
#: The constraint blocks, in row order, and their sizes (fixed over a kick: one solver workspace).
ROW_BLOCKS = (("joint_limits", 25), ("com_polygon", POLYGON_ROWS), ("capture_point", POLYGON_ROWS),
              ("clearance", 1), ("reachable_space", 3))

_NAN3 = np.full(3, np.nan)  # "no plan yet" (read-only: the context only reads it)
_NAN3.flags.writeable = False
_ZERO = np.zeros(1)  # the yaw momentum's residual (its target is no momentum)
_ZERO2 = np.zeros(2)  # no ascent step
_ZERO.flags.writeable = _ZERO2.flags.writeable = False
#: A joint offset [rad] that breaks the stance's left-right symmetry (for the rows' structure).
_OFF_SYMMETRY = 0.05 * np.sin(np.arange(1.0, 26.0))


class TickQP:
    """The per-tick QP of one kick.

    Args:
        kin: the controller's kinematic model (joint limits).
        config: the kick's settings (weights, margins).
        u_stance: the one-leg stance posture [rad] (25), the default posture reference.
        support: the support foot (the QP is rooted at its sole).
        dt: control period [s].
        head_source: where the head should look, asked every tick, or None.
        qp_function: the compiled :func:`~wbc_kick.control.compiled_build.tick_qp_function`, which then
            computes the matrices (numpy where it is None, and on a tick it hands back).
    """

    def __init__(self, kin: NaoKinematics, config: KickConfig, u_stance: FloatArray, support: str, dt: float,
                 head_source: HeadTargetSource | None = None, qp_function: CompiledFunction | None = None) -> None:
        self.config = config
        self.u_stance = u_stance
        self.dt = dt
        self.head_source = head_source
        self.max_step = np.array([j.velocity for j in nd.ACTUATED_JOINTS]) * dt
        self.lower = kin.actuated_from_q(kin.model.lowerPositionLimit)
        self.upper = kin.actuated_from_q(kin.model.upperPositionLimit)
        w = config.weights
        self.upper_body = np.array([n.startswith(UPPER_BODY_PREFIXES) for n in nd.ACTUATED_JOINT_NAMES])
        self.posture_weights = np.where(self.upper_body, w.posture_upper, w.posture_legs)
        self.head = [nd.ACTUATED_JOINT_NAMES.index("HeadYaw"), nd.ACTUATED_JOINT_NAMES.index("HeadPitch")]
        n = len(u_stance)
        if n != ROW_BLOCKS[0][1]:
            raise ValueError(f"the tick QP is laid out for {ROW_BLOCKS[0][1]} joints, got {n}")
        self.row_blocks: dict[str, slice] = {}
        start = 0
        for name, rows in ROW_BLOCKS:
            self.row_blocks[name] = slice(start, start + rows)
            start += rows
        # The constraint template: the joint limits' identity rows, every other row zero and open.
        self._A = np.zeros((start, n))
        self._A[self.row_blocks["joint_limits"]] = np.eye(n)
        self._lower, self._upper = np.full(start, -INF), np.full(start, INF)
        #: What each row of A can make non-zero (TickProblem.structure): a joint row its joint, the
        #: polygon rows every joint (the massless hands' columns of J_com are rounding noise of
        #: 1e-23, which still counts), the toe's rows the toe Jacobian's columns, read at the stance
        #: moved off its symmetry (where some entries are zero only by chance).
        toe_columns = tick_kinematics(kin, u_stance + _OFF_SYMMETRY, support).J_toe.any(axis=0)
        self.structure = self._A != 0
        for name, columns in (("com_polygon", True), ("capture_point", True), ("clearance", toe_columns),
                              ("reachable_space", toe_columns)):
            self.structure[self.row_blocks[name]] = columns
        self.structure.flags.writeable = False
        # (weights, 2 diag(weights) + 2 (w_reg + w_step) I) of the diagonal terms per leg and step-change
        # weight: they change only with the phase and the cell posture's leg weight, not every tick.
        self._diagonal: dict[tuple[float, float], tuple[FloatArray, FloatArray]] = {}
        self._tilted: dict[float, TaskWeights] = {}
        self._compiled = None if qp_function is None else CompiledQPBuild(
            qp_function, self.lower, self.upper, self.max_step, dt, config.com_margin, config.capture_point_margin)

    @property
    def compiled(self) -> bool:
        """Whether the matrices are computed by the compiled build (else by numpy)."""
        return self._compiled is not None

    def _posture_weights(self, legs: float, step_change: float) -> tuple[FloatArray, FloatArray]:
        """(weights, the diagonal of the diagonal terms' Hessian) with leg weight ``legs`` (0: the
        configured) and step-change weight ``step_change``."""
        if (legs, step_change) not in self._diagonal:
            weights = self.posture_weights if legs == 0.0 else np.where(
                self.upper_body, self.config.weights.posture_upper, legs)
            self._diagonal[legs, step_change] = (
                weights, 2.0 * (weights + (self.config.weights.regularisation + step_change)))
        return self._diagonal[legs, step_change]

    def _weights(self, foot_tilt: float) -> TaskWeights:
        """The configured weights, with the sole-tilt weight ``foot_tilt`` where it is not 0 (one
        object per value, so the tick's context hands every formulation the weights it was built with)."""
        if foot_tilt in (0.0, self.config.weights.foot_tilt):
            return self.config.weights
        if foot_tilt not in self._tilted:
            self._tilted[foot_tilt] = replace(self.config.weights, foot_tilt=foot_tilt)
        return self._tilted[foot_tilt]

    def build(self, tk: TickKinematics, targets: Targets, torso_target: FloatArray, com_height: float,
              plan: KickPlan | None, retracting: bool, last_step: FloatArray) -> TickProblem:
        """This tick's QP: the tasks and limits of the phase's ``targets``, ``com_height`` [m] the CoM
        height to keep, ``plan`` the current kick plan (for the context), ``retracting`` whether p_r
        is the context's retraction point, ``last_step`` the last tick's Δu [rad] (25).

        Cost: Σ w ‖J Δu − r‖² over the :data:`RESIDUAL_TASKS` (weights [1/m², 1/rad², and for the
        yaw momentum w/dt² on J_L Δu in kg·m²]), the ascent term in "ascent" retraction, the
        posture Σ w_i (u_i + Δu_i − ref_i)², w_reg ‖Δu‖² and ``targets.step_change`` ‖Δu − Δu_last‖²
        (its Hessian is in the diagonal, its linear term added here). Rows: :data:`ROW_BLOCKS`."""
        w = self._weights(targets.foot_tilt)
        if targets.torso_attitude is not None:  # the stabiliser's inclination on top of the cell's torso
            torso_target = torso_target @ targets.torso_attitude
        if targets.com_height is not None:
            com_height = targets.com_height
        posture_reference = self.u_stance if targets.posture_reference is None else targets.posture_reference
        posture_weights, diagonal = self._posture_weights(targets.posture_legs if targets.posture_legs > 0.0 else 0.0,
                                                          targets.step_change)
        if self.head_source is not None:
            posture_reference = posture_reference.copy()
            posture_reference[self.head] = self.head_source()
        foot_weight = targets.foot_weight or w.foot
        ascent = targets.ascent_gradient is not None
        if ascent:
            # The toe's height is tracked; its horizontal motion follows the f_δ ascent.
            assert targets.ascent_gradient is not None
            error_target = np.array([tk.toe[0], tk.toe[1], targets.toe[2]])
            toe_weight, retraction_weight = w.foot, w.retraction
            step_xy = targets.ascent_step * ascent_direction(targets.ascent_gradient)
            toe_target = np.array([tk.toe[0] + step_xy[0], tk.toe[1] + step_xy[1], targets.toe[2]])
        else:
            error_target, toe_weight, retraction_weight, step_xy = targets.toe, foot_weight, 0.0, _ZERO2
            toe_target = targets.toe
        weights = (toe_weight, toe_weight, toe_weight, w.foot_tilt, w.foot_tilt, w.foot_yaw, w.torso, w.torso,
                   w.torso, w.com, w.com, w.com_height, w.yaw_momentum / self.dt**2)
        com_target = (float(targets.com_xy[0]), float(targets.com_xy[1]), com_height)
        polygon = targets.polygon
        built = None if self._compiled is None else self._compiled(
            tk.toe, tk.kick_rotation, tk.torso_rotation, tk.com, tk.task_rows, tk.u, error_target, targets.toe_step,
            targets.foot_yaw, torso_target, com_target, weights, retraction_weight, step_xy, posture_reference,
            posture_weights, diagonal, polygon, targets.toe_height_min)
        if built is None:
            built = self._numpy_matrices(tk, targets, error_target, torso_target, com_height, np.array(weights),
                                         retraction_weight, step_xy, posture_reference, posture_weights, diagonal)
        H, c, A, lower, upper = built
        if targets.step_change:
            c -= (2.0 * targets.step_change) * last_step
        box = self.row_blocks["reachable_space"]
        lower[box], upper[box] = reachable_box_bounds(tk, targets.grid)
        objectives = (*RESIDUAL_TASKS, "retraction") if ascent else RESIDUAL_TASKS
        context = TickContext(
            kinematics=tk, toe_target=toe_target, foot_yaw=targets.foot_yaw, torso_target=torso_target,
            com_target=np.array(com_target), polygon=polygon,
            com_margin=self.config.com_margin, toe_height_min=targets.toe_height_min, joint_lower=self.lower,
            joint_upper=self.upper, max_step=self.max_step, posture_reference=posture_reference,
            posture_weights=posture_weights, weights=w, foot_weight=foot_weight,
            retraction_point=plan.retraction.point if plan is not None and retracting else _NAN3,
            foot_target=plan.geometry.foot_target if plan is not None else _NAN3,
            hit_direction=plan.geometry.hit_direction if plan is not None else _NAN3,
            delta=self.config.delta, grid=targets.grid, last_step=last_step,
            step_change=targets.step_change, toe_step=targets.toe_step,
            ascent=ascent, capture_point_margin=self.config.capture_point_margin, dt=self.dt)
        return TickProblem(H, c, A, lower, upper, dict(self.row_blocks), (*objectives, *DIAGONAL_TASKS),
                           self.max_step, context, self.structure)

    def _numpy_matrices(self, tk: TickKinematics, targets: Targets, error_target: FloatArray,
                        torso_target: FloatArray, com_height: float, weights: FloatArray, retraction_weight: float,
                        step_xy: FloatArray, posture_reference: FloatArray, posture_weights: FloatArray,
                        diagonal: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """(H, c, A, lower, upper) of :meth:`build` by numpy (the reachable box's rows open): the
        reference of the compiled :func:`~wbc_kick.control.compiled_build.tick_qp_function`."""
        r = np.concatenate([foot_position_error(tk, error_target, targets.toe_step),
                            foot_orientation_error(tk, targets.foot_yaw), torso_error(tk, torso_target),
                            com_error(tk, targets.com_xy, com_height), _ZERO])
        J = tk.task_rows
        # H = Jᵀ W J as M Mᵀ with M = Jᵀ √W: numpy computes a product with its own transpose as one
        # symmetric rank-k update (BLAS syrk), so H comes out exactly symmetric and needs no averaging.
        root = np.sqrt(weights)
        M = J.T * root
        H = M @ M.T
        c = M @ (root * r)
        if retraction_weight:
            J_xy = J[:2]
            H += retraction_weight * (J_xy.T @ J_xy)
            c += retraction_weight * (J_xy.T @ step_xy)
        c += posture_weights * (posture_reference - tk.u)
        c *= -2.0
        H *= 2.0
        H.flat[:: len(diagonal) + 1] += diagonal
        A, lower, upper = self._A.copy(), self._lower.copy(), self._upper.copy()
        blocks = self.row_blocks
        joints = blocks["joint_limits"]
        lower[joints], upper[joints] = joint_step_bounds(tk.u, self.lower, self.upper, self.max_step)
        polygon = targets.polygon
        half_planes, AJ, Ac = polygon_rows(tk, polygon)
        k = len(half_planes)
        com_rows = slice(blocks["com_polygon"].start, blocks["com_polygon"].start + k)
        A[com_rows] = AJ
        upper[com_rows] = polygon_upper(polygon, self.config.com_margin, Ac)
        capture_rows = slice(blocks["capture_point"].start, blocks["capture_point"].start + k)
        A[capture_rows] = capture_point_gain(tk, self.dt)[1] * AJ
        upper[capture_rows] = polygon_upper(polygon, self.config.capture_point_margin, Ac)
        clearance = blocks["clearance"].start
        A[clearance] = tk.J_toe[2]
        lower[clearance] = targets.toe_height_min - tk.toe[2]
        A[blocks["reachable_space"]] = tk.J_toe
        return H, c, A, lower, upper
