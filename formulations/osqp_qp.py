"""``osqp``: the default formulation, one persistent OSQP workspace over the whole kick.

The workspace is set up on the first tick; every later tick only ``update``s the numbers of
P, q, A, l, u (the sparsity pattern is kept dense and fixed) and warm-starts from the last
solution. A change of the problem's shape (it does not happen within a kick) re-creates it.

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
SETTINGS = {"verbose": False, "warm_starting": True, "polishing": False, "eps_abs": 1e-5, "eps_rel": 1e-5,
            "max_iter": 4000, "adaptive_rho": True, "check_termination": 10}


def _upper_pattern(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(row, column) of the upper triangle of an n×n matrix in csc (column-major) order."""
    cols = np.repeat(np.arange(n), np.arange(1, n + 1))
    rows = np.concatenate([np.arange(j + 1) for j in range(n)])
    return rows, cols


def _dense_csc(matrix: np.ndarray, upper: bool = False) -> sp.csc_matrix:
    """A csc matrix that stores every entry (or the upper triangle), zeros included."""
    rows, cols = matrix.shape
    if upper:
        pattern = _upper_pattern(cols)
        indices = pattern[0]
        indptr = np.concatenate([[0], np.cumsum(np.arange(1, cols + 1))])
        data = matrix[pattern]
    else:
        indices = np.tile(np.arange(rows), cols)
        indptr = np.arange(0, rows * cols + 1, rows)
        data = matrix.ravel(order="F")
    return sp.csc_matrix((data, indices, indptr), shape=matrix.shape)


class OsqpFormulation:
    """The QP through one persistent OSQP workspace."""

    name = "osqp"

    def __init__(self, **settings: object) -> None:
        self.settings = {**SETTINGS, **settings}
        self._solver: osqp.OSQP | None = None
        self._shape: tuple[int, int] | None = None
        self.setups = 0
        self._upper: tuple[np.ndarray, np.ndarray] | None = None
        self._infinity = 1e30

    def reset(self) -> None:
        self._solver = None
        self._shape = None

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        try:
            if self._solver is None or self._shape != (problem.m, problem.n):
                self._solver = osqp.OSQP()
                self._solver.setup(P=_dense_csc(problem.H, upper=True), q=problem.c, A=_dense_csc(problem.A),
                                   l=problem.lower, u=problem.upper, **self.settings)
                self._shape = (problem.m, problem.n)
                self._upper = _upper_pattern(problem.n)
                self._infinity = float(self._solver.constant("OSQP_INFTY"))
                self.setups += 1
            else:
                assert self._upper is not None
                workspace = self._solver._solver
                workspace.update_data_vec(q=problem.c, l=np.maximum(problem.lower, -self._infinity),
                                          u=np.minimum(problem.upper, self._infinity))
                workspace.update_data_mat(P_x=problem.H[self._upper], P_i=None,
                                          A_x=problem.A.ravel(order="F"), A_i=None)
            t1 = time.perf_counter()
            workspace = self._solver._solver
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
