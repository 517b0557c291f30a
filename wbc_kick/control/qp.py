"""The per-tick QP: typed pieces (``Objective``, ``Constraint``) and the assembled ``TickProblem``.

Variable x = Δu ∈ R^n, the change of the n = 25 actuated joint targets over one tick [rad]
(HipYawPitch pair = one coordinate). Every task builds a small typed piece; ``assemble`` stacks
them into

    minimise ½ xᵀ H x + cᵀ x   subject to   l ≤ A x ≤ u,

with named row blocks so that tests and other formulations can find "which rows mean what".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from wbc_kick.arrays import FloatArray


@dataclass(frozen=True)
class Objective:
    """½ xᵀ H x + cᵀ x, a cost term; ``name`` says which task it is."""

    name: str
    H: FloatArray
    c: FloatArray


@dataclass(frozen=True)
class LeastSquares:
    """Σ_k w_k (J_k x − r_k)², a task in residual form (constant dropped):

        ½ xᵀ H x + cᵀ x  with  H = 2 Jᵀ W J,  c = −2 Jᵀ W r,  W = diag(weights).

    :func:`assemble` stacks every such term of a tick and forms Jᵀ W J once (one product per
    tick instead of one per task); ``H`` and ``c`` give the term alone, for inspection.
    Each weight's units are 1 / (its row's unit)², e.g. 1/m² for a toe row, 1/rad² for an angle.
    """

    name: str
    J: FloatArray
    r: FloatArray
    weights: FloatArray

    def __post_init__(self) -> None:
        k = self.J.shape[0]
        if self.J.ndim != 2 or self.r.shape != (k,) or self.weights.shape != (k,):
            raise ValueError(f"least squares {self.name}: J {self.J.shape}, r {self.r.shape}, "
                             f"weights {self.weights.shape}")

    @classmethod
    def uniform(cls, name: str, J: FloatArray, r: FloatArray, weight: float) -> LeastSquares:
        """w ‖J x − r‖², one weight for every row."""
        return cls(name, J, r, np.full(J.shape[0], float(weight)))

    @property
    def H(self) -> FloatArray:
        return np.asarray(2.0 * (self.J.T * self.weights) @ self.J)

    @property
    def c(self) -> FloatArray:
        return np.asarray(-2.0 * (self.J.T * self.weights) @ self.r)


@dataclass(frozen=True)
class Constraint:
    """Rows l ≤ G x ≤ u (use ±inf for one-sided rows); ``name`` says what they keep."""

    name: str
    G: FloatArray
    lower: FloatArray
    upper: FloatArray

    def __post_init__(self) -> None:
        if self.G.ndim != 2 or self.lower.shape != (self.G.shape[0],) or self.upper.shape != self.lower.shape:
            raise ValueError(f"constraint {self.name}: G {self.G.shape}, bounds {self.lower.shape}/{self.upper.shape}")

    @property
    def rows(self) -> int:
        return int(self.G.shape[0])


@dataclass(frozen=True)
class TickProblem:
    """One tick's QP: ½ xᵀ H x + cᵀ x s.t. l ≤ A x ≤ u, with named row blocks.

    Attributes:
        H, c: cost (n×n symmetric PSD, n).
        A, lower, upper: stacked constraints (m×n, m, m).
        row_blocks: constraint name → slice of rows of A.
        objectives: cost term names (in the order summed).
        x_scale: a natural bound of |x| per coordinate [rad] (velocity limit × dt), for checks.
        context: what the problem was built from (a :class:`wbc_kick.control.tick.TickContext`), for
            formulations that solve their own, e.g. nonlinear, version of the same tick.
        structure: (m×n) bool, the entries of each row of A that can be non-zero in this layout
            (its Jacobians' structural sparsity), or None; solvers that keep a sparsity pattern
            store a row's whole structure when the row is first used, so a Jacobian entry that is
            zero only by the posture's symmetry does not force a new set-up when it turns non-zero.
    """

    H: FloatArray
    c: FloatArray
    A: FloatArray
    lower: FloatArray
    upper: FloatArray
    row_blocks: dict[str, slice]
    objectives: tuple[str, ...]
    x_scale: FloatArray = field(default_factory=lambda: np.zeros(0))
    context: Any = None
    structure: NDArray[np.bool_] | None = None

    @property
    def n(self) -> int:
        return int(self.H.shape[0])

    @property
    def m(self) -> int:
        return int(self.A.shape[0])

    def rows(self, name: str) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(G, lower, upper) of a named constraint block."""
        block = self.row_blocks[name]
        return self.A[block], self.lower[block], self.upper[block]

    def violation(self, x: FloatArray) -> float:
        """Largest constraint violation of x (≥ 0) [units of each row]."""
        ax = self.A @ x
        # One reduction over both sides, started at 0 (the same number as two maxima and 0).
        return float(np.maximum.reduce(np.maximum(self.lower - ax, ax - self.upper), initial=0.0))

    def block_violation(self, x: FloatArray, name: str) -> float:
        """Largest violation of one named block."""
        G, lo, hi = self.rows(name)
        gx = G @ x
        return float(max(0.0, np.max(lo - gx, initial=0.0), np.max(gx - hi, initial=0.0)))

    def cost(self, x: FloatArray) -> float:
        return float(0.5 * x @ self.H @ x + self.c @ x)


def assemble(objectives: Sequence[Objective | LeastSquares], constraints: Sequence[Constraint], n: int,
             x_scale: FloatArray | None = None, context: Any = None) -> TickProblem:
    """Sum the objectives and stack the constraints (in order) into a :class:`TickProblem`.

    The :class:`LeastSquares` terms are stacked into one residual J (Σ k × n) first, so that
    their whole Hessian is one product 2 Jᵀ W J."""
    squares = [o for o in objectives if isinstance(o, LeastSquares)]
    if squares:
        J = np.concatenate([s.J for s in squares])
        JtW = J.T * np.concatenate([s.weights for s in squares])
        H = JtW @ J
        H *= 2.0
        c = JtW @ np.concatenate([s.r for s in squares])
        c *= -2.0
    else:
        H, c = np.zeros((n, n)), np.zeros(n)
    for obj in objectives:
        if isinstance(obj, Objective):
            H += obj.H
            c += obj.c
    H = 0.5 * (H + H.T)
    m = sum(con.rows for con in constraints)
    A, lower, upper = np.empty((m, n)), np.empty(m), np.empty(m)
    blocks: dict[str, slice] = {}
    start = 0
    for con in constraints:  # written in place: one allocation per array, not a stack of copies
        block = blocks[con.name] = slice(start, start + con.rows)
        A[block], lower[block], upper[block] = con.G, con.lower, con.upper
        start += con.rows
    return TickProblem(H, c, A, lower, upper, blocks, tuple(o.name for o in objectives),
                       x_scale if x_scale is not None else np.zeros(n), context)
