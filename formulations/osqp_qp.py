"""``osqp``: the default formulation, one persistent OSQP workspace over the whole kick.

The workspace is set up on the first tick; every later tick only ``update``s the numbers of
P, q, A, l, u and warm-starts from the last solution. The matrices are stored with the entries that
have been non-zero so far (A is less than half full: a joint-limit row touches one joint, the toe's
rows only the two legs'), a used row of A with all the entries its ``TickProblem.structure`` allows
(at the symmetric stance some are zero by chance); a tick with a non-zero outside that pattern, or
a change of the problem's shape, sets the workspace up again with the union (``setups``: once per
kick with the tick QP's structure, four times without it).

The per-tick updates and the solve call OSQP's compiled solver directly (``OSQP._solver``, the
workspace the Python wrapper itself drives): the wrapper's ``update``/``solve`` add bookkeeping for
derivatives and a namespace of every info field, which cost as much as the C update itself at this
problem size. The numbers passed are the ones the wrapper would pass (bounds clamped to ±OSQP_INFTY).
"""

from __future__ import annotations

import time

import numpy as np
import osqp
import scipy.sparse as sp

from wbc_kick.control.formulation import USABLE, TickSolution, checked_solution
from wbc_kick.control.qp import TickProblem

_STATUS = {
    "solved": "solved",
    "solved inaccurate": "inaccurate",
    "maximum iterations reached": "max_iter",
    "primal infeasible": "infeasible",
    "primal infeasible inaccurate": "infeasible",
    "dual infeasible": "infeasible",
    "dual infeasible inaccurate": "infeasible",
}
#: ``scaling`` 0: OSQP's Ruiz equilibration is computed once, at setup, and kept for every later
#: ``update``; the tick's matrices change every tick (the task weights by 100× between phases), so
#: the setup's scaling soon misfits them. On 2,380 recorded ticks of four kicks, without it the
#: iterations fall from p99 670 to 158 (p50 20 both), the solve from p99 3.6 ms to 1.5 ms, and the
#: solution is as close to daqp's exact one (median relative difference 0.7 % against 0.9 %).
SETTINGS = {"verbose": False, "warm_starting": True, "polishing": False, "eps_abs": 1e-5, "eps_rel": 1e-5,
            "max_iter": 4000, "adaptive_rho": True, "check_termination": 10, "scaling": 0}


def _upper_pattern(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(row, column) of the upper triangle of an n×n matrix in csc (column-major) order."""
    cols = np.repeat(np.arange(n), np.arange(1, n + 1))
    rows = np.concatenate([np.arange(j + 1) for j in range(n)])
    return rows, cols


class _Pattern:
    """The stored entries of one matrix, kept as the union of every non-zero seen (``upper``: within
    the upper triangle). ``flat`` indexes them in the row-major matrix, in csc order."""

    def __init__(self, shape: tuple[int, int], upper: bool) -> None:
        rows, cols = _upper_pattern(shape[1]) if upper else np.nonzero(np.ones(shape[::-1], dtype=bool))[::-1]
        self.shape = shape
        self._candidates = np.asarray(rows) * shape[1] + np.asarray(cols)  # every entry it may store, csc order
        self._stored = np.zeros(len(self._candidates), dtype=bool)
        self.flat = self._candidates[:0]
        self._unstored = self._candidates

    def grow(self, matrix: np.ndarray, structure: np.ndarray | None = None) -> bool:
        """Add ``matrix``'s non-zeros to the pattern, and with ``structure`` (bool, the matrix's
        shape) every entry it allows in a row that has a non-zero; whether the pattern grew."""
        if not matrix.take(self._unstored).any():
            return False
        used = matrix != 0.0
        if structure is not None:
            used |= structure & used.any(axis=1, keepdims=True)
        self._stored |= used.take(self._candidates)
        self.flat, self._unstored = self._candidates[self._stored], self._candidates[~self._stored]
        return True

    def csc(self, matrix: np.ndarray) -> sp.csc_matrix:
        """``matrix`` with exactly the pattern's entries stored (zeros included)."""
        rows, cols = np.divmod(self.flat, self.shape[1])
        indptr = np.searchsorted(cols, np.arange(self.shape[1] + 1))
        return sp.csc_matrix((matrix.take(self.flat), rows, indptr), shape=self.shape)


class OsqpFormulation:
    """The QP through one persistent OSQP workspace."""

    name = "osqp"

    def __init__(self, **settings: object) -> None:
        self.settings = {**SETTINGS, **settings}
        self._solver: osqp.OSQP | None = None
        self._patterns: tuple[_Pattern, _Pattern] | None = None
        self.setups = 0
        self._infinity = 1e30

    def reset(self) -> None:
        self._solver = None
        self._patterns = None

    def _setup(self, problem: TickProblem, P: _Pattern, A: _Pattern) -> osqp.OSQP:
        """A new workspace over the patterns, warm-started from the last solution if there is one."""
        last = self._solver._solver.solution.x if self._solver is not None else None
        solver = self._solver = osqp.OSQP()
        solver.setup(P=P.csc(problem.H), q=problem.c, A=A.csc(problem.A), l=problem.lower, u=problem.upper,
                     **self.settings)
        if last is not None and len(last) == problem.n:
            solver.warm_start(x=last)
        self._infinity = float(solver.constant("OSQP_INFTY"))
        self.setups += 1
        return solver

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        try:
            solver, patterns = self._solver, self._patterns
            if solver is None or patterns is None or patterns[1].shape != problem.A.shape:
                patterns = self._patterns = (_Pattern(problem.H.shape, upper=True), _Pattern(problem.A.shape, False))
                patterns[0].grow(problem.H)
                patterns[1].grow(problem.A, problem.structure)
                self._solver = None
                solver = self._setup(problem, *patterns)
            elif patterns[0].grow(problem.H) | patterns[1].grow(problem.A, problem.structure):
                solver = self._setup(problem, *patterns)
            else:
                workspace = solver._solver
                workspace.update_data_vec(q=problem.c, l=np.maximum(problem.lower, -self._infinity),
                                          u=np.minimum(problem.upper, self._infinity))
                workspace.update_data_mat(P_x=problem.H.take(patterns[0].flat), P_i=None,
                                          A_x=problem.A.take(patterns[1].flat), A_i=None)
            t1 = time.perf_counter()
            workspace = solver._solver
            workspace.solve()
            info = workspace.info
            t2 = time.perf_counter()
        except Exception as exc:  # an internal solver error is a failed tick, not a crash
            self.reset()
            return checked_solution(problem, None, "error", time.perf_counter() - t0, 0.0, None, str(exc))
        status = _STATUS.get(info.status, "error")
        if status not in USABLE:
            self.reset()  # a failed solve leaves a poor warm start: begin the next tick afresh
        x = workspace.solution.x if status in USABLE else None
        return checked_solution(problem, x, status, t1 - t0, t2 - t1, int(info.iter), info.status,
                                primal_residual=float(info.prim_res))


def create(**settings: object) -> OsqpFormulation:
    """Registry factory."""
    return OsqpFormulation(**settings)
