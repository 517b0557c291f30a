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

**Polish.** ADMM runs to a loose tolerance (1e-3), then the solution is polished as OSQP's own
``polishing`` does (Stellato et al. 2020, §5.3): the KKT system on the active set that ADMM's iterate
indicates is solved, and its solution is taken where it is the QP's exact optimum (no row violated,
every multiplier of its bound's sign). Where it is not, ADMM goes on to 1e-5 and the polish is
tried again; if that fails too, the 1e-5 ADMM solution is used. OSQP's built-in polish is not used
because it prints a line on stdout, whatever ``verbose`` says, for every problem without an active
row (about four ticks in ten here). On 2,494 recorded ticks of eight kicks
(``python benchmarks/osqp_settings.py --kicks 8``) this takes 0.8× the time of ADMM alone at 1e-5
at the median and a third at the p99, and is daqp's exact solution to rounding on every tick, where ADMM
alone was 6 % off at the p90 and up to 42 % off.

**The last tick's active set.** From one tick to the next the active set rarely changes, so each
tick first solves the KKT system on the last tick's optimal set (corrected up to
:data:`ACTIVE_SET_CHANGES` times, one row at a time, :func:`optimum_on`) and takes it where it is this
tick's exact optimum, checked as the polish's is; only where it is not does ADMM run (warm-started from
the last optimum) and polish. A kick's first tick, with no last set, grows one from no active row the
same way before it sets ADMM up. The answer is the same optimum either way (H ≻ 0: there is one), so the
kick is the same to rounding. On the benchmark's four kicks (2,154 ticks) ADMM then runs on 3 of them
(7 while the first tick went to ADMM, four of them the kicks' first), and the whole tick's solve stage
takes 31 µs at the median against 103 µs with ADMM and its polish every tick (``python
benchmarks/bench_formulations.py``, rows ``osqp`` and ``osqp-admm``, session 23's table run). A tick
that does run ADMM costs ~0.6–1.5 ms, so the fewer, the lower the p99. ``reuse_active_set=False``
turns it off.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
import osqp
import scipy.sparse as sp
from scipy.linalg import lapack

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
#: ``check_termination`` 3: with the polish, ADMM need only find the active set, which it has after a
#: few iterations (median 3): on the 2,494 ticks above, the solve's p50 is 0.86× that of checking
#: every 10 iterations, with the same share of polished ticks.
SETTINGS = {"verbose": False, "warm_starting": True, "polishing": False, "eps_abs": 1e-3, "eps_rel": 1e-3,
            "max_iter": 4000, "adaptive_rho": True, "check_termination": 3, "scaling": 0}
#: Corrections of the last tick's active set tried before ADMM runs (:func:`optimum_on`). On the
#: 2,154 ticks of the benchmark's four kicks (session 21), 0 / 1 / 2 / 4 / 10 corrections solve 85.4 /
#: 90.7 / 97.2 / 99.1 / 99.7 % of the ticks without ADMM; session 20's step, which changed every wrong
#: row at once, left 50 of them to ADMM at 10, against 3 now. A correction costs one KKT solve (~30 µs
#: with its checks); ADMM from the last optimum, where the set has changed that much, took 20–300
#: iterations and 0.6–1.5 ms, so the fewer such ticks, the lower the p99.
ACTIVE_SET_CHANGES = 10
#: ADMM's tolerance where the first polish fails (ADMM alone used it before the polish).
REFINED_EPS = 1e-5
#: A polished solution is the optimum if it violates no row by more than this [rad, m] and no
#: multiplier has the wrong sign by more than POLISH_DUAL.
POLISH_VIOLATION, POLISH_DUAL = 1e-7, 1e-9


class ActiveSetOptimum(NamedTuple):
    """The QP's optimum found on an active set: x, its ``problem.violation``, the multipliers y (m,
    OSQP's signs: > 0 at an upper bound, 0 off the set) and the set (rows, which at the upper bound)."""

    x: np.ndarray
    violation: float
    y: np.ndarray
    active: np.ndarray
    upper: np.ndarray


def polished(problem: TickProblem, x: np.ndarray, y: np.ndarray) -> ActiveSetOptimum | None:
    """The exact optimum on the active set that ADMM's primal and dual iterate (x, y) indicate, with
    its ``problem.violation``, or None where that set is not the optimal one.

    A row is taken as active at its lower bound where z − l < −y, at its upper where u − z < y
    (z = clip(A x, l, u); OSQP's rule, y > 0 on an upper bound); :func:`optimum_on` does the rest."""
    z = np.minimum(np.maximum(problem.A @ x, problem.lower), problem.upper)
    upper = problem.upper - z < y
    return optimum_on(problem, upper | (z - problem.lower < -y), upper)


def optimum_on(problem: TickProblem, active: np.ndarray, upper: np.ndarray,
               changes: int = 0) -> ActiveSetOptimum | None:
    """The QP's optimum with the rows ``active`` held at their upper bound (where ``upper``) or their
    lower bound, or None where that set is not the optimal one; with ``changes`` > 0 the set may be
    corrected that many times first.

    On the active rows G x = b the KKT system [H Gᵀ; G 0] [x; λ] = [−c; b] gives stationarity and
    complementarity; the solution is returned if it is also primal feasible (no row violated by more
    than POLISH_VIOLATION) and dual feasible (λ ≥ 0 on upper, ≤ 0 on lower bounds, within
    POLISH_DUAL): then it satisfies all of the QP's optimality conditions, and H ≻ 0 makes it the
    only optimum. A correction changes one row: the row whose multiplier is the most wrong leaves
    the set, or, where every sign is right, the most violated row joins it at the bound it violates.
    Changing every such row at once (a primal-dual active-set step, session 20) cycled where a joint
    velocity row goes from one bound to the other in a tick: dropping it violates its neighbours, and
    the next step adds them all. One row at a time is not guaranteed to converge either, which is why
    the number is bounded and the answer checked."""
    n = problem.n
    A, lower, upper_bound = problem.A, problem.lower, problem.upper
    for _ in range(changes + 1):
        k = int(np.count_nonzero(active))
        if k == 0:
            kkt, rhs = problem.H, -problem.c
        else:
            G = A[active]
            kkt = np.zeros((n + k, n + k))
            kkt[:n, :n], kkt[:n, n:], kkt[n:, :n] = problem.H, G.T, G
            rhs = np.concatenate([-problem.c, np.where(upper[active], upper_bound[active], lower[active])])
        _, _, solution, info = lapack.dgesv(kkt, rhs)
        if info != 0 or not math.isfinite(float(solution @ solution)):  # one number: NaN or inf anywhere
            return None
        x, multipliers = solution[:n], solution[n:]
        ax = A @ x
        below, above = lower - ax, ax - upper_bound
        violation = float(np.maximum.reduce(np.maximum(below, above), initial=0.0))
        # Each multiplier with the sign its bound wants (≥ 0), the most wrong first if any is wrong.
        signed = np.where(upper[active], multipliers, -multipliers) if k > 0 else multipliers
        wrong = k > 0 and float(signed.min()) < -POLISH_DUAL
        if violation <= POLISH_VIOLATION and not wrong:
            y = np.zeros(problem.m)
            y[active] = multipliers
            return ActiveSetOptimum(x, violation, y, active, upper)
        active, upper = active.copy(), upper.copy()
        if wrong:
            active[np.flatnonzero(active)[int(np.argmin(signed))]] = False
        else:
            row = int(np.argmax(np.maximum(below, above)))
            active[row], upper[row] = True, bool(above[row] > POLISH_VIOLATION)
    return None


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

    def __init__(self, polish: bool = True, reuse_active_set: bool = True,
                 active_set_changes: int = ACTIVE_SET_CHANGES, **settings: object) -> None:
        self.polish = polish
        self.reuse_active_set = polish and reuse_active_set
        self.active_set_changes = active_set_changes
        self.settings = {**SETTINGS, **({} if polish else {"eps_abs": REFINED_EPS, "eps_rel": REFINED_EPS}),
                         **settings}
        self._solver: osqp.OSQP | None = None
        self._patterns: tuple[_Pattern, _Pattern] | None = None
        #: The last tick's optimum and its active set (None: not found on an active set).
        self._last: ActiveSetOptimum | None = None
        self.setups = 0
        #: Ticks whose solution is the polished one after the first / after the refined ADMM, and
        #: ticks solved on the last tick's active set without ADMM.
        self.polished, self.refined, self.reused = 0, 0, 0
        self._infinity = 1e30
        # OSQP() without an algebra looks for its CUDA and MKL modules by importing them, every time:
        # ~0.1 ms (timeit), ~0.9 ms in a tick that sets a workspace up (cProfile). Found once here.
        self._algebra = osqp.default_algebra()

    def reset(self) -> None:
        self._solver = None
        self._patterns = None
        self._last = None

    def _setup(self, problem: TickProblem, P: _Pattern, A: _Pattern, warm: np.ndarray | None) -> osqp.OSQP:
        """A new workspace over the patterns, warm-started from ``warm`` (the last tick's optimum) or
        else the last workspace's solution, if there is one."""
        last = warm if warm is not None else (self._solver._solver.solution.x if self._solver is not None else None)
        solver = self._solver = osqp.OSQP(algebra=self._algebra)
        solver.setup(P=P.csc(problem.H), q=problem.c, A=A.csc(problem.A), l=problem.lower, u=problem.upper,
                     **self.settings)
        if last is not None and len(last) == problem.n:
            solver.warm_start(x=last)
        self._infinity = float(solver.constant("OSQP_INFTY"))
        self.setups += 1
        return solver

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        last = self._last
        if last is not None and (len(last.x), len(last.active)) != (problem.n, problem.m):
            last = None  # another problem's shape: neither its set nor its warm start fits
        if self.reuse_active_set and (last is not None or self._solver is None):
            # From tick to tick the active set rarely changes: where the last one is still optimal
            # its KKT solve is this tick's exact optimum, the polish's answer without ADMM. A kick's
            # first tick (no workspace yet) starts from no active row, so that ADMM's set-up waits
            # for a tick that needs it.
            if last is not None:
                active, upper, note = last.active, last.upper, "solved on the last tick's active set"
            else:
                active, upper = np.zeros(problem.m, dtype=bool), np.zeros(problem.m, dtype=bool)
                note = "solved on an active set grown from no active row"
            found = optimum_on(problem, active, upper, self.active_set_changes)
            if found is not None:
                self._last = found
                self.reused += 1
                return checked_solution(problem, found.x, "solved", 0.0, time.perf_counter() - t0, 0, note,
                                        violation=found.violation)
        self._last = None
        try:
            solver, patterns = self._solver, self._patterns
            if solver is None or patterns is None or patterns[1].shape != problem.A.shape:
                patterns = self._patterns = (_Pattern(problem.H.shape, upper=True), _Pattern(problem.A.shape, False))
                patterns[0].grow(problem.H)
                patterns[1].grow(problem.A, problem.structure)
                self._solver = None
                solver = self._setup(problem, *patterns, None if last is None else last.x)
            elif patterns[0].grow(problem.H) | patterns[1].grow(problem.A, problem.structure):
                solver = self._setup(problem, *patterns, None if last is None else last.x)
            else:
                workspace = solver._solver
                workspace.update_data_vec(q=problem.c, l=np.maximum(problem.lower, -self._infinity),
                                          u=np.minimum(problem.upper, self._infinity))
                workspace.update_data_mat(P_x=problem.H.take(patterns[0].flat), P_i=None,
                                          A_x=problem.A.take(patterns[1].flat), A_i=None)
                if last is not None:
                    workspace.warm_start(last.x, last.y)  # the workspace's own iterate is ticks old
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
            return checked_solution(problem, None, status, t1 - t0, t2 - t1, int(info.iter), info.status)
        iterations = int(info.iter)
        if not self.polish:
            return checked_solution(problem, workspace.solution.x, status, t1 - t0, time.perf_counter() - t1,
                                    iterations, info.status, primal_residual=float(info.prim_res))
        found = polished(problem, workspace.solution.x, workspace.solution.y)
        self.polished += found is not None
        if found is None:  # ADMM on from its iterate to the tight tolerance, and the polish once more
            solver.update_settings(eps_abs=REFINED_EPS, eps_rel=REFINED_EPS)
            workspace.solve()
            solver.update_settings(eps_abs=self.settings["eps_abs"], eps_rel=self.settings["eps_rel"])
            iterations += int(workspace.info.iter)
            found = polished(problem, workspace.solution.x, workspace.solution.y)
            self.refined += found is not None
        if found is None:  # the refined ADMM answer, as ADMM alone would give it
            status = _STATUS.get(workspace.info.status, "error")
            if status not in USABLE:
                self.reset()
            return checked_solution(problem, workspace.solution.x if status in USABLE else None, status, t1 - t0,
                                    time.perf_counter() - t1, iterations, info.status,
                                    primal_residual=float(workspace.info.prim_res))
        self._last = found  # a polished solution's residual is its own violation
        return checked_solution(problem, found.x, status, t1 - t0, time.perf_counter() - t1, iterations,
                                info.status, violation=found.violation)


def create(polish: bool = True, reuse_active_set: bool = True, active_set_changes: int = ACTIVE_SET_CHANGES,
           **settings: object) -> OsqpFormulation:
    """Registry factory (``polish=False``: ADMM alone, to 1e-5; ``reuse_active_set=False``: ADMM
    and its polish every tick; ``active_set_changes``: corrections of the last active set tried)."""
    return OsqpFormulation(polish, reuse_active_set, active_set_changes, **settings)


def create_admm(**settings: object) -> OsqpFormulation:
    """``osqp-admm``: ADMM and its polish every tick, no active set kept from tick to tick (what
    ``osqp`` was before session 20; the benchmark's row of OSQP itself)."""
    formulation = OsqpFormulation(True, False, ACTIVE_SET_CHANGES, **settings)
    formulation.name = "osqp-admm"
    return formulation
