"""Shortest execution path through the reachable grid (paper §IV.B)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.sparse.csgraph import dijkstra

from wbc_kick.errors import InvalidRequestError
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_path import ExecutionPath, line_in_grid, pull_string, shortest_path

RES = 0.01


def make_grid(occupancy: np.ndarray, origin: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> ReachableGrid:
    return ReachableGrid(
        occupancy=np.asarray(occupancy, dtype=bool),
        origin=np.array(origin),
        resolution=RES,
        stage="kinematic",
        foot="left",
        model_hash="test",
        generator_version="test",
    )


def wall_grid() -> ReachableGrid:
    """A 12×10×3 box with a wall at i = 6 that leaves a gap only at j = 9."""
    occupancy = np.ones((12, 10, 3), dtype=bool)
    occupancy[6, :9, :] = False
    return make_grid(occupancy, origin=(-0.05, -0.05, 0.0))


def indices_of(path: ExecutionPath) -> np.ndarray:
    assert path.indices is not None
    return path.indices


def assert_valid_path(grid: ReachableGrid, path: ExecutionPath) -> None:
    assert path.reachable and path.reason is None
    assert path.indices is not None
    assert path.waypoints.shape == (path.indices.shape[0], 3)
    assert all(grid.occupancy[tuple(index)] for index in path.indices)
    assert all(grid.contains(point) for point in path.waypoints)
    steps = np.diff(path.indices, axis=0)
    assert np.all(np.abs(steps) <= 1) and np.all(np.any(steps != 0, axis=1))  # 26-neighbour moves
    segments = np.linalg.norm(np.diff(path.waypoints, axis=0), axis=1).sum()
    assert path.length_m == pytest.approx(segments, abs=1e-12)


def test_path_goes_around_the_wall() -> None:
    grid = wall_grid()
    start, goal = grid.cell_center((2, 2, 1)), grid.cell_center((10, 2, 1))
    path = shortest_path(grid, start, goal)
    assert_valid_path(grid, path)
    np.testing.assert_allclose(path.waypoints[0], start)
    np.testing.assert_allclose(path.waypoints[-1], goal)
    assert path.length_m >= np.linalg.norm(goal - start)
    assert path.length_m > 0.1  # the detour through the gap at j = 9
    indices = indices_of(path)
    assert np.any(indices[:, 0] == 6) and np.all(indices[indices[:, 0] == 6][:, 1] == 9)
    distances = dijkstra(grid.graph, directed=True, indices=int(grid.flat_index[2, 2, 1]))
    assert path.length_m == distances[int(grid.flat_index[10, 2, 1])]


def test_straight_line_in_free_space() -> None:
    grid = make_grid(np.ones((8, 8, 8), dtype=bool))
    path = shortest_path(grid, grid.cell_center((0, 0, 0)), grid.cell_center((7, 7, 7)))
    assert_valid_path(grid, path)
    assert path.length_m == pytest.approx(7 * RES * math.sqrt(3))
    assert len(path.waypoints) == 8


def test_endpoints_snap_to_nearest_reachable_cell() -> None:
    grid = wall_grid()
    start = grid.cell_center((2, 2, 1)) + np.array([0.003, -0.004, 0.002])
    goal = grid.cell_center((11, 0, 0)) + np.array([0.012, -0.006, -0.004])  # just outside the box
    path = shortest_path(grid, start, goal)
    assert_valid_path(grid, path)
    assert tuple(indices_of(path)[0]) == (2, 2, 1)
    assert tuple(indices_of(path)[-1]) == (11, 0, 0)


def test_start_equals_goal() -> None:
    grid = wall_grid()
    point = grid.cell_center((3, 3, 0))
    path = shortest_path(grid, point, point)
    assert path.reachable and path.length_m == 0.0 and path.waypoints.shape == (1, 3)


def test_unreachable_start_and_goal_are_results_not_errors() -> None:
    grid = wall_grid()
    inside = grid.cell_center((2, 2, 1))
    far = np.array([1.0, 1.0, 1.0])
    for start, goal, reason in [
        (far, inside, "start outside reachable space"),
        (inside, far, "goal outside reachable space"),
        (grid.cell_center((6, 2, 1)), inside, "start outside reachable space"),  # inside the wall, 1 cell deep
    ]:
        path = shortest_path(grid, start, goal, snap_distance=0.5 * RES)
        assert not path.reachable
        assert path.reason == reason
        assert path.waypoints.shape == (0, 3) and path.length_m == math.inf


def test_disconnected_components_give_no_path() -> None:
    occupancy = np.ones((9, 4, 2), dtype=bool)
    occupancy[4, :, :] = False
    grid = make_grid(occupancy)
    path = shortest_path(grid, grid.cell_center((0, 0, 0)), grid.cell_center((8, 0, 0)))
    assert not path.reachable and path.reason == "no path" and path.length_m == math.inf


def test_empty_grid_gives_start_outside() -> None:
    grid = make_grid(np.zeros((3, 3, 3), dtype=bool))
    assert shortest_path(grid, [0.0, 0.0, 0.0], [0.01, 0.0, 0.0]).reason == "start outside reachable space"


def test_invalid_inputs_raise() -> None:
    grid = wall_grid()
    with pytest.raises(InvalidRequestError, match=r"start must be finite"):
        shortest_path(grid, [math.nan, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(InvalidRequestError, match=r"goal must be finite"):
        shortest_path(grid, [0.0, 0.0, 0.0], [0.0, math.inf, 0.0])
    with pytest.raises(InvalidRequestError, match=r"snap_distance must be a finite number >= 0 m"):
        shortest_path(grid, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], snap_distance=-1.0)


def test_graph_is_cached_and_matches_brute_force() -> None:
    rng = np.random.default_rng(3)
    grid = make_grid(rng.random((5, 4, 3)) < 0.6)
    assert grid.graph is grid.graph
    expected = np.zeros((grid.reachable_count, grid.reachable_count))
    for a, b in itertools.product(range(grid.reachable_count), repeat=2):
        step = grid.reachable_indices[b] - grid.reachable_indices[a]
        if a != b and np.all(np.abs(step) <= 1):
            expected[a, b] = RES * math.sqrt(float(step @ step))
    np.testing.assert_allclose(grid.graph.toarray(), expected, rtol=1e-15)


@settings(max_examples=150, deadline=None)
@given(occupancy=arrays(np.bool_, st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 3))), data=st.data())
def test_random_paths_are_valid(occupancy: np.ndarray, data: st.DataObject) -> None:
    grid = make_grid(occupancy)
    if grid.reachable_count == 0:
        return
    a = data.draw(st.integers(0, grid.reachable_count - 1))
    b = data.draw(st.integers(0, grid.reachable_count - 1))
    start, goal = grid.reachable_points[a], grid.reachable_points[b]
    path = shortest_path(grid, start, goal)
    reference = dijkstra(grid.graph, directed=False, indices=a)[b]
    if not math.isfinite(reference):
        assert not path.reachable and path.reason == "no path"
        return
    assert_valid_path(grid, path)
    np.testing.assert_allclose(path.waypoints[0], start)
    np.testing.assert_allclose(path.waypoints[-1], goal)
    assert path.length_m >= np.linalg.norm(goal - start) - 1e-12
    assert path.length_m == pytest.approx(reference, abs=1e-12)


def test_the_route_is_pulled_straight_through_unverified_cells_not_through_holes() -> None:
    """``pull_string`` shortcuts through a cell stage 1 reached and stage 2 did not verify (it has a
    posture: the QP's reachable-space rows let the toe pass it), so a straight line broken only by
    such a cell stays straight; a cell no stage reached still bends the route around it."""
    occupancy = np.ones((12, 5, 3), dtype=bool)
    occupancy[6, 2, 1] = False  # one cell on the line from (1, 2, 1) to (10, 2, 1)
    start, goal = np.array([0.01, 0.02, 0.01]), np.array([0.10, 0.02, 0.01])
    hole = make_grid(occupancy)
    unverified = ReachableGrid(occupancy=occupancy, origin=np.zeros(3), resolution=RES, stage="physical", foot="left",
                               model_hash="test", generator_version="test",
                               postures=np.zeros((12, 5, 3, 25), dtype=np.float32))  # stage 1 reached every cell
    assert not line_in_grid(unverified, start, goal) and line_in_grid(unverified, start, goal, passable=True)
    for grid, straight in ((unverified, True), (hole, False)):
        path = shortest_path(grid, start, goal)
        route = pull_string(grid, np.array([start, *path.waypoints[1:-1], goal]))
        off_line = np.abs(route[:, 1] - 0.02).max() + np.abs(route[:, 2] - 0.01).max()
        assert (len(route) == 2 and off_line == 0.0) if straight else off_line >= RES - 1e-12


def _line_by_cells(grid: ReachableGrid, a: np.ndarray, b: np.ndarray, passable: bool) -> bool:
    """``line_in_grid`` by its definition: each sample's cell by ``ReachableGrid.index_of``."""
    samples = max(2, math.ceil(4 * float(np.linalg.norm(b - a)) / grid.resolution) + 1)
    cells = grid.passable if passable else grid.occupancy
    return all(index is not None and bool(cells[index])
               for index in map(grid.index_of, a + np.linspace(0.0, 1.0, samples)[:, None] * (b - a)))


def test_the_vectorised_line_test_finds_each_samples_cell_as_index_of_does() -> None:
    """Segments inside, across and out of a grid with holes and unverified cells, ends on cell faces
    included (where rounding decides the cell): the vectorised test agrees with the definition."""
    rng = np.random.default_rng(11)
    occupancy = rng.random((9, 8, 4)) > 0.15
    grid = ReachableGrid(occupancy=occupancy, origin=np.array([-0.02, -0.03, 0.0]), resolution=RES, stage="physical",
                         foot="left", model_hash="test", generator_version="test",
                         postures=np.where(rng.random((9, 8, 4, 1)) > 0.5, 0.0, np.nan) * np.ones(25, np.float32))
    low, high = grid.bounds[:, 0] - 0.015, grid.bounds[:, 1] + 0.015
    outcomes = set()
    for trial in range(600):
        a, b = rng.uniform(low, high), rng.uniform(low, high)
        if trial % 3 == 0:  # short segments from cell faces
            a = grid.origin + RES * (rng.integers(0, 8, 3) + 0.5)
            b = a + rng.normal(scale=0.01, size=3)
        for passable in (False, True):
            expected = _line_by_cells(grid, a, b, passable)
            assert line_in_grid(grid, a, b, passable) is expected
            outcomes.add(expected)
    assert outcomes == {False, True}


def test_a_straight_route_skips_the_search_and_equals_the_pulled_grid_path() -> None:
    """``grid_route`` takes the straight line without Dijkstra where the line is passable: the
    route equals the pulled shortest path's; round the wall it still searches and bends."""
    from unittest import mock

    from wbc_kick.control import execution

    grid = wall_grid()
    tail = np.array([[0.06, 0.0, 0.01]])
    for start, goal, straight in (((-0.04, -0.04, 0.01), (0.0, 0.03, 0.01), True),
                                  ((-0.04, -0.04, 0.01), (0.05, -0.04, 0.01), False)):
        start, goal = np.array(start), np.array(goal)
        path = shortest_path(grid, start, goal)
        pulled = pull_string(grid, np.array([start, *path.waypoints[1:-1], goal]))
        with mock.patch.object(execution, "shortest_path", wraps=shortest_path) as search:
            route = execution.grid_route(grid, start, goal, tail, clearance=-1.0)
        assert search.called is not straight
        assert (len(pulled) == 2) is straight
        expected = np.vstack([pulled, tail])
        expected[:, 2] = np.maximum(expected[:, 2], execution.TOE_ABOVE_SOLE - 1.0)
        np.testing.assert_array_equal(route, expected)
