"""``grid``: the paper's reference kick, no QP: track the grid argmax p_r with damped least squares.

During retraction the toe is driven towards the retraction point p_r = argmax_Ω f_δ that the grid
search found (``TickContext.retraction_point``), at the tracked toe height, one bounded step per
tick; the other tasks are the QP's (foot orientation, torso, CoM, posture, regularisation,
built with the same :mod:`wbc_kick.control.tasks` builders and weights). Outside retraction the
tasks are exactly the QP's objective (``problem.H``, ``problem.c``). Either way, with the summed
½ xᵀ H x + cᵀ x the step is the damped least-squares solution

    x = −(H + λ I)⁻¹ c,

scaled down uniformly until every |x_i| is within its velocity step (``problem.x_scale``) and then
clipped into the joint bounds (the ``joint_limits`` rows). The uniform scaling keeps the
direction of the step: clipping each joint on its own broke the coordination of the tasks and
the robot fell in most closed-loop kicks; λ = 1 was the steadiest of 1e-3…1 in those runs.
Nothing else is enforced: the CoM polygon, the toe clearance and the reachable box are not;
their violation is reported as it is (``TickSolution.constraint_violation``), which is the
point of comparing this formulation with the QP ones.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.formulation import TickSolution, checked_solution
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.tasks import (
    com_objective,
    foot_orientation_objective,
    foot_position_objective,
    posture_objective,
    regularisation,
    step_change_objective,
    torso_objective,
)
from wbc_kick.control.tick import TickContext
from wbc_kick.errors import ConfigError

#: The controller's period [s] (NAO DCM), for the default per-tick toe step.
CONTROL_DT = 0.01
MESSAGE = "damped least squares; CoM polygon, clearance and reachable box not enforced"


@dataclass(frozen=True)
class GridDlsSettings:
    """Settings of the ``grid`` formulation.

    Attributes:
        damping: λ added to the diagonal of H [1/rad²] (≥ 0).
        retraction_step: largest toe move per tick towards p_r [m] (> 0); default the controller's
            retraction speed × 10 ms.
    """

    damping: float = 1.0
    retraction_step: float = KickConfig().retraction_speed * CONTROL_DT

    def __post_init__(self) -> None:
        if not (math.isfinite(self.damping) and self.damping >= 0.0):
            raise ConfigError(f"grid damping must be a finite number ≥ 0, got {self.damping!r}")
        if not (math.isfinite(self.retraction_step) and self.retraction_step > 0.0):
            raise ConfigError(f"grid retraction_step must be a finite number > 0 [m], got {self.retraction_step!r}")


def retraction_objective_sum(context: TickContext, step: float) -> tuple[FloatArray, FloatArray]:
    """(H, c) of the retraction tick's tasks with the toe towards p_r (at the tracked height)."""
    tk = context.kinematics
    w = context.weights
    target = np.array([context.retraction_point[0], context.retraction_point[1], context.toe_target[2]])
    objectives = (
        foot_position_objective(tk, target, context.foot_weight, step),
        foot_orientation_objective(tk, context.foot_yaw, w.foot_tilt, w.foot_yaw),
        torso_objective(tk, context.torso_target, w.torso),
        com_objective(tk, context.com_target[:2], float(context.com_target[2]), w.com, w.com_height),
        posture_objective(tk.u, context.posture_reference, context.posture_weights),
        regularisation(len(tk.u), w.regularisation),
        step_change_objective(context.last_step, context.step_change),
    )
    H = sum((o.H for o in objectives), start=np.zeros((len(tk.u), len(tk.u))))
    c = sum((o.c for o in objectives), start=np.zeros(len(tk.u)))
    return H, c


class GridDlsFormulation:
    """Grid argmax tracking by damped least squares (see the module doc); stateless."""

    name = "grid"

    def __init__(self, damping: float = GridDlsSettings.damping,
                 retraction_step: float = GridDlsSettings.retraction_step) -> None:
        self.settings = GridDlsSettings(damping, retraction_step)

    def reset(self) -> None:
        """Nothing to forget."""

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        try:
            context = problem.context
            retracting = isinstance(context, TickContext) and bool(np.all(np.isfinite(context.retraction_point)))
            if retracting:
                H, c = retraction_objective_sum(context, self.settings.retraction_step)
            else:
                H, c = problem.H, problem.c
            t1 = time.perf_counter()
            x = np.asarray(-np.linalg.solve(H + self.settings.damping * np.eye(problem.n), c), dtype=np.float64)
            x = self._bounded(problem, x)
            t2 = time.perf_counter()
        except Exception as exc:  # a singular or malformed tick is a failed tick, not a crash
            return checked_solution(problem, None, "error", time.perf_counter() - t0, 0.0, None, str(exc))
        return checked_solution(problem, x, "solved", t1 - t0, t2 - t1, None, MESSAGE)  # a direct solve: no iterations

    @staticmethod
    def _bounded(problem: TickProblem, x: FloatArray) -> FloatArray:
        """Scale x uniformly into the per-tick joint step |x_i| ≤ ``x_scale_i`` (keeping the
        direction, so the tasks stay coordinated), then clip it into the ``joint_limits`` rows."""
        if problem.x_scale.shape == x.shape and np.all(problem.x_scale > 0.0):
            ratio = float(np.max(np.abs(x) / problem.x_scale))
            if ratio > 1.0:
                x = x / ratio
        if "joint_limits" not in problem.row_blocks:
            return x
        _, lower, upper = problem.rows("joint_limits")
        return np.clip(x, lower, upper)


def create(**settings: float) -> GridDlsFormulation:
    """Registry factory (settings: ``damping``, ``retraction_step``)."""
    unknown = set(settings) - {"damping", "retraction_step"}
    if unknown:
        raise ConfigError(f"unknown grid settings {sorted(unknown)}; valid settings: damping, retraction_step")
    return GridDlsFormulation(**settings)
