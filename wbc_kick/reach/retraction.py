"""Retraction point of the kicking foot: the paper's reference solver (§IV.A, eqs 4–7).

With p_h the point the foot must hit and v_h the unit hit direction::

    g(p)   = (p_h − p)ᵀ v_h / ‖p_h − p‖                 (4)  cosine between "p → p_h" and v_h
    ĝ(p)   = (1 + g(p)) / 2 ∈ [0, 1]                    (5)
    f_δ(p) = (1 − δ) ‖p − p_h‖ + δ ĝ(p),  δ ∈ [0, 1]    (6)
    p_r    = argmax_{p ∈ Ω} f_δ(p)                      (7)  Ω = reachable cell centres

g(p) = 1 iff p_h − p = λ v_h with λ > 0 (the foot is straight behind the target). The paper uses
δ = 1 − 10⁻³.

Units: the distance ‖p − p_h‖ in f_δ is in **metres** everywhere in this package (ĝ is
dimensionless). With δ = 1 − 10⁻³, 1 m of distance then weighs as much as 10⁻³ of ĝ: the distance
only breaks ties between (almost) equally aligned points, and p_r is the farthest of the best-aligned
cells. NaoTH measured the distance in millimetres, which with the same δ weighs distance 1000×
more (the same as δ ≈ 0.5 with metres); on our grids that moves p_r off the kick line for turned
kicks (e.g. ball (0.17, 0.10) m, −20°: ĝ(p_r) 0.948 → 0.938), so we keep metres. Because the distance
gradient is then only 10⁻³, a plain gradient ascent stalls (and chatters) on the ridge g = 1; the
per-cycle local optimisation the controller runs by default is therefore :func:`climb_step`, a
hill-climb over the grid cells, which compares f_δ of cells (1 cm back along the line: +10⁻⁵).

Pass as p_h the point the grid holds the foot at contact: the NAO grid holds the centre of the
round foot front, so callers pass p_f (eq 2); both lie on the same line along v_h.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wbc_kick.arrays import as_vector3, clip
from wbc_kick.errors import InvalidRequestError
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.request import MIN_DIRECTION_NORM

#: The paper's weight of alignment against distance (§IV.A).
DEFAULT_DELTA = 1.0 - 1e-3
#: Farthest retraction point from p_h [m]. With δ = 1 − 10⁻³ the argmax is the farthest of the
#: best-aligned cells, and the physically verified grid reaches 47 cm in x: a swing from its back
#: edge is 19 cm long and tips the capture point out of the support polygon at 2 m/s. NaoTH limits
#: ‖p − p_kick‖ to 180 mm on the real robot; 150 mm is the swing of the old grids' default kick.
MAX_RETRACTION_DISTANCE = 0.15
#: Below this distance [m] a point counts as coinciding with p_h, where g is undefined.
COINCIDENT_DISTANCE = 1e-12

Vec3 = tuple[float, float, float]


def _unit3(direction: ArrayLike, name: str = "v_h") -> Vec3:
    """``direction`` normalised to a unit vector; InvalidRequestError if non-finite or (almost) zero."""
    x, y, z = as_vector3(direction, name)
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < MIN_DIRECTION_NORM:
        raise InvalidRequestError(f"{name} must be a non-zero vector, got {[x, y, z]} (norm {norm:.3g})")
    return x / norm, y / norm, z / norm


def _check_delta(delta: float) -> float:
    if not isinstance(delta, (int, float, np.floating, np.integer)) or not (0.0 <= delta <= 1.0):
        raise InvalidRequestError(f"delta must be a number in [0, 1], got {delta!r}")
    return float(delta)


def _points(points: ArrayLike) -> NDArray[np.float64]:
    array = np.asarray(points, dtype=np.float64)
    if array.ndim == 0 or array.shape[-1] != 3:
        raise InvalidRequestError(f"points must have shape (3,) or (N, 3), got shape {array.shape}")
    if not np.isfinite(array).all():
        raise InvalidRequestError("points must be finite (no NaN or inf)")
    return array


def alignment(points: ArrayLike, p_h: ArrayLike, v_h: ArrayLike) -> NDArray[np.float64]:
    """g(p) of eq 4 for points of shape (..., 3) [m]; returns shape (...) in [−1, 1].

    At p = p_h (distance < :data:`COINCIDENT_DISTANCE`) g is 0/0; we define g = −1, the worst
    value, because the foot cannot take a swing from the very spot it must hit, so the hitting spot
    itself must never be chosen as retraction point. ``v_h`` is normalised first.
    """
    return _alignment(_points(points), np.array(as_vector3(p_h, "p_h")), np.array(_unit3(v_h)))


def g_hat(points: ArrayLike, p_h: ArrayLike, v_h: ArrayLike) -> NDArray[np.float64]:
    """ĝ(p) = (1 + g(p)) / 2 of eq 5, in [0, 1] (clipped against rounding); shape (...)."""
    return _g_hat(_points(points), np.array(as_vector3(p_h, "p_h")), np.array(_unit3(v_h)))


def f_delta(points: ArrayLike, p_h: ArrayLike, v_h: ArrayLike, delta: float = DEFAULT_DELTA) -> NDArray[np.float64]:
    """f_δ(p) = (1 − δ)‖p − p_h‖ + δ ĝ(p) of eq 6; (..., 3) → (...).

    ‖p − p_h‖ is in metres, ĝ in [0, 1]: δ = 1 − 10⁻³ makes 1 m of distance worth 10⁻³ of ĝ
    (see the module doc)."""
    weight = _check_delta(delta)
    return _f_delta(_points(points), np.array(as_vector3(p_h, "p_h")), np.array(_unit3(v_h)), weight)


def f_delta_at(point: ArrayLike, p_h: ArrayLike, v_h: ArrayLike, delta: float = DEFAULT_DELTA) -> float:
    """f_δ of one point [m] with scalar math: the number :func:`f_delta` gives for it, within
    rounding, at a tenth of the cost (the controller records f_δ(p_r) − f_δ(toe) every retraction tick)."""
    return _f_and_g_hat(as_vector3(point, "point"), as_vector3(p_h, "p_h"), _unit3(v_h), _check_delta(delta))[0]


# The checked functions above validate their arguments and call these; the per-tick hill-climb,
# which validates once, calls them directly (the checks cost more than the math on a few cells).

def _alignment(array: NDArray[np.float64], target: NDArray[np.float64],
               direction: NDArray[np.float64]) -> NDArray[np.float64]:
    """g of eq 4 for validated (..., 3) points, a (3,) p_h and a unit (3,) v_h."""
    offset = target - array
    distance = np.sqrt(np.einsum("...i,...i->...", offset, offset))
    cosine = np.full(distance.shape, -1.0)
    np.divide(offset @ direction, distance, out=cosine, where=distance >= COINCIDENT_DISTANCE)
    return clip(cosine, -1.0, 1.0)


def _distance(array: NDArray[np.float64], target: NDArray[np.float64]) -> NDArray[np.float64]:
    """‖p − p_h‖ [m] along the last axis (what ``np.linalg.norm(…, axis=-1)`` computes)."""
    difference = array - target
    return np.sqrt(np.add.reduce(difference * difference, axis=-1))  # type: ignore[no-any-return]


def _g_hat(array: NDArray[np.float64], target: NDArray[np.float64],
           direction: NDArray[np.float64]) -> NDArray[np.float64]:
    """ĝ of eq 5 for validated points, p_h and a unit v_h."""
    return clip(0.5 * (1.0 + _alignment(array, target, direction)), 0.0, 1.0)


def _f_delta(array: NDArray[np.float64], target: NDArray[np.float64], direction: NDArray[np.float64],
             weight: float, distance: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """f_δ of eq 6 for validated points, p_h, unit v_h and δ (``distance``: ‖p − p_h‖ if the caller has it)."""
    distance = _distance(array, target) if distance is None else distance
    return (1.0 - weight) * distance + weight * _g_hat(array, target, direction)  # type: ignore[no-any-return]


def f_delta_gradient(p: ArrayLike, p_h: ArrayLike, v_h: ArrayLike, delta: float = DEFAULT_DELTA) -> NDArray[np.float64]:
    """∇_p f_δ(p), shape (3,) (the linear term of a QP that pulls the foot towards p_r).

    With d = p_h − p, n = ‖d‖, u = d / n::

        ∂‖p − p_h‖/∂p = −u
        ∂g/∂p         = −(v_h − (v_h·u) u) / n
        ∂ĝ/∂p         = ∂g/∂p / 2
        ∇f_δ          = −(1 − δ) u + δ ∂ĝ/∂p

    At p = p_h (n < :data:`COINCIDENT_DISTANCE`) f_δ is not differentiable; zeros are returned
    (0 is a subgradient of the norm there, and g is held constant at −1).
    """
    weight = _check_delta(delta)
    point = np.array(as_vector3(p, "p"))
    offset = np.array(as_vector3(p_h, "p_h")) - point
    direction = np.array(_unit3(v_h))
    distance = float(np.linalg.norm(offset))
    if distance < COINCIDENT_DISTANCE:
        return np.zeros(3)
    unit = offset / distance
    d_alignment = -(direction - float(direction @ unit) * unit) / distance
    gradient: NDArray[np.float64] = -(1.0 - weight) * unit + weight * 0.5 * d_alignment
    return gradient


@dataclass(frozen=True, eq=False)
class RetractionResult:
    """Outcome of :func:`retraction_point`.

    Attributes:
        point: p_r, the chosen cell centre [m] (NaN when unreachable).
        index: its cell index (i, j, k); (−1, −1, −1) when unreachable.
        f_delta: f_δ(p_r); −inf when unreachable (the max over an empty set).
        g_hat: ĝ(p_r) ∈ [0, 1], the paper's kick-precision prediction; 0 (worst) when unreachable.
        reachable: False when no candidate cell exists.
        reason: why it is unreachable, None otherwise.
    """

    point: NDArray[np.float64]
    index: tuple[int, int, int]
    f_delta: float
    g_hat: float
    reachable: bool
    reason: str | None = None


def _f_and_g_hat(point: Vec3, target: Vec3, direction: Vec3, delta: float) -> tuple[float, float]:
    """Exact f_δ and ĝ of one point with scalar math (for the reported values and the p ≈ p_h cell)."""
    dx, dy, dz = target[0] - point[0], target[1] - point[1], target[2] - point[2]
    distance = math.sqrt(dx * dx + dy * dy + dz * dz)
    if distance < COINCIDENT_DISTANCE:
        cosine = -1.0
    else:
        cosine = min(1.0, max(-1.0, (dx * direction[0] + dy * direction[1] + dz * direction[2]) / distance))
    alignment_hat = min(1.0, max(0.0, 0.5 * (1.0 + cosine)))
    return (1.0 - delta) * distance + delta * alignment_hat, alignment_hat


def _unreachable(reason: str) -> RetractionResult:
    point = np.full(3, np.nan)
    point.flags.writeable = False
    return RetractionResult(point, (-1, -1, -1), -math.inf, 0.0, False, reason)


def retraction_point(
    grid: ReachableGrid,
    p_h: ArrayLike,
    v_h: ArrayLike,
    delta: float = DEFAULT_DELTA,
    planar_height: float | None = None,
    max_distance: float | None = None,
) -> RetractionResult:
    """p_r = argmax f_δ over the reachable cell centres of ``grid`` (eq 7); exact, no search heuristic.

    Args:
        grid: the kicking foot's reachable grid, in the same frame as p_h.
        p_h: the point to hit [m] (for the NAO grid: the foot target p_f, see module doc).
        v_h: hit direction (normalised here).
        delta: δ ∈ [0, 1].
        planar_height: if given [m], only the z-layer whose cell centres are nearest this height
            (clipped to the grid) is searched — the paper's 2-D case with foot height = ball radius.
        max_distance: only cells at most this far from p_h [m] are candidates (None: all, the
            paper's eq 7; the planner passes :data:`MAX_RETRACTION_DISTANCE`).

    Ties go to the first cell in C order. Never raises for an empty grid or layer (it runs in the
    control loop): the result then has ``reachable=False`` and a reason.

    Implementation: f_δ − δ/2 = ((1−δ) n² + (δ/2)(p_h − p)·v_h) / n with n² = ‖p‖² − 2 p·p_h + ‖p_h‖²,
    so both the numerator and n² are affine in the cached rows [x, y, z, ‖p‖², 1] and come out of one
    (2, 5) @ (5, N) product; then one sqrt, one divide and one argmax (about 10 numpy passes fewer than
    evaluating eq 6 directly). The expansion loses precision only for n → 0, i.e. for the cell
    containing p_h, which is scored exactly with scalar math instead.
    """
    weight = _check_delta(delta)
    target = as_vector3(p_h, "p_h")
    direction = _unit3(v_h)
    if planar_height is not None and not (
        isinstance(planar_height, (int, float, np.floating, np.integer)) and math.isfinite(planar_height)
    ):
        raise InvalidRequestError(f"planar_height must be a finite number [m] or None, got {planar_height!r}")

    nx, ny, nz = grid.shape
    layer: int | None = None
    if planar_height is None:
        features = grid.quadratic_features
        ids: NDArray[np.int64] | None = None
    else:
        layer = min(nz - 1, max(0, grid.rounded_index(0.0, 0.0, float(planar_height))[2]))
        layer_slice = grid.z_slices[layer]
        features, ids = layer_slice.features, layer_slice.ids
    if features.shape[1] == 0:
        if layer is None:
            return _unreachable("the reachable grid has no reachable cell")
        height = float(grid.origin[2] + layer * grid.resolution)
        return _unreachable(f"no reachable cell in the z-layer {layer} (z = {height:.4f} m) nearest {planar_height} m")

    hx, hy, hz = target
    vx, vy, vz = direction
    a, b = 1.0 - weight, 0.5 * weight
    hh = hx * hx + hy * hy + hz * hz
    hv = hx * vx + hy * vy + hz * vz
    coefficients = np.array(
        [
            [-2.0 * hx, -2.0 * hy, -2.0 * hz, 1.0, hh],
            [-2.0 * a * hx - b * vx, -2.0 * a * hy - b * vy, -2.0 * a * hz - b * vz, a, a * hh + b * hv],
        ]
    )
    rows = coefficients @ features

    # n² is exact enough everywhere except at the cell containing p_h: every other centre is at least
    # res/2 away, far above the expansion's rounding error. That one cell (if it is a candidate) is set
    # to its exact score with n² := 1, so the sqrt never sees a rounded-negative n² and no clamp is needed.
    ci, cj, ck = grid.rounded_index(hx, hy, hz)
    nearest = (min(nx - 1, max(0, ci)), min(ny - 1, max(0, cj)), min(nz - 1, max(0, ck)))
    nearest_id = int(grid.flat_index[nearest])
    if nearest_id >= 0 and (layer is None or nearest[2] == layer):
        position = nearest_id if ids is None else int(np.searchsorted(ids, nearest_id))
        exact, _ = _f_and_g_hat(_cell_center(grid, nearest), target, direction, weight)
        rows[0, position] = 1.0
        rows[1, position] = exact - b
    distance = np.sqrt(rows[0], out=rows[0])
    too_far = distance > max_distance if max_distance is not None else None
    score = np.divide(rows[1], distance, out=rows[1])
    if too_far is not None:
        if bool(np.all(too_far)):
            return _unreachable(f"no reachable cell within {max_distance:g} m of p_h")
        score[too_far] = -np.inf

    best = int(np.argmax(score))
    best_id = best if ids is None else int(ids[best])
    point = grid.reachable_points[best_id]
    index_array: Any = grid.reachable_indices[best_id]
    i, j, k = index_array.tolist()
    value, precision = _f_and_g_hat(tuple(point.tolist()), target, direction, weight)  # type: ignore[arg-type]
    return RetractionResult(point=point, index=(i, j, k), f_delta=value, g_hat=precision, reachable=True)


#: Half-width of the square of in-plane grid cells one hill-climb cycle looks at [cells]. With 1
#: (NaoTH's 8 neighbours) the climb stops on a local maximum of f_δ in 20 of 111 reachable
#: requests of the kick zone; with 4 in 3 (each an argmax cell ahead of the stance toe).
CLIMB_RADIUS_CELLS = 4


def climb_step(grid: ReachableGrid, toe: ArrayLike, p_h: ArrayLike, v_h: ArrayLike, delta: float = DEFAULT_DELTA,
               height: float | None = None, radius_cells: int = CLIMB_RADIUS_CELLS,
               max_distance: float | None = None) -> NDArray[np.float64] | None:
    """One cycle of the local retraction optimisation over the grid cells (the paper's per-cycle
    search, as NaoTH's hill-climb): from the reachable cell nearest the toe in the z-layer nearest
    ``height`` [m] (the toe's own height if None), the centre of the cell of highest f_δ among the
    reachable cells of that layer within ``radius_cells`` cells in x and y (itself included).

    Repeated every cycle as the toe moves, it ends on a local maximum of f_δ over the cell centres
    Ω of eq 7, which is p_r = :func:`retraction_point` (planar) except where p_r cannot be reached
    by improving steps (see :data:`CLIMB_RADIUS_CELLS`). f_δ's distance is in metres: with
    δ = 1 − 10⁻³ a step back along the kick line gains 10⁻⁵ per cell, which is enough for a
    comparison of cells (a gradient that small is not, see the module doc).
    Returns the target cell centre (3,) [m], or None when the layer has no reachable cell.
    """
    return HillClimb().step(grid, toe, p_h, v_h, delta, height, radius_cells, max_distance)


def layer_height(grid: ReachableGrid, p_f: ArrayLike) -> float:
    """The retraction's toe height [m]: p_f's z within the heights of the grid's cell centres."""
    return min(max(float(np.asarray(p_f)[2]), float(grid.bounds[2, 0])), float(grid.bounds[2, 1]))


class HillClimb:
    """:func:`climb_step` with a memory: f_δ of every reachable cell of the z-layer is computed once
    for one grid, p_h, v_h (the same objects: one plan), δ, layer and ``max_distance``, so each
    cycle of the hill-climb only reads the scores of its window (the toe moves from cycle to cycle,
    the plan stays)."""

    def __init__(self) -> None:
        #: What the scores were made for: the objects (grid, p_h, v_h), compared by identity, and
        #: the numbers (δ, layer, max_distance), by value.
        self._objects: tuple[object, ...] = ()
        self._numbers: tuple[float | None, ...] = ()

    def prepare(self, grid: ReachableGrid, p_h: ArrayLike, v_h: ArrayLike, delta: float, z: float,
                max_distance: float | None) -> None:
        """Make the scores for the layer nearest height ``z`` [m] now, unless they are made already
        (the controller calls it on the tick that makes a plan, a slow one anyway: the layer's f_δ
        costs ~40 µs, which landed on the retraction's first tick)."""
        layer = min(grid.shape[2] - 1, max(0, grid.rounded_index(0.0, 0.0, z)[2]))
        objects, numbers = (grid, p_h, v_h), (delta, layer, max_distance)
        if self._numbers == numbers and all(a is b for a, b in zip(self._objects, objects, strict=True)):
            return
        weight = _check_delta(delta)
        self.layer = layer
        self.centres = np.ascontiguousarray(grid.z_slices[self.layer].features[:3].T)  # the layer's cells, C order
        target = np.array(as_vector3(p_h, "p_h"))
        distance = _distance(self.centres, target)
        self.scores = _f_delta(self.centres, target, np.array(_unit3(v_h)), weight, distance)
        # A cell farther than max_distance is no candidate (the start cell stays a fallback).
        self.far = None if max_distance is None else distance > max_distance
        self._objects, self._numbers = objects, numbers

    def step(self, grid: ReachableGrid, toe: ArrayLike, p_h: ArrayLike, v_h: ArrayLike, delta: float = DEFAULT_DELTA,
             height: float | None = None, radius_cells: int = CLIMB_RADIUS_CELLS,
             max_distance: float | None = None) -> NDArray[np.float64] | None:
        """:func:`climb_step`."""
        point = as_vector3(toe, "toe")
        self.prepare(grid, p_h, v_h, delta, float(point[2] if height is None else height), max_distance)
        if len(self.centres) == 0:
            return None
        near, start = _climb_window(grid, self.layer, float(point[0]), float(point[1]), radius_cells)
        scores = self.scores[near]
        if self.far is not None:
            scores = np.where(self.far[near] & (near != start), -np.inf, scores)
        best = int(np.argmax(scores))
        # Stay on the start cell unless a neighbour is strictly better (no drift between equal cells).
        own = int(np.flatnonzero(near == start)[0])
        chosen = near[best] if float(scores[best]) > float(scores[own]) + 1e-12 else start
        return np.asarray(self.centres[chosen], dtype=float)


def _climb_window(grid: ReachableGrid, layer: int, x: float, y: float,
                  radius_cells: int) -> tuple[NDArray[np.intp], int]:
    """(positions in ``grid.z_slices[layer]`` of its reachable cells within ``radius_cells`` cells in
    x and y of the start cell, in C order; the start cell's position): the start is the layer's
    reachable cell nearest (x, y) [m].

    Where the toe's own cell of the layer is reachable it is that nearest cell (every other centre
    is at least as far in x or y), and the window is read from ``grid.flat_index``: 81 cells instead
    of every cell of the layer (~130 µs a tick in retraction otherwise). Elsewhere the whole layer
    is searched."""
    ids = grid.z_slices[layer].ids
    i, j, _ = grid.rounded_index(x, y, 0.0)
    nx, ny, _ = grid.shape
    own = int(grid.flat_index[i, j, layer]) if 0 <= i < nx and 0 <= j < ny else -1
    if own >= 0:
        window = grid.flat_index[max(0, i - radius_cells): i + radius_cells + 1,
                                 max(0, j - radius_cells): j + radius_cells + 1, layer]
        return np.searchsorted(ids, window[window >= 0]), int(np.searchsorted(ids, own))
    features = grid.z_slices[layer].features
    cx, cy = features[0], features[1]
    dx, dy = cx - x, cy - y
    start = int(np.argmin(dx * dx + dy * dy))
    # Within radius_cells cells in x and y (the half-cell margin absorbs the centres' rounding).
    reach = (radius_cells + 0.5) * grid.resolution
    return np.flatnonzero((np.abs(cx - cx[start]) <= reach) & (np.abs(cy - cy[start]) <= reach)), start


def _cell_center(grid: ReachableGrid, index: tuple[int, int, int]) -> Vec3:
    ox, oy, oz = grid.origin.tolist()
    res = grid.resolution
    return ox + res * index[0], oy + res * index[1], oz + res * index[2]
