"""One tick's QP (paper §IV): the tasks and limits the phase's targets ask for, over Δu of the 25 joints.

:class:`TickQP` holds what stays fixed over a kick (joint limits [rad], velocity steps [rad per
tick], the posture reference and its weights [1/rad²]) and builds each tick's
:class:`~wbc_kick.control.qp.TickProblem`, with the :class:`~wbc_kick.control.tick.TickContext`
that formulations solving their own version read.
"""

from __future__ import annotations

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.limits import (
    capture_point_constraint,
    clearance_constraint,
    com_polygon_constraint,
    joint_bounds,
    polygon_rows,
    reachable_box_constraint,
)
from wbc_kick.control.phase import Targets
from wbc_kick.control.qp import TickProblem, assemble
from wbc_kick.control.sources import HeadTargetSource
from wbc_kick.control.tasks import (
    com_objective,
    foot_orientation_objective,
    foot_position_objective,
    posture_objective,
    regularisation,
    retraction_objective,
    torso_objective,
    yaw_momentum_objective,
)
from wbc_kick.control.tick import TickContext, TickKinematics
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.reach.planner import KickPlan

#: Joints the ``posture_upper`` weight applies to (the rest: ``posture_legs``).
UPPER_BODY_PREFIXES = ("Head", "LShoulder", "RShoulder", "LElbow", "RElbow", "LWrist", "RWrist", "LHand", "RHand")


class TickQP:
    """The per-tick QP of one kick.

    Args:
        kin: the controller's kinematic model (joint limits).
        config: the kick's settings (weights, margins).
        u_stance: the one-leg stance posture [rad] (25), the default posture reference.
        dt: control period [s].
        head_source: where the head should look, asked every tick, or None.
    """

    def __init__(self, kin: NaoKinematics, config: KickConfig, u_stance: FloatArray, dt: float,
                 head_source: HeadTargetSource | None = None) -> None:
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
        # Pieces that are the same every tick (or change only with the cell posture's leg weight)
        # are built once instead of per tick; they are only read (assemble sums into a new H).
        n = len(u_stance)
        self._identity = np.eye(n)
        self._regularisation = regularisation(n, w.regularisation)
        self._posture_hessians: dict[float, tuple[FloatArray, FloatArray]] = {
            0.0: (self.posture_weights, 2.0 * np.diag(self.posture_weights))}

    def _posture_weights(self, legs: float) -> tuple[FloatArray, FloatArray]:
        """(weights, 2 diag(weights)) of the posture task with leg weight ``legs`` (0: the configured)."""
        if legs not in self._posture_hessians:
            weights = np.where(self.upper_body, self.config.weights.posture_upper, legs)
            self._posture_hessians[legs] = (weights, 2.0 * np.diag(weights))
        return self._posture_hessians[legs]

    def build(self, tk: TickKinematics, targets: Targets, torso_target: FloatArray, com_height: float,
              plan: KickPlan | None, retracting: bool) -> TickProblem:
        """This tick's QP: the tasks and limits of the phase's ``targets``, ``com_height`` [m] the CoM
        height to keep, ``plan`` the current kick plan (for the context), ``retracting`` whether p_r
        is the context's retraction point."""
        w = self.config.weights
        if targets.torso_attitude is not None:  # the stabiliser's inclination on top of the cell's torso
            torso_target = torso_target @ targets.torso_attitude
        if targets.com_height is not None:
            com_height = targets.com_height
        posture_reference = self.u_stance if targets.posture_reference is None else targets.posture_reference
        legs = targets.posture_legs if targets.posture_legs > 0.0 else 0.0
        posture_weights, posture_hessian = self._posture_weights(legs)
        if self.head_source is not None:
            posture_reference = posture_reference.copy()
            posture_reference[self.head] = self.head_source()
        objectives = [
            foot_orientation_objective(tk, targets.foot_yaw, w.foot_tilt, w.foot_yaw),
            torso_objective(tk, torso_target, w.torso),
            com_objective(tk, targets.com_xy, com_height, w.com, w.com_height),
            posture_objective(tk.u, posture_reference, posture_weights, posture_hessian),
            yaw_momentum_objective(tk, w.yaw_momentum, self.dt),
            self._regularisation if len(tk.u) == len(self._identity) else regularisation(len(tk.u), w.regularisation),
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
        rows = polygon_rows(tk, targets.polygon)
        constraints = [
            joint_bounds(tk.u, self.lower, self.upper, self.max_step, self._identity),
            com_polygon_constraint(tk, targets.polygon, self.config.com_margin, rows),
            capture_point_constraint(tk, targets.polygon, self.config.capture_point_margin, self.dt, rows),
            clearance_constraint(tk, targets.toe_height_min),
            reachable_box_constraint(tk, targets.grid),
        ]
        nan3 = np.full(3, np.nan)
        context = TickContext(
            kinematics=tk, toe_target=toe_target, foot_yaw=targets.foot_yaw, torso_target=torso_target,
            com_target=np.array([*targets.com_xy, com_height]), polygon=targets.polygon,
            com_margin=self.config.com_margin, toe_height_min=targets.toe_height_min, joint_lower=self.lower,
            joint_upper=self.upper, max_step=self.max_step, posture_reference=posture_reference,
            posture_weights=posture_weights, weights=w, foot_weight=foot_weight,
            retraction_point=plan.retraction.point if plan is not None and retracting else nan3,
            foot_target=plan.geometry.foot_target if plan is not None else nan3,
            hit_direction=plan.geometry.hit_direction if plan is not None else nan3,
            delta=self.config.delta, grid=targets.grid, toe_step=targets.toe_step,
            ascent=targets.ascent_gradient is not None, capture_point_margin=self.config.capture_point_margin,
            dt=self.dt)
        return assemble(objectives, constraints, len(tk.u), x_scale=self.max_step, context=context)
