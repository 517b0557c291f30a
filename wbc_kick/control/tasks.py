"""Tasks and limits of the per-tick QP over Δu, each returning a typed Objective or Constraint.

All quantities are in Σ_sup: the configuration is rooted at the support sole, and the support
foot is held fixed by eliminating the base: with the support sole's Jacobian J_s = [J_sb J_sj],
a joint change Δu moves the base by ξ = −J_sb⁻¹ J_sj S Δu, so every task Jacobian in Δu is
J B with B = S − E_b J_sb⁻¹ J_s S (E_b: the six base columns). Kinematics are computed once per
tick (:func:`tick_kinematics`) and shared by every task.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.control.qp import Constraint, Objective
from wbc_kick.geometry import yaw_rotation
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import SOLE_FRAME, TOE_FRAME, other_foot, root_at_sole
from wbc_kick.model.support import SupportPolygon
from wbc_kick.reach.grid import ReachableGrid

#: The CoM polygon block always has this many rows (unused rows are inactive), so the QP keeps
#: one shape over the whole kick and the solver workspace can be reused.
POLYGON_ROWS = 16
INF = 1e20  # OSQP's infinity


@dataclass(frozen=True)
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


@dataclass(frozen=True)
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
        toe_step: the per-tick clip of the toe move [m].
        ascent: whether the toe's horizontal motion is the f_δ ascent (retraction, "ascent" mode).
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
    toe_step: float = 0.01
    ascent: bool = False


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


def rooted_basis(kin: NaoKinematics, support: str) -> FloatArray:
    """B (nv × 25): joint-space Δu → generalized velocity with the support sole fixed."""
    J_s = kin.frame_jacobian(SOLE_FRAME[support])
    JS = J_s @ kin.selection
    xi = -np.linalg.solve(J_s[:, :6], JS)
    basis = kin.selection.copy()
    basis[:6] += xi
    return basis


def tick_kinematics(kin: NaoKinematics, u: FloatArray, support: str) -> TickKinematics:
    """Root u at the support sole, run FK/Jacobians/CoM once, and extract every task quantity."""
    q = root_at_sole(kin, kin.q_from_actuated(u), support)
    kin.forward(q)
    B = rooted_basis(kin, support)
    kick = other_foot(support)
    toe = kin.frame_placement(TOE_FRAME[kick])
    sole = kin.frame_placement(SOLE_FRAME[kick])
    torso = kin.data.oMi[1]  # the free flyer's joint placement = torso
    J_torso = pin.getJointJacobian(kin.model, kin.data, 1, pin.LOCAL_WORLD_ALIGNED)
    return TickKinematics(
        q=q, u=u.copy(), support=support, kick=kick,
        toe=toe.translation.copy(), J_toe=(kin.frame_jacobian(TOE_FRAME[kick])[:3] @ B),
        kick_sole=sole.translation.copy(), kick_rotation=sole.rotation.copy(),
        J_kick_angular=kin.frame_jacobian(SOLE_FRAME[kick])[3:] @ B,
        torso_rotation=torso.rotation.copy(), J_torso_angular=J_torso[3:] @ B,
        com=kin.data.com[0].copy(), J_com=kin.data.Jcom @ B,
    )


# ------------------------------------------------------------------ objectives


def foot_position_objective(tk: TickKinematics, target: FloatArray, weight: float, max_step: float) -> Objective:
    """w ‖J_toe Δu − r‖², r = the toe error clipped to ``max_step`` [m] (a bounded per-tick move)."""
    error = np.asarray(target, dtype=float) - tk.toe
    norm = np.linalg.norm(error)
    if norm > max_step:
        error *= max_step / norm
    return Objective.least_squares("foot_position", tk.J_toe, error, weight)


def foot_orientation_objective(tk: TickKinematics, yaw: float, tilt_weight: float, yaw_weight: float) -> Objective:
    """Sole parallel to the ground (roll, pitch rows) and toe along ``yaw`` (yaw row).

    The error is the rotation vector log(R* Rᵀ) in Σ_sup; its x, y rows are the tilt.
    """
    error = pin.log3(yaw_rotation(yaw) @ tk.kick_rotation.T)
    w = np.sqrt(np.array([tilt_weight, tilt_weight, yaw_weight]))
    return Objective.least_squares("foot_orientation", w[:, None] * tk.J_kick_angular, w * error, 1.0)


def torso_objective(tk: TickKinematics, target: FloatArray, weight: float) -> Objective:
    """Torso attitude towards ``target`` (3×3), the stabiliser's inclination."""
    error = pin.log3(target @ tk.torso_rotation.T)
    return Objective.least_squares("torso_orientation", tk.J_torso_angular, error, weight)


def com_objective(tk: TickKinematics, target_xy: FloatArray, height: float, weight: float,
                  height_weight: float) -> Objective:
    """CoM ground projection towards ``target_xy`` [m] and CoM height towards ``height`` [m]."""
    w = np.sqrt(np.array([weight, weight, height_weight]))
    error = np.array([*(np.asarray(target_xy) - tk.com[:2]), height - tk.com[2]])
    return Objective.least_squares("com", w[:, None] * tk.J_com, w * error, 1.0)


def retraction_objective(tk: TickKinematics, gradient: FloatArray, step: float, weight: float) -> Objective:
    """The f_δ ascent term: the toe moves ``step`` [m] along ∇f_δ in the xy-plane.

    w ‖J_xy Δu − step ∇f/‖∇f‖‖² = w Δuᵀ J_xyᵀ J_xy Δu − 2w step (∇f/‖∇f‖)ᵀ J_xy Δu + const: the
    gradient enters as the linear term, the quadratic part is a trust region on the toe move.
    """
    g = np.asarray(gradient, dtype=float)[:2]
    norm = np.linalg.norm(g)
    direction = g / norm if norm > 1e-12 else np.zeros(2)
    return Objective.least_squares("retraction", tk.J_toe[:2], step * direction, weight)


def posture_objective(u: FloatArray, reference: FloatArray, weights: FloatArray) -> Objective:
    """Σ w_i (u_i + Δu_i − ref_i)²."""
    return Objective("posture", 2.0 * np.diag(weights), -2.0 * weights * (reference - u))


def regularisation(n: int, weight: float) -> Objective:
    """w ‖Δu‖²."""
    return Objective("regularisation", 2.0 * weight * np.eye(n), np.zeros(n))


# ------------------------------------------------------------------ constraints


#: A toe this close to the reachable cells [m] is held to them (farther: the rows are inactive).
REACHABLE_CAPTURE = 0.05
#: Largest inward CoM move the polygon rows demand in one tick when the CoM is outside [m].
COM_RECOVERY_STEP = 0.002


def com_polygon_constraint(tk: TickKinematics, polygon: SupportPolygon, margin: float) -> Constraint:
    """CoM ground projection inside the polygon shrunk by ``margin``: A (c + J Δu) ≤ b − margin.

    A row the CoM already violates asks for at most COM_RECOVERY_STEP of recovery per tick, so
    the rows stay feasible when a phase switches to a smaller polygon.
    """
    A = polygon.A[:POLYGON_ROWS]
    G = np.zeros((POLYGON_ROWS, tk.J_com.shape[1]))
    upper = np.full(POLYGON_ROWS, INF)
    G[: len(A)] = A @ tk.J_com[:2]
    upper[: len(A)] = np.maximum(polygon.b[: len(A)] - margin - A @ tk.com[:2], -COM_RECOVERY_STEP)
    return Constraint("com_polygon", G, np.full(POLYGON_ROWS, -INF), upper)


def joint_bounds(u: FloatArray, lower: FloatArray, upper: FloatArray, max_step: FloatArray) -> Constraint:
    """Position limits and velocity limits × dt: max(l − u, −v dt) ≤ Δu ≤ min(h − u, v dt).

    If u is already outside a limit, the bound moves it back at most one velocity step.
    """
    lo = np.maximum(lower - u, -max_step)
    hi = np.minimum(upper - u, max_step)
    lo = np.minimum(lo, hi)
    return Constraint("joint_limits", np.eye(len(u)), lo, hi)


def clearance_constraint(tk: TickKinematics, toe_height_min: float) -> Constraint:
    """Kicking toe at least ``toe_height_min`` [m] above the floor (sole parallel: sole + 15 mm)."""
    return Constraint("clearance", tk.J_toe[2:3], np.array([toe_height_min - tk.toe[2]]), np.array([INF]))


def reachable_box_constraint(tk: TickKinematics, grid: ReachableGrid | None) -> Constraint:
    """Keep the toe inside reachable cells: within the current cell's box, widened by one cell
    towards each reachable face neighbour. A toe outside the reachable cells is held to the box
    of the nearest one within REACHABLE_CAPTURE (it may only move back in). Inactive (±inf) when
    ``grid`` is None or no reachable cell is that near."""
    G = tk.J_toe
    lower, upper = np.full(3, -INF), np.full(3, INF)
    index = grid.index_of(tk.toe) if grid is not None else None
    if grid is not None and (index is None or not grid.occupancy[index]):
        index = grid.nearest_reachable(tk.toe, REACHABLE_CAPTURE)
    if grid is not None and index is not None and grid.occupancy[index]:
        centre = grid.cell_center(index)
        half = 0.5 * grid.resolution
        for axis in range(3):
            for sign in (-1, 1):
                neighbour = list(index)
                neighbour[axis] += sign
                inside = 0 <= neighbour[axis] < grid.shape[axis] and bool(grid.occupancy[tuple(neighbour)])
                reach = half + (grid.resolution if inside else 0.0)
                if sign < 0:
                    lower[axis] = centre[axis] - reach - tk.toe[axis]
                else:
                    upper[axis] = centre[axis] + reach - tk.toe[axis]
        lower = np.minimum(lower, 0.0)  # never infeasible: the toe may always stay where it is
        upper = np.maximum(upper, 0.0)
    return Constraint("reachable_space", G, lower, upper)
