"""The formulation interface: one signature, ``solve(problem) -> TickSolution``.

A formulation turns one tick's :class:`~wbc_kick.control.qp.TickProblem` into a command Δu. It never
raises for a bad tick: failures come back as a status (the controller then takes its fallback).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.qp import TickProblem

STATUSES = ("solved", "inaccurate", "infeasible", "max_iter", "error")
#: Statuses whose command is used: "inaccurate" is a near-miss (OSQP "solved inaccurate", Clarabel
#: "AlmostSolved", daqp "soft optimal", IPOPT "acceptable level"), counted apart (``qp_inaccurate``).
USABLE = ("solved", "inaccurate")


@dataclass(frozen=True)
class TickSolution:
    """Result of one tick's solve.

    Attributes:
        x: the command Δu [rad] (zeros unless the status is in :data:`USABLE`).
        status: one of :data:`STATUSES`.
        build_time_s: time spent turning the problem into the solver's form [s].
        solve_time_s: time in the solver [s].
        iterations: solver iterations; None where the solver does not report them (or is not iterative).
        primal_residual: ‖max(0, l − A x, A x − u)‖_∞ as reported or recomputed.
        constraint_violation: largest violation of l ≤ A x ≤ u recomputed on x.
        message: the solver's own status text.
    """

    x: FloatArray
    status: str
    build_time_s: float
    solve_time_s: float
    iterations: int | None
    primal_residual: float
    constraint_violation: float
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status in USABLE


def checked_solution(problem: TickProblem, x: FloatArray | None, status: str, build_time_s: float,
                     solve_time_s: float, iterations: int | None, message: str = "",
                     primal_residual: float | None = None, violation: float | None = None) -> TickSolution:
    """A :class:`TickSolution` with the residual checks recomputed; non-finite x becomes "error".
    ``violation``: ``problem.violation(x)`` where the caller has just computed it for this x."""
    if x is None or x.shape != (problem.n,) or not np.isfinite(x).all():
        return TickSolution(np.zeros(problem.n), "error" if status in USABLE else status, build_time_s,
                            solve_time_s, iterations, math.inf, math.inf, message or "no finite solution")
    if violation is None:
        violation = problem.violation(x)
    residual = violation if primal_residual is None else float(primal_residual)
    return TickSolution(np.asarray(x, dtype=float), status, build_time_s, solve_time_s, iterations, residual,
                        violation, message)


@runtime_checkable
class Formulation(Protocol):
    """What every registered formulation provides."""

    name: str

    def solve(self, problem: TickProblem) -> TickSolution:
        """Solve one tick; never raises."""
        ...

    def reset(self) -> None:
        """Forget warm-start state (a new kick)."""
        ...
