"""One tick's kinematics and context, shared by every task, limit and formulation.

All quantities are in Σ_sup: the configuration is rooted at the support sole, and the support
foot is held fixed by eliminating the base: with the support sole's Jacobian J_s = [J_sb J_sj],
a joint change Δu moves the base by ξ = −J_sb⁻¹ J_sj S Δu, so every task Jacobian in Δu is
J B with B = S − E_b J_sb⁻¹ J_s S (E_b: the six base columns). Kinematics are computed once per
tick (:func:`tick_kinematics`, Pinocchio; the controller runs the same numbers compiled to C,
:mod:`~wbc_kick.control.kinematics_backend`) and shared by every task.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray, solve
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import SOLE_FRAME, TOE_FRAME, other_foot, root_at_sole
from wbc_kick.model.support import SupportPolygon
from wbc_kick.reach.grid import ReachableGrid


@dataclass(frozen=True, slots=True)
class TickKinematics:
    """Everything the tasks need at one tick, in Σ_sup [m, rad]; Jacobians are 3×25 in Δu."""

    q: FloatArray
    u: FloatArray
    support: str
    kick: str
    toe: FloatArray
    J_toe: FloatArray
    kick_sole: FloatArray
    kick_rotation: FloatArray
    J_kick_angular: FloatArray
    torso_rotation: FloatArray
    J_torso_angular: FloatArray
    com: FloatArray
    J_com: FloatArray
    #: The centroidal angular momentum about the vertical [kg·m²/s] is J_yaw_momentum u̇ (1×25, kg·m²).
    J_yaw_momentum: FloatArray
    #: The task Jacobians stacked (13×25): rows 0–2 J_toe, 3–5 J_kick_angular, 6–8 J_torso_angular,
    #: 9–11 J_com, 12 J_yaw_momentum (the fields above are views of it).
    task_rows: FloatArray


@dataclass(frozen=True, slots=True)
class TickContext:
    """Everything one tick's QP was built from, for formulations that solve their own version.

    Attributes:
        kinematics: the tick's kinematics (rooted at the support sole, Σ_sup).
        toe_target: where the toe should be after this tick [m] (in "ascent" retraction mode:
            the current toe moved one step along ∇f_δ, at the tracked height).
        foot_yaw: toe yaw target [rad].
        torso_target: torso attitude target (3×3).
        com_target: CoM target (x, y, height) [m].
        polygon: support polygon (not yet shrunk) and ``com_margin`` [m].
        toe_height_min: lowest toe height [m].
        joint_lower, joint_upper, max_step: joint limits [rad] and velocity limit × dt [rad] (25,).
        posture_reference, posture_weights: (25,).
        weights: the :class:`~wbc_kick.control.config.TaskWeights` used; ``foot_weight`` the toe weight
            of this tick.
        retraction_point: the grid argmax p_r [m] (NaN outside retraction).
        foot_target, hit_direction: p_f and v_h [m] (NaN before a plan exists).
        delta: δ of f_δ.
        grid: the kicking foot's reachable grid when the toe must stay inside it, else None.
        last_step, step_change: the last tick's Δu [rad] (25,) and the weight of ‖Δu − Δu_last‖² this
            tick [1/rad²] (0 outside the retraction).
        toe_step: the per-tick clip of the toe move [m].
        ascent: whether the toe's horizontal motion is the f_δ ascent (retraction, "ascent" mode).
        capture_point_margin: the capture-point rows keep ξ this far inside ``polygon`` [m].
        dt: the tick [s] (ċ ≈ J_com Δu / dt in the capture point).
    """

    kinematics: TickKinematics
    toe_target: FloatArray
    foot_yaw: float
    torso_target: FloatArray
    com_target: FloatArray
    polygon: SupportPolygon
    com_margin: float
    toe_height_min: float
    joint_lower: FloatArray
    joint_upper: FloatArray
    max_step: FloatArray
    posture_reference: FloatArray
    posture_weights: FloatArray
    weights: Any
    foot_weight: float
    retraction_point: FloatArray
    foot_target: FloatArray
    hit_direction: FloatArray
    delta: float
    grid: ReachableGrid | None
    last_step: FloatArray
    step_change: float
    toe_step: float = 0.01
    ascent: bool = False
    capture_point_margin: float = 0.0
    dt: float = 0.01


def clipped_toe_target(context: TickContext) -> FloatArray:
    """The context's toe target moved at most ``toe_step`` [m] from the current toe, as the QP's
    clipped toe error does (for formulations that build their own tasks)."""
    toe = context.kinematics.toe
    error = np.asarray(context.toe_target, dtype=float) - toe
    norm = float(np.linalg.norm(error))
    return toe + (error * (context.toe_step / norm) if norm > context.toe_step else error)


def toe_weights(context: TickContext) -> FloatArray:
    """(x, y, z) toe weights of the tick: in ascent retraction the xy move is the QP's retraction term."""
    xy = context.weights.retraction if context.ascent else context.foot_weight
    return np.array([xy, xy, context.foot_weight])


def rooted_basis(kin: NaoKinematics, support: str, J_s: FloatArray | None = None) -> FloatArray:
    """B (nv × 25): joint-space Δu → generalized velocity with the support sole fixed (``J_s``: the
    support sole's Jacobian, if already taken after :meth:`~wbc_kick.model.kinematics.NaoKinematics.forward`)."""
    if J_s is None:
        J_s = kin.frame_jacobian(SOLE_FRAME[support])
    JS = J_s @ kin.selection
    xi = -solve(J_s[:, :6], JS)
    basis = kin.selection.copy()
    basis[:6] += xi
    return basis


def tick_kinematics(kin: NaoKinematics, u: FloatArray, support: str) -> TickKinematics:
    """Root u at the support sole, run FK/Jacobians/CoM once, and extract every task quantity.

    The task Jacobians' rows (toe position, kicking sole and torso angular velocity, CoM, the
    centroidal yaw momentum: 13 × nv) are stacked and mapped to Δu with one product by B."""
    q = root_at_sole(kin, kin.q_from_actuated(u), support)
    kin.forward(q)
    J_support = kin.frame_jacobian(SOLE_FRAME[support])
    B = rooted_basis(kin, support, J_support)
    kick = other_foot(support)
    toe = kin.frame_placement(TOE_FRAME[kick])
    sole = kin.frame_placement(SOLE_FRAME[kick])
    torso = kin.data.oMi[1]  # the free flyer's joint placement = torso
    rows = np.concatenate([
        kin.frame_jacobian(TOE_FRAME[kick])[:3], kin.frame_jacobian(SOLE_FRAME[kick])[3:],
        pin.getJointJacobian(kin.model, kin.data, 1, pin.LOCAL_WORLD_ALIGNED)[3:], kin.data.Jcom,
        pin.computeCentroidalMap(kin.model, kin.data, q)[5:6]]) @ B
    return TickKinematics(
        q=q, u=u.copy(), support=support, kick=kick,
        toe=toe.translation.copy(), J_toe=rows[0:3],
        kick_sole=sole.translation.copy(), kick_rotation=sole.rotation.copy(), J_kick_angular=rows[3:6],
        torso_rotation=torso.rotation.copy(), J_torso_angular=rows[6:9],
        com=kin.data.com[0].copy(), J_com=rows[9:12], J_yaw_momentum=rows[12:13], task_rows=rows,
    )
