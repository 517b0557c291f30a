"""Execution path of the kick: the shortest path through the reachable grid (paper §IV.B).

The foot moves from the retraction point to the hitting spot along the shortest path between
reachable cells, which keeps it out of the ground and out of unreachable space. The graph is the
26-neighbourhood of reachable cells with Euclidean edge weights res, res·√2, res·√3 [m]; it is built
once per grid (:attr:`wbc_kick.reach.grid.ReachableGrid.graph`) and solved with Dijkstra.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse.csgraph import dijkstra

from wbc_kick.arrays import as_vector3
from wbc_kick.errors import InvalidRequestError
from wbc_kick.reach.grid import ReachableGrid

# First-try Dijkstra radius as a multiple of the straight-line distance; 26-neighbour paths in free
# space are at most ~1.08× longer than straight, so 1.5× leaves room for moderate detours.
_DETOUR_FACTOR = 1.5


@dataclass(frozen=True, eq=False)
class ExecutionPath:
    """A foot path through the reachable grid.

    Attributes:
        reachable: False if there is no path (then ``waypoints`` is empty).
        waypoints: (K, 3) cell centres [m], start cell first, goal cell last.
        length_m: graph length Σ‖w_{k+1} − w_k‖ between the snapped start and goal cells [m];
            inf when unreachable. The snapping offsets are not included.
        reason: why there is no path ("start outside reachable space", "goal outside reachable
            space", "no path"), None otherwise.
        indices: (K, 3) cell indices of the waypoints.
    """

    reachable: bool
    waypoints: NDArray[np.float64]
    length_m: float
    reason: str | None = None
    indices: NDArray[np.int64] | None = None


def no_path(reason: str) -> ExecutionPath:
    waypoints = np.empty((0, 3))
    indices = np.empty((0, 3), dtype=np.int64)
    waypoints.flags.writeable = False
    indices.flags.writeable = False
    return ExecutionPath(reachable=False, waypoints=waypoints, length_m=math.inf, reason=reason, indices=indices)


def shortest_path(
    grid: ReachableGrid, start: ArrayLike, goal: ArrayLike, snap_distance: float | None = None
) -> ExecutionPath:
    """Shortest path from ``start`` to ``goal`` [m] through the reachable cells of ``grid``.

    Both ends snap to the nearest reachable cell centre within ``snap_distance`` [m] (default one
    cell diagonal, res·√3). Never raises for unreachable ends or disconnected cells (it runs in the
    control loop) — the result says why instead — but NaN/inf inputs raise InvalidRequestError.
    """
    start_point = as_vector3(start, "start")
    goal_point = as_vector3(goal, "goal")
    if snap_distance is None:
        snap = grid.resolution * math.sqrt(3.0)
    elif (
        isinstance(snap_distance, (int, float, np.floating, np.integer))
        and math.isfinite(snap_distance)
        and (snap_distance >= 0.0)
    ):
        snap = float(snap_distance)
    else:
        raise InvalidRequestError(f"snap_distance must be a finite number >= 0 m or None, got {snap_distance!r}")

    start_cell = grid.nearest_reachable(start_point, snap)
    if start_cell is None:
        return no_path("start outside reachable space")
    goal_cell = grid.nearest_reachable(goal_point, snap)
    if goal_cell is None:
        return no_path("goal outside reachable space")
    source = int(grid.flat_index[start_cell])
    target = int(grid.flat_index[goal_cell])

    if grid.component_labels[source] != grid.component_labels[target]:
        return no_path("no path")
    # Dijkstra settles cells in order of distance, so with a limit it is still exact for every cell
    # within it; a limit a little above the straight-line distance cuts the search to a ball around the
    # start (about 6× faster for a 10 cm kick on a 10k-cell grid). Detours longer than that rerun unlimited.
    straight = math.dist(grid.reachable_points[source].tolist(), grid.reachable_points[target].tolist())
    limit = _DETOUR_FACTOR * straight + 2.0 * grid.resolution * math.sqrt(3.0)
    distances, predecessors = dijkstra(grid.graph, directed=True, indices=source, return_predecessors=True, limit=limit)
    if not math.isfinite(distances[target]):
        distances, predecessors = dijkstra(grid.graph, directed=True, indices=source, return_predecessors=True)
    length = float(distances[target])
    if not math.isfinite(length):  # cannot happen for one component; kept so a bad graph never loops below
        return no_path("no path")
    chain = [target]
    while chain[-1] != source:  # walks the path (K cells), not the grid
        chain.append(int(predecessors[chain[-1]]))
    ids = np.array(chain[::-1], dtype=np.int64)
    waypoints = grid.reachable_points[ids]
    indices = grid.reachable_indices[ids]
    waypoints.flags.writeable = False
    indices.flags.writeable = False
    return ExecutionPath(reachable=True, waypoints=waypoints, length_m=length, reason=None, indices=indices)


def line_in_grid(grid: ReachableGrid, a: NDArray[np.float64], b: NDArray[np.float64], passable: bool = False) -> bool:
    """Whether the straight segment a → b [m] stays in reachable cells (sampled at res/4); with
    ``passable``, in :attr:`~wbc_kick.reach.grid.ReachableGrid.passable` cells."""
    length = float(np.linalg.norm(b - a))
    samples = max(2, math.ceil(4 * length / grid.resolution) + 1)
    points = a + np.linspace(0.0, 1.0, samples)[:, None] * (b - a)
    # Every sample's cell as ReachableGrid.index_of finds it (the same IEEE operations), vectorised:
    # point by point a 17 cm segment took ~100 µs, this ~23 µs, and pull_string tests dozens.
    index = np.floor((points - grid.origin) / grid.resolution + 0.5)
    if not (np.all(index >= 0.0) and np.all(index < np.array(grid.shape, dtype=float))):
        return False
    cells = grid.passable if passable else grid.occupancy
    i, j, k = index.astype(np.intp).T
    return bool(cells[i, j, k].all())


def pull_string(grid: ReachableGrid, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Shorten a polyline through the grid by straight shortcuts that stay in passable cells.

    A 26-neighbour grid path only moves in 26 directions; the kick's direction is set by the
    final approach, so the path is pulled taut (greedy line of sight from each kept point). The line
    of sight may cross the cells stage 1 reached and stage 2 did not verify
    (:attr:`~wbc_kick.reach.grid.ReachableGrid.passable`), as the QP's reachable-space rows let the
    toe do: through verified cells only, a single unverified cell on the straight line bent the
    route through cell centres up to 13 mm beside it, and the servos' lag turned that zigzag into
    a toe about 5 mm off the hit line at contact (the default kick with the camera: 2.6° off).
    """
    points = np.asarray(points, dtype=float)
    if len(points) <= 2:
        return points
    kept = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1 and not line_in_grid(grid, points[i], points[j], passable=True):
            j -= 1
        kept.append(points[j])
        i = j
    return np.array(kept)
