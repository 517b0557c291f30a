"""``daqp``: the QP through one persistent :class:`daqp.Model` (dual active set, dense), no qpsolvers.

DAQP takes ``blower ≤ [x_box; A x] ≤ bupper``: the first entries of the bounds are simple bounds
on x. The identity rows of the ``joint_limits`` block are passed that way; every other row is a
general row. The model is set up on the first tick; later ticks copy the numbers into the
arrays the model was set up with and call ``Model.update`` (H is re-factorised there) and
``solve``, which starts from the previous tick's active set (DAQP keeps it when ``sense`` is
not passed). A failed solve discards the model, so a bad tick cannot leave a stale active set.
The model reads the buffers it was set up with (a bound changed in place there shows up at the
next ``update``), so this class owns them and only ever copies into them.

Measured on the recorded kick ticks (n = 25, 45 rows; 2-core Xeon): ``update`` + ``solve`` p50
15 µs, a fresh ``daqp.solve`` 15 µs (the refactorisation of H dominates; the warm start cuts the
iterations from 2.8 to 1.7 on average); the whole ``solve()`` here ≈ 40 µs, of which ~15 µs are
the shared residual checks of :func:`~wbc_kick.control.formulation.checked_solution`.

Bounds at ±1e20 (inactive, :data:`wbc_kick.control.limits.INF`) are passed as DAQP's own infinity ±1e30
(an ``inf`` bound gives NaN solutions in daqp 0.11).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.formulation import USABLE, TickSolution, checked_solution
from wbc_kick.control.limits import INF
from wbc_kick.control.qp import TickProblem
from wbc_kick.errors import ConfigError, FormulationUnavailableError

try:
    import daqp
except ImportError:  # reported by the factory, with how to install it
    daqp = None

#: DAQP's infinity (its default for absent bounds).
DAQP_INF = 1e30
#: DAQP exit flags (https://darnstrom.github.io/daqp/parameters) → TickSolution status.
EXIT_FLAGS = {2: "inaccurate", 1: "solved", -1: "infeasible", -2: "error", -3: "infeasible", -4: "max_iter",
              -5: "error", -6: "error", -7: "max_iter"}
EXIT_MESSAGES = {2: "soft optimal", 1: "optimal", -1: "infeasible", -2: "cycling", -3: "unbounded",
                 -4: "iteration limit", -5: "non-convex", -6: "overdetermined initial active set",
                 -7: "time limit"}


@dataclass(frozen=True)
class _Layout:
    """Where the simple bounds (``box``, the identity ``joint_limits`` block) and the general
    rows (``general``, at most two runs of rows) of a problem are."""

    shape: tuple[int, int]
    box: slice | None
    general: tuple[slice, ...]

    @property
    def rows(self) -> int:
        """Entries of DAQP's bound vectors (simple bounds first)."""
        box = 0 if self.box is None else self.shape[1]
        return box + sum(g.stop - g.start for g in self.general)


def _layout(problem: TickProblem, identity: FloatArray) -> _Layout:
    """The layout of ``problem``: its ``joint_limits`` block is the box if it is the n×n identity."""
    m, n = problem.m, problem.n
    box = problem.row_blocks.get("joint_limits")
    if box is None or not (box.stop - box.start == n and np.array_equal(problem.A[box], identity)):
        return _Layout((m, n), None, (slice(0, m),))
    general = tuple(g for g in (slice(0, box.start), slice(box.stop, m)) if g.stop > g.start)
    return _Layout((m, n), box, general)


class DaqpFormulation:
    """The QP through one persistent DAQP workspace, warm-started from the last active set.

    Args:
        **settings: DAQP settings (``primal_tol``, ``iter_limit``, ...; see ``daqp.Model.settings``).

    Raises:
        FormulationUnavailableError: daqp is not installed.
        ConfigError: an unknown setting.
    """

    name = "daqp"

    def __init__(self, **settings: Any) -> None:
        if daqp is None:
            raise FormulationUnavailableError("formulation 'daqp' needs daqp; install it with pip install daqp")
        known = set(daqp.Model().settings)
        unknown = set(settings) - known
        if unknown:
            raise ConfigError(f"unknown daqp settings {sorted(unknown)}; valid settings: {', '.join(sorted(known))}")
        self.settings = dict(settings)
        self.setups = 0
        self._model: Any = None
        self._layout: _Layout | None = None
        self._identity = np.zeros((0, 0))
        # The model reads the arrays it was set up and updated with, so they are owned here.
        self._H = self._f = self._A = self._upper = self._lower = np.zeros(0)

    def reset(self) -> None:
        self._model = None
        self._layout = None

    def _fill(self, problem: TickProblem, layout: _Layout) -> None:
        """Copy this tick's numbers into the owned arrays (allocated when the layout changes)."""
        n = problem.n
        if self._layout != layout:
            self._H, self._f = np.empty((n, n)), np.empty(n)
            self._A = np.empty((layout.rows - (0 if layout.box is None else n), n))
            self._upper, self._lower = np.empty(layout.rows), np.empty(layout.rows)
        np.copyto(self._H, problem.H)
        np.copyto(self._f, problem.c)
        start = 0
        if layout.box is not None:
            self._upper[:n] = problem.upper[layout.box]
            self._lower[:n] = problem.lower[layout.box]
            start = n
        row = 0
        for rows in layout.general:
            count = rows.stop - rows.start
            self._A[row: row + count] = problem.A[rows]
            self._upper[start + row: start + row + count] = problem.upper[rows]
            self._lower[start + row: start + row + count] = problem.lower[rows]
            row += count
        np.putmask(self._upper, self._upper >= INF, DAQP_INF)
        np.putmask(self._lower, self._lower <= -INF, -DAQP_INF)

    def solve(self, problem: TickProblem) -> TickSolution:
        t0 = time.perf_counter()
        try:
            if self._identity.shape != (problem.n, problem.n):
                self._identity = np.eye(problem.n)
            layout = _layout(problem, self._identity)
            fresh = self._model is None or self._layout != layout
            self._fill(problem, layout)
            if fresh:
                self._model = daqp.Model()
                self._model.settings = self.settings
                exitflag = self._model.setup(self._H, self._f, self._A, self._upper, self._lower)[0]
                self._layout = layout
                self.setups += 1
            else:
                exitflag = self._model.update(H=self._H, f=self._f, A=self._A, bupper=self._upper,
                                              blower=self._lower)
            t1 = time.perf_counter()
            if exitflag < 0:
                self.reset()
                return checked_solution(problem, None, "error", t1 - t0, 0.0, None,
                                        f"daqp setup/update failed ({exitflag})")
            x, _, exitflag, info = self._model.solve()
            t2 = time.perf_counter()
        except Exception as exc:  # an internal solver error is a failed tick, not a crash
            self.reset()
            return checked_solution(problem, None, "error", time.perf_counter() - t0, 0.0, None, str(exc))
        status = EXIT_FLAGS.get(int(exitflag), "error")
        if status not in USABLE:
            self.reset()
        message = EXIT_MESSAGES.get(int(exitflag), f"exit flag {exitflag}")
        return checked_solution(problem, np.array(x) if status in USABLE else None, status, t1 - t0, t2 - t1,
                                int(info["iterations"]), message)


def create(**settings: Any) -> DaqpFormulation:
    """Registry factory."""
    return DaqpFormulation(**settings)
