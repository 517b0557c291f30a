"""Damped least-squares inverse kinematics over Pinocchio (tasks in the world = support-sole frame).

The free-flyer base is a variable like the joints, so a task on the support sole "rooted" at the
origin makes every other task relative to the support foot. Used to build the one-leg stance and
the reachable-space grid; the per-tick controller solves a QP instead.

Each iteration solves ``min Σ w_i ‖J_i dv + k e_i‖² + λ‖dv‖²`` over the active velocity
coordinates, integrates on the configuration manifold and clamps the joints to their limits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from wbc_kick.arrays import FloatArray
from wbc_kick.model.kinematics import NaoKinematics


@dataclass(frozen=True)
class FramePositionTask:
    """Frame origin at ``target`` [m] (world)."""

    frame: str
    target: FloatArray
    weight: float = 1.0


@dataclass(frozen=True)
class FrameOrientationTask:
    """Frame rotation equal to ``target`` (3×3, world)."""

    frame: str
    target: FloatArray
    weight: float = 1.0


@dataclass(frozen=True)
class FrameTiltTask:
    """Frame z axis along ``axis`` (world), yaw free: e = R e_z − axis, ė = −[R e_z]× ω."""

    frame: str
    axis: FloatArray
    weight: float = 1.0


@dataclass(frozen=True)
class ComTask:
    """Whole-body CoM at ``target`` [m] on the axes in ``axes`` (default x, y)."""

    target: FloatArray
    axes: tuple[int, ...] = (0, 1)
    weight: float = 1.0


@dataclass(frozen=True)
class PostureTask:
    """Joints near a reference configuration ``target`` (a weak regulariser: keeps redundant
    solutions unique and stops warm starts from drifting)."""

    target: FloatArray
    weight: float = 1e-5


Task = FramePositionTask | FrameOrientationTask | FrameTiltTask | ComTask | PostureTask


@dataclass(frozen=True)
class IkResult:
    """Solution of :func:`solve_ik`: configuration, per-task residual norms, convergence."""

    q: FloatArray
    converged: bool
    iterations: int
    errors: tuple[float, ...]


def _residual(kin: NaoKinematics, task: Task) -> tuple[FloatArray, FloatArray]:
    """(error, Jacobian) of a task after :meth:`NaoKinematics.forward`; error = current - target."""
    if isinstance(task, FramePositionTask):
        placement = kin.frame_placement(task.frame)
        return placement.translation - task.target, kin.frame_jacobian(task.frame)[:3]
    if isinstance(task, FrameOrientationTask):
        rotation = kin.frame_placement(task.frame).rotation
        return pin.log3(rotation @ task.target.T), kin.frame_jacobian(task.frame)[3:]
    if isinstance(task, PostureTask):
        error = pin.difference(kin.model, task.target, kin.q)
        error[:6] = 0.0
        jac = np.eye(kin.model.nv)
        jac[:6, :6] = 0.0
        return error, jac
    if isinstance(task, FrameTiltTask):
        normal = kin.frame_placement(task.frame).rotation[:, 2]
        return normal - task.axis, -pin.skew(normal) @ kin.frame_jacobian(task.frame)[3:]
    axes = list(task.axes)
    return kin.data.com[0][axes] - task.target[axes], kin.data.Jcom[axes]


def _limited_step(J: FloatArray, e: FloatArray, q: FloatArray, q_of_col: NDArray[np.int64], lower: FloatArray,
                  upper: FloatArray, damping: float) -> FloatArray:
    """Damped Gauss-Newton step that freezes coordinates sitting on a limit and pushing past it.

    Clamping alone would let the solver keep asking a blocked joint for motion and stall.
    """
    value = np.where(q_of_col >= 0, q[np.maximum(q_of_col, 0)], 0.0)
    free = np.ones(J.shape[1], dtype=bool)
    dw = np.zeros(J.shape[1])
    for _ in range(4):
        Jf = J[:, free]
        dw_free = np.linalg.solve(Jf.T @ Jf + damping * np.eye(Jf.shape[1]), -(Jf.T @ e))
        dw[:] = 0.0
        dw[free] = dw_free
        blocked = free & (((value <= lower + 1e-9) & (dw < 0)) | ((value >= upper - 1e-9) & (dw > 0)))
        if not blocked.any():
            break
        free &= ~blocked
    return dw


def task_errors(kin: NaoKinematics, q: FloatArray, tasks: Sequence[Task]) -> tuple[float, ...]:
    """Residual norm of each task at q ([m] or [rad])."""
    kin.forward(q)
    return tuple(float(np.linalg.norm(_residual(kin, t)[0])) for t in tasks)


def solve_ik(kin: NaoKinematics, q0: FloatArray, tasks: Sequence[Task], active: NDArray[np.bool_],
             tolerances: Sequence[float], max_iterations: int = 60, damping: float = 1e-6,
             max_step: float = 0.15) -> IkResult:
    """Solve the weighted tasks from ``q0``, moving only the reduced coordinates in ``active``.

    Args:
        active: boolean mask over the 31 reduced coordinates (base 6 + 25 actuated joints,
            :attr:`NaoKinematics.reduced`), so the hip yaw-pitch pair always moves as one.
        tolerances: converged when every task's residual norm is below its tolerance.
        max_step: largest change of any coordinate per iteration [rad or m]; a full Gauss-Newton
            step from far away would otherwise jump into the joint limits and stall there.
    """
    q = q0.copy()
    active = np.asarray(active, dtype=bool)
    basis = kin.reduced[:, active]  # nv × k, maps dw → dv
    q_of_col = kin.reduced_q_index[active]
    jointed = q_of_col >= 0
    lower_col = np.full(len(q_of_col), -np.inf)
    upper_col = np.full(len(q_of_col), np.inf)
    lower_col[jointed] = kin.model.lowerPositionLimit[q_of_col[jointed]]
    upper_col[jointed] = kin.model.upperPositionLimit[q_of_col[jointed]]
    lower, upper = kin.model.lowerPositionLimit, kin.model.upperPositionLimit
    joint_q = slice(7, kin.model.nq)
    errors: tuple[float, ...] = ()
    for iteration in range(max_iterations):
        kin.forward(q)
        blocks = [_residual(kin, t) for t in tasks]
        errors = tuple(float(np.linalg.norm(e)) for e, _ in blocks)
        if all(err <= tol for err, tol in zip(errors, tolerances, strict=True)):
            return IkResult(q, True, iteration, errors)
        sqrt_w = [np.sqrt(t.weight) for t in tasks]
        J = np.vstack([w * jac for w, (_, jac) in zip(sqrt_w, blocks, strict=True)]) @ basis
        e = np.concatenate([w * err for w, (err, _) in zip(sqrt_w, blocks, strict=True)])
        dw = _limited_step(J, e, q, q_of_col, lower_col, upper_col, damping)
        largest = np.abs(dw).max()
        if largest > max_step:
            dw *= max_step / largest
        q = pin.integrate(kin.model, q, basis @ dw)
        q[joint_q] = np.clip(q[joint_q], lower[joint_q], upper[joint_q])
    kin.forward(q)
    errors = tuple(float(np.linalg.norm(_residual(kin, t)[0])) for t in tasks)
    return IkResult(q, all(err <= tol for err, tol in zip(errors, tolerances, strict=True)), max_iterations, errors)
