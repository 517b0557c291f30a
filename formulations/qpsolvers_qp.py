"""``qpsolvers-*``: the tick's QP through :func:`qpsolvers.solve_problem`, one backend per name.

The two-sided rows l ≤ A x ≤ u become what qpsolvers takes::

    minimise ½ xᵀ P x + qᵀ x   s.t.   G x ≤ h,   A_eq x = b,   lb ≤ x ≤ ub

* the identity rows of the ``joint_limits`` block become the box lb ≤ x ≤ ub;
* every other row gives G-rows ``A_i x ≤ u_i`` and ``−A_i x ≤ −l_i`` for its finite sides
  (a side at ±1e20 = :data:`wbc_kick.control.limits.INF` is inactive and dropped);
* a row with l_i = u_i is an equality.

The conversion is the build time, ``solve_problem`` the solve time. No state is kept between
ticks (qpsolvers sets every backend up afresh); ``reset`` has nothing to forget.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.formulation import USABLE, TickSolution, checked_solution
from wbc_kick.control.limits import INF
from wbc_kick.control.qp import TickProblem
from wbc_kick.errors import FormulationUnavailableError

try:
    import qpsolvers
except ImportError:  # reported by the factories, with how to install it
    qpsolvers = None  # type: ignore[assignment]

#: Backend → pip requirement that installs it.
INSTALL = {
    "proxqp": "pip install 'qpsolvers[proxqp]'",
    "daqp": "pip install 'qpsolvers[daqp]'",
    "quadprog": "pip install 'qpsolvers[quadprog]'",
    "clarabel": "pip install 'qpsolvers[clarabel]'",
}
#: Backend settings that differ from the backend's own defaults. proxqp's default eps_abs of 1e-3
#: is about one joint step (x is of the order of 1e-3 rad), so it is tightened; without an
#: iteration cap it spent about a minute on an infeasible tick (with one it reports
#: PRIMAL_INFEASIBLE after ~10 iterations).
DEFAULT_SETTINGS: dict[str, dict[str, Any]] = {
    "proxqp": {"eps_abs": 1e-7, "eps_rel": 0.0, "max_iter": 1000},
    "daqp": {},
    "quadprog": {},
    "clarabel": {},
}


@dataclass(frozen=True)
class QpsolversProblem:
    """The tick's QP in qpsolvers' form (dense); ``None`` where a part is absent."""

    P: FloatArray
    q: FloatArray
    G: FloatArray | None
    h: FloatArray | None
    A: FloatArray | None
    b: FloatArray | None
    lb: FloatArray | None
    ub: FloatArray | None


def split_rows(problem: TickProblem) -> QpsolversProblem:
    """Convert l ≤ A x ≤ u into box + one-sided G rows + equalities (see the module doc).

    Raises:
        ValueError: H, c or A hold NaN/inf, or a bound is NaN (the backends do not check; ProxQP
            then runs to its iteration cap for seconds).
    """
    n = problem.n
    if not (np.isfinite(problem.H).all() and np.isfinite(problem.c).all() and np.isfinite(problem.A).all()
            and not np.isnan(problem.lower).any() and not np.isnan(problem.upper).any()):
        raise ValueError("non-finite problem data (NaN/inf in H, c, A or NaN in the bounds)")
    general = np.ones(problem.m, dtype=bool)
    lb = ub = None
    block = problem.row_blocks.get("joint_limits")
    if block is not None:
        G_box, lo_box, hi_box = problem.rows("joint_limits")
        if G_box.shape == (n, n) and np.array_equal(G_box, np.eye(n)):
            general[block] = False
            lb = np.where(lo_box <= -INF, -np.inf, lo_box)
            ub = np.where(hi_box >= INF, np.inf, hi_box)
    A, lower, upper = problem.A[general], problem.lower[general], problem.upper[general]
    has_lower, has_upper = lower > -INF, upper < INF
    equal = has_lower & has_upper & (lower == upper)
    up, down = has_upper & ~equal, has_lower & ~equal
    G = np.vstack([A[up], -A[down]])
    h = np.concatenate([upper[up], -lower[down]])
    return QpsolversProblem(
        P=problem.H, q=problem.c, G=G if len(h) else None, h=h if len(h) else None,
        A=A[equal] if equal.any() else None, b=upper[equal] if equal.any() else None, lb=lb, ub=ub)


def _proxqp_status(solution: Any) -> tuple[str, int | None, str]:
    info = solution.extras.get("info")
    if info is None:
        return ("solved" if solution.found else "error"), None, "no proxqp info"
    name = str(info.status).rsplit(".", 1)[-1]
    status = {"PROXQP_SOLVED": "solved", "PROXQP_MAX_ITER_REACHED": "max_iter",
              "PROXQP_PRIMAL_INFEASIBLE": "infeasible", "PROXQP_DUAL_INFEASIBLE": "infeasible",
              "PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE": "infeasible"}.get(name, "error")
    return status, int(info.iter), name


def _clarabel_status(solution: Any) -> tuple[str, int | None, str]:
    name = str(solution.extras.get("status", "unknown")).rsplit(".", 1)[-1]
    status = {"Solved": "solved", "AlmostSolved": "inaccurate", "MaxIterations": "max_iter", "MaxTime": "max_iter",
              "PrimalInfeasible": "infeasible", "DualInfeasible": "infeasible",
              "AlmostPrimalInfeasible": "infeasible", "AlmostDualInfeasible": "infeasible"}.get(name, "error")
    return status, None, name  # qpsolvers does not pass Clarabel's iteration count on


def _quadprog_status(solution: Any) -> tuple[str, int | None, str]:
    iterations = solution.extras.get("iterations")
    count = int(np.ravel(iterations)[0]) if iterations is not None else None
    if solution.found:
        return "solved", count, "optimal"
    # quadprog's only failure that qpsolvers does not raise is "constraints are inconsistent".
    return "infeasible", count, "quadprog: constraints are inconsistent, no solution"


def _daqp_status(solution: Any) -> tuple[str, int | None, str]:
    # qpsolvers passes neither daqp's exit flag (a "soft optimal" shows as found) nor its iterations.
    if solution.found:
        return "solved", None, "optimal"
    return "error", None, "daqp failed (qpsolvers does not pass its exit flag on)"


_STATUS = {"proxqp": _proxqp_status, "clarabel": _clarabel_status, "quadprog": _quadprog_status,
           "daqp": _daqp_status}


class QpsolversFormulation:
    """The QP through ``qpsolvers.solve_problem(problem, solver=backend)``.

    Args:
        backend: one of :data:`INSTALL`.
        **settings: passed to the backend (override :data:`DEFAULT_SETTINGS`).

    Raises:
        FormulationUnavailableError: qpsolvers or the backend is not installed.
    """

    def __init__(self, backend: str, **settings: Any) -> None:
        if backend not in INSTALL:
            raise FormulationUnavailableError(
                f"qpsolvers backend {backend!r} is not wrapped; wrapped backends: {', '.join(sorted(INSTALL))}")
        if qpsolvers is None:
            raise FormulationUnavailableError(
                f"qpsolvers-{backend} needs qpsolvers; install it with {INSTALL[backend]}")
        if backend not in qpsolvers.available_solvers:
            raise FormulationUnavailableError(
                f"qpsolvers backend {backend!r} is not installed; install it with {INSTALL[backend]}")
        self.backend = backend
        self.name = f"qpsolvers-{backend}"
        self.settings = {**DEFAULT_SETTINGS[backend], **settings}
        self._status = _STATUS[backend]

    def reset(self) -> None:
        """Nothing to forget: every tick is set up afresh."""

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        try:
            parts = split_rows(problem)
            qp = qpsolvers.Problem(parts.P, parts.q, parts.G, parts.h, parts.A, parts.b, parts.lb, parts.ub)
        except Exception as exc:  # a malformed tick is a failed tick, not a crash
            return checked_solution(problem, None, "error", time.perf_counter() - t0, 0.0, None,
                                    f"conversion: {exc}")
        t1 = time.perf_counter()
        try:
            # Backends warn on every unsolved tick; the status carries that information instead.
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = qpsolvers.solve_problem(qp, solver=self.backend, **self.settings)
        except Exception as exc:  # qpsolvers raises on bad input (NaN, non-convex P, ...)
            return checked_solution(problem, None, "error", t1 - t0, time.perf_counter() - t1, None,
                                    f"{type(exc).__name__}: {exc}")
        t2 = time.perf_counter()
        status, iterations, message = self._status(result)
        x = np.asarray(result.x, dtype=float) if status in USABLE and result.x is not None else None
        return checked_solution(problem, x, status, t1 - t0, t2 - t1, iterations, message)


def create_proxqp(**settings: Any) -> QpsolversFormulation:
    """Registry factory of ``qpsolvers-proxqp`` (ProxQP, dense backend)."""
    return QpsolversFormulation("proxqp", **settings)


def create_daqp(**settings: Any) -> QpsolversFormulation:
    """Registry factory of ``qpsolvers-daqp``."""
    return QpsolversFormulation("daqp", **settings)


def create_quadprog(**settings: Any) -> QpsolversFormulation:
    """Registry factory of ``qpsolvers-quadprog`` (Goldfarb–Idnani)."""
    return QpsolversFormulation("quadprog", **settings)


def create_clarabel(**settings: Any) -> QpsolversFormulation:
    """Registry factory of ``qpsolvers-clarabel`` (interior point)."""
    return QpsolversFormulation("clarabel", **settings)
