"""Tasks of the per-tick QP over Δu: each returns a typed :class:`~wbc_kick.control.qp.Objective`.

Errors are in Σ_sup [m, rad]; weights multiply squared errors (see
:class:`~wbc_kick.control.config.TaskWeights` for their units).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.control.qp import Objective
from wbc_kick.control.tick import TickKinematics
from wbc_kick.geometry import yaw_rotation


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


def yaw_momentum_objective(tk: TickKinematics, weight: float, dt: float) -> Objective:
    """w L_z², L_z = J_L Δu / dt [kg·m²/s]: the centroidal angular momentum about the vertical of
    the tick's commanded motion. A fast swing of the kicking leg, 10 cm beside the support foot,
    twists the support foot on the floor (its torsional friction holds ≈ 1.5 N·m); with this term
    the arms and the upper body swing against it (momentum compensation)."""
    return Objective.least_squares("yaw_momentum", tk.J_yaw_momentum / dt, np.zeros(1), weight)


def posture_objective(u: FloatArray, reference: FloatArray, weights: FloatArray,
                      hessian: FloatArray | None = None) -> Objective:
    """Σ w_i (u_i + Δu_i − ref_i)²; ``hessian``: 2 diag(weights) where the caller keeps it (it
    changes only with the weights, not every tick)."""
    H = 2.0 * np.diag(weights) if hessian is None else hessian
    return Objective("posture", H, -2.0 * weights * (reference - u))


def regularisation(n: int, weight: float) -> Objective:
    """w ‖Δu‖²."""
    return Objective("regularisation", 2.0 * weight * np.eye(n), np.zeros(n))
