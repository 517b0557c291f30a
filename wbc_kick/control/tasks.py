"""Tasks of the per-tick QP over Δu: each returns a typed :class:`~wbc_kick.control.qp.LeastSquares`
(residual J Δu − r and per-row weights) or, for the diagonal terms, an :class:`~wbc_kick.control.qp.Objective`.

Errors are in Σ_sup [m, rad]; weights multiply squared errors (see
:class:`~wbc_kick.control.config.TaskWeights` for their units).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.control.qp import LeastSquares, Objective
from wbc_kick.control.tick import TickKinematics
from wbc_kick.geometry import yaw_rotation

_ZERO = np.zeros(1)
_ZERO.flags.writeable = False


def foot_position_error(tk: TickKinematics, target: FloatArray, max_step: float) -> FloatArray:
    """The toe error target − toe [m], clipped to ``max_step`` [m] (a bounded per-tick move)."""
    error = np.asarray(target, dtype=float) - tk.toe
    norm = math.sqrt(float(error @ error))
    if norm > max_step:
        error *= max_step / norm
    return error


def foot_orientation_error(tk: TickKinematics, yaw: float) -> FloatArray:
    """The kicking sole's rotation error log(R* Rᵀ) [rad] in Σ_sup, R* = Rz(``yaw``): its x, y rows
    are the sole's tilt, its z row the toe's yaw error."""
    return np.asarray(pin.log3(yaw_rotation(yaw) @ tk.kick_rotation.T))


def torso_error(tk: TickKinematics, target: FloatArray) -> FloatArray:
    """The torso's rotation error log(R* Rᵀ) [rad] towards ``target`` (3×3)."""
    return np.asarray(pin.log3(target @ tk.torso_rotation.T))


def com_error(tk: TickKinematics, target_xy: FloatArray, height: float) -> FloatArray:
    """(target_xy − c_xy, height − c_z) [m]."""
    com = tk.com
    return np.array([target_xy[0] - com[0], target_xy[1] - com[1], height - com[2]])


def foot_position_objective(tk: TickKinematics, target: FloatArray, weight: float, max_step: float) -> LeastSquares:
    """w ‖J_toe Δu − r‖², r = :func:`foot_position_error`."""
    return LeastSquares.uniform("foot_position", tk.J_toe, foot_position_error(tk, target, max_step), weight)


def foot_orientation_objective(tk: TickKinematics, yaw: float, tilt_weight: float,
                               yaw_weight: float) -> LeastSquares:
    """Sole parallel to the ground (roll, pitch rows) and toe along ``yaw`` (yaw row),
    :func:`foot_orientation_error`."""
    return LeastSquares("foot_orientation", tk.J_kick_angular, foot_orientation_error(tk, yaw),
                        np.array([tilt_weight, tilt_weight, yaw_weight]))


def torso_objective(tk: TickKinematics, target: FloatArray, weight: float) -> LeastSquares:
    """Torso attitude towards ``target`` (3×3), the stabiliser's inclination."""
    return LeastSquares.uniform("torso_orientation", tk.J_torso_angular, torso_error(tk, target), weight)


def com_objective(tk: TickKinematics, target_xy: FloatArray, height: float, weight: float,
                  height_weight: float) -> LeastSquares:
    """CoM ground projection towards ``target_xy`` [m] and CoM height towards ``height`` [m]."""
    return LeastSquares("com", tk.J_com, com_error(tk, target_xy, height), np.array([weight, weight, height_weight]))


def ascent_direction(gradient: FloatArray) -> FloatArray:
    """The unit xy direction of ∇f_δ (zero where the gradient vanishes)."""
    g = np.asarray(gradient, dtype=float)[:2]
    norm = math.sqrt(float(g @ g))
    return g / norm if norm > 1e-12 else np.zeros(2)


def retraction_objective(tk: TickKinematics, gradient: FloatArray, step: float, weight: float) -> LeastSquares:
    """The f_δ ascent term: the toe moves ``step`` [m] along ∇f_δ in the xy-plane.

    w ‖J_xy Δu − step ∇f/‖∇f‖‖² = w Δuᵀ J_xyᵀ J_xy Δu − 2w step (∇f/‖∇f‖)ᵀ J_xy Δu + const: the
    gradient enters as the linear term, the quadratic part is a trust region on the toe move.
    """
    return LeastSquares.uniform("retraction", tk.J_toe[:2], step * ascent_direction(gradient), weight)


def yaw_momentum_objective(tk: TickKinematics, weight: float, dt: float) -> LeastSquares:
    """w L_z², L_z = J_L Δu / dt [kg·m²/s]: the centroidal angular momentum about the vertical of
    the tick's commanded motion. A fast swing of the kicking leg, 10 cm beside the support foot,
    twists the support foot on the floor (its torsional friction holds ≈ 1.5 N·m); with this term
    the arms and the upper body swing against it (momentum compensation). As a residual of J_L Δu
    [kg·m²] the weight is w / dt²."""
    return LeastSquares("yaw_momentum", tk.J_yaw_momentum, _ZERO, np.array([weight / dt**2]))


def posture_objective(u: FloatArray, reference: FloatArray, weights: FloatArray) -> Objective:
    """Σ w_i (u_i + Δu_i − ref_i)² [weights 1/rad²]."""
    return Objective("posture", 2.0 * np.diag(weights), -2.0 * weights * (reference - u))


def regularisation(n: int, weight: float) -> Objective:
    """w ‖Δu‖²."""
    return Objective("regularisation", 2.0 * weight * np.eye(n), np.zeros(n))


def step_change_objective(last_step: FloatArray, weight: float) -> Objective:
    """w ‖Δu − Δu_last‖² [1/rad²], Δu_last the last tick's step: w Δuᵀ Δu − 2w Δu_lastᵀ Δu + const
    (see :attr:`~wbc_kick.control.config.TaskWeights.step_change`)."""
    n = len(last_step)
    return Objective("step_change", 2.0 * weight * np.eye(n), -2.0 * weight * np.asarray(last_step, dtype=float))
