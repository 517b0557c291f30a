"""The retraction-point solver of eqs 4–7 on small synthetic grids."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from wbc_kick.errors import InvalidRequestError
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.retraction import (
    DEFAULT_DELTA,
    alignment,
    f_delta,
    f_delta_at,
    f_delta_gradient,
    g_hat,
    retraction_point,
)


def make_grid(
    occupancy: np.ndarray, origin: tuple[float, float, float] = (0.0, 0.0, 0.0), res: float = 0.01
) -> ReachableGrid:
    return ReachableGrid(
        occupancy=np.asarray(occupancy, dtype=bool),
        origin=np.array(origin),
        resolution=res,
        stage="kinematic",
        foot="left",
        model_hash="test",
        generator_version="test",
    )


coordinate = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vector3 = st.tuples(coordinate, coordinate, coordinate)
direction3 = vector3.filter(lambda v: math.sqrt(sum(c * c for c in v)) > 1e-3)


def brute_force_f(point: np.ndarray, p_h: np.ndarray, v_h: np.ndarray, delta: float) -> float:
    """Eq 6 evaluated the slow, obvious way."""
    v = v_h / math.sqrt(sum(c * c for c in v_h))
    d = [p_h[i] - point[i] for i in range(3)]
    n = math.sqrt(sum(c * c for c in d))
    g = -1.0 if n < 1e-12 else sum(d[i] * v[i] for i in range(3)) / n
    return (1 - delta) * n + delta * (1 + g) / 2


# ------------------------------------------------------------------ g, ĝ, f_δ


@settings(max_examples=300, deadline=None)
@given(points=st.lists(vector3, min_size=1, max_size=20), p_h=vector3, v_h=direction3)
def test_g_hat_is_in_unit_interval(
    points: list[tuple[float, float, float]], p_h: tuple[float, ...], v_h: tuple[float, ...]
) -> None:
    values = g_hat(np.array([*points, p_h]), p_h, v_h)  # include the coincident point
    assert values.shape == (len(points) + 1,)
    assert np.all(values >= 0.0) and np.all(values <= 1.0)


@settings(max_examples=200, deadline=None)
@given(p_h=vector3, v_h=direction3, scale=st.floats(1e-3, 10.0))
def test_g_hat_is_one_behind_the_target(p_h: tuple[float, ...], v_h: tuple[float, ...], scale: float) -> None:
    unit = np.array(v_h) / np.linalg.norm(v_h)
    point = np.array(p_h) - scale * unit  # p_h − p = λ v_h, λ > 0
    assert float(g_hat(point, p_h, v_h)) == pytest.approx(1.0, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(p_h=vector3, v_h=direction3, scale=st.floats(1e-2, 1.0), angle=st.floats(1e-3, math.pi))
def test_g_hat_is_below_one_off_the_line(
    p_h: tuple[float, ...], v_h: tuple[float, ...], scale: float, angle: float
) -> None:
    unit = np.array(v_h) / np.linalg.norm(v_h)
    normal = np.cross(unit, [1.0, 0.0, 0.0])
    if np.linalg.norm(normal) < 0.1:
        normal = np.cross(unit, [0.0, 1.0, 0.0])
    normal /= np.linalg.norm(normal)
    # p_h − p makes the angle `angle` with v_h, so ĝ = (1 + cos angle)/2 < 1.
    point = np.array(p_h) - scale * (math.cos(angle) * unit + math.sin(angle) * normal)
    value = float(g_hat(point, p_h, v_h))
    assert value < 1.0
    assert value == pytest.approx((1 + math.cos(angle)) / 2, abs=1e-9)


def test_g_hat_exactly_one_on_axis() -> None:
    assert float(g_hat([-0.3, 0.1, 0.02], [0.2, 0.1, 0.02], [1.0, 0.0, 0.0])) == 1.0
    assert float(g_hat([0.5, 0.1, 0.02], [0.2, 0.1, 0.02], [1.0, 0.0, 0.0])) == 0.0  # in front: λ < 0


def test_alignment_is_worst_at_the_hitting_spot() -> None:
    p_h = [0.1, 0.2, 0.03]
    assert float(alignment(p_h, p_h, [1.0, 0.0, 0.0])) == -1.0
    assert float(g_hat(p_h, p_h, [1.0, 0.0, 0.0])) == 0.0
    assert float(f_delta(p_h, p_h, [1.0, 0.0, 0.0], 0.5)) == 0.0


def test_f_delta_matches_eq_6() -> None:
    points = np.array([[0.0, 0.0, 0.0], [0.1, 0.1, 0.0], [0.3, -0.2, 0.1]])
    p_h, v_h, delta = np.array([0.2, 0.0, 0.05]), np.array([0.6, 0.8, 0.0]), 0.3
    expected = [brute_force_f(p, p_h, v_h, delta) for p in points]
    np.testing.assert_allclose(f_delta(points, p_h, v_h, delta), expected, rtol=1e-14)


def test_scalar_f_delta_of_one_point_matches_the_array_form() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        point, p_h = rng.uniform(-0.3, 0.3, 3), rng.uniform(-0.3, 0.3, 3)
        v_h, delta = rng.normal(size=3), float(rng.uniform(0.0, 1.0))
        assert f_delta_at(point, p_h, v_h, delta) == pytest.approx(float(f_delta(point, p_h, v_h, delta)), abs=1e-15)
    p_h = np.array([0.1, 0.0, 0.05])
    assert f_delta_at(p_h, p_h, [1.0, 0.0, 0.0], 0.5) == 0.0  # the hitting spot itself: ĝ = 0 (g = −1)
    with pytest.raises(InvalidRequestError):
        f_delta_at([0.0, np.nan, 0.0], p_h, [1.0, 0.0, 0.0])


def test_v_h_is_normalised() -> None:
    point, p_h = [0.0, 0.0, 0.0], [0.1, 0.1, 0.0]
    assert float(g_hat(point, p_h, [10.0, 0.0, 0.0])) == pytest.approx(float(g_hat(point, p_h, [1.0, 0.0, 0.0])))


@pytest.mark.parametrize("delta", [-0.1, 1.5, math.nan])
def test_bad_delta_is_rejected(delta: float) -> None:
    with pytest.raises(InvalidRequestError, match=r"delta must be a number in \[0, 1\]"):
        f_delta([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [1.0, 0.0, 0.0], delta)


def test_bad_inputs_are_rejected() -> None:
    with pytest.raises(InvalidRequestError, match=r"v_h must be a non-zero vector"):
        alignment([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(InvalidRequestError, match=r"p_h must be finite"):
        alignment([0.0, 0.0, 0.0], [math.nan, 0.0, 0.0], [1.0, 0.0, 0.0])
    with pytest.raises(InvalidRequestError, match=r"points must have shape \(3,\) or \(N, 3\)"):
        g_hat([[0.0, 0.0]], [0.1, 0.0, 0.0], [1.0, 0.0, 0.0])
    with pytest.raises(InvalidRequestError, match=r"points must be finite"):
        g_hat([[0.0, math.inf, 0.0]], [0.1, 0.0, 0.0], [1.0, 0.0, 0.0])


# ------------------------------------------------------------------ gradient


@settings(max_examples=200, deadline=None)
@given(
    p_h=vector3,
    v_h=direction3,
    offset=vector3.filter(lambda v: math.sqrt(sum(c * c for c in v)) > 0.05),
    delta=st.floats(0.0, 1.0),
)
def test_gradient_matches_central_differences(
    p_h: tuple[float, ...], v_h: tuple[float, ...], offset: tuple[float, ...], delta: float
) -> None:
    # h = 1e-6: truncation error ~ h²·|f'''| ≤ 1e-12 / n³ (n ≥ 0.05), rounding ~ 1e-16 / h; atol 1e-6.
    point = np.array(p_h) + np.array(offset)
    h = 1e-6
    numeric = np.array(
        [
            (float(f_delta(point + h * e, p_h, v_h, delta)) - float(f_delta(point - h * e, p_h, v_h, delta))) / (2 * h)
            for e in np.eye(3)
        ]
    )
    np.testing.assert_allclose(f_delta_gradient(point, p_h, v_h, delta), numeric, atol=1e-6)


def test_gradient_at_the_hitting_spot_is_zero() -> None:
    np.testing.assert_array_equal(f_delta_gradient([0.1, 0.0, 0.0], [0.1, 0.0, 0.0], [1.0, 0.0, 0.0]), np.zeros(3))


# ------------------------------------------------------------------ argmax over the grid


def test_delta_zero_selects_the_farthest_cell() -> None:
    rng = np.random.default_rng(1)
    grid = make_grid(rng.random((8, 7, 5)) < 0.4, origin=(-0.03, -0.03, 0.0))
    p_h, v_h = np.array([0.01, 0.0, 0.02]), np.array([1.0, 0.0, 0.0])
    result = retraction_point(grid, p_h, v_h, delta=0.0)
    distances = np.linalg.norm(grid.reachable_points - p_h, axis=1)
    assert result.reachable and result.reason is None
    assert np.linalg.norm(result.point - p_h) == pytest.approx(distances.max(), abs=1e-12)


def test_delta_one_selects_the_best_aligned_cell() -> None:
    occupancy = np.ones((10, 9, 3), dtype=bool)
    grid = make_grid(occupancy, origin=(0.0, -0.04, 0.0))
    p_h, v_h = np.array([0.09, 0.0, 0.01]), np.array([1.0, 0.0, 0.0])
    exact = retraction_point(grid, p_h, v_h, delta=1.0)
    assert exact.g_hat == 1.0  # some cell lies straight behind p_h
    # With the paper's δ the farthest of the perfectly aligned cells wins.
    paper = retraction_point(grid, p_h, v_h, delta=DEFAULT_DELTA)
    np.testing.assert_allclose(paper.point, [0.0, 0.0, 0.01], atol=1e-15)
    assert paper.index == (0, 4, 1)
    assert paper.g_hat == 1.0
    assert paper.f_delta == pytest.approx(1e-3 * 0.09 + DEFAULT_DELTA)


def test_result_is_consistent() -> None:
    rng = np.random.default_rng(2)
    grid = make_grid(rng.random((6, 6, 4)) < 0.5, origin=(0.1, -0.2, 0.0), res=0.02)
    p_h, v_h = np.array([0.2, -0.1, 0.03]), np.array([0.3, 1.0, 0.0])
    result = retraction_point(grid, p_h, v_h)
    np.testing.assert_allclose(grid.cell_center(result.index), result.point)
    assert grid.occupancy[result.index]
    assert result.f_delta == pytest.approx(float(f_delta(result.point, p_h, v_h)), abs=1e-14)
    assert result.g_hat == pytest.approx(float(g_hat(result.point, p_h, v_h)), abs=1e-14)


@st.composite
def small_problems(draw: st.DrawFn) -> tuple[ReachableGrid, np.ndarray, np.ndarray, float]:
    shape = draw(st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 4)))
    occupancy = draw(arrays(np.bool_, shape))
    res = draw(st.sampled_from([0.005, 0.01, 0.013, 0.02]))
    origin = draw(st.tuples(*[st.floats(-0.1, 0.1)] * 3))
    grid = make_grid(occupancy, origin=origin, res=res)
    # p_h sometimes exactly on a cell centre, to exercise the coincident cell.
    if draw(st.booleans()):
        index = [draw(st.integers(0, n - 1)) for n in shape]
        p_h = np.array(origin) + res * np.array(index, dtype=float)
    else:
        p_h = np.array(draw(st.tuples(*[st.floats(-0.2, 0.2)] * 3)))
    v_h = np.array(draw(direction3))
    delta = draw(st.sampled_from([0.0, 0.5, DEFAULT_DELTA, 1.0]) | st.floats(0.0, 1.0))
    return grid, p_h, v_h, delta


@settings(max_examples=400, deadline=None)
@given(problem=small_problems())
def test_argmax_equals_brute_force(problem: tuple[ReachableGrid, np.ndarray, np.ndarray, float]) -> None:
    grid, p_h, v_h, delta = problem
    result = retraction_point(grid, p_h, v_h, delta)
    values = {}
    for index in itertools.product(*[range(n) for n in grid.shape]):  # C order
        if grid.occupancy[index]:
            values[index] = brute_force_f(grid.cell_center(np.array(index)), p_h, v_h, delta)
    if not values:
        assert not result.reachable
        return
    assert result.reachable
    best_index = max(values, key=values.__getitem__)  # first maximum in C order
    best_value = values[best_index]
    # Exact up to float rounding (the fast kernel expands ‖p − p_h‖²): only a near-tie may differ.
    assert values[result.index] >= best_value - 1e-12
    runner_up = max((v for i, v in values.items() if i != best_index), default=-math.inf)
    if runner_up < best_value - 1e-9:
        assert result.index == best_index


def test_ties_break_by_first_c_index() -> None:
    occupancy = np.zeros((1, 3, 1), dtype=bool)
    occupancy[0, 0, 0] = occupancy[0, 2, 0] = True  # y = −0.01 and y = +0.01: mirror images
    grid = make_grid(occupancy, origin=(0.0, -0.01, 0.0))
    result = retraction_point(grid, [0.05, 0.0, 0.0], [1.0, 0.0, 0.0])
    assert result.index == (0, 0, 0)


def test_hitting_spot_cell_is_never_chosen_when_others_exist() -> None:
    grid = make_grid(np.ones((5, 5, 1), dtype=bool))
    p_h = grid.cell_center((2, 2, 0))
    for delta in (0.0, 0.5, 1.0):
        result = retraction_point(grid, p_h, [1.0, 0.0, 0.0], delta)
        assert result.index != (2, 2, 0)
    only = np.zeros((5, 5, 1), dtype=bool)
    only[2, 2, 0] = True
    lone = retraction_point(make_grid(only), p_h, [1.0, 0.0, 0.0], 1.0)
    assert lone.index == (2, 2, 0) and lone.g_hat == 0.0 and lone.f_delta == 0.0


def test_planar_height_restricts_to_the_nearest_layer() -> None:
    occupancy = np.ones((6, 5, 4), dtype=bool)
    grid = make_grid(occupancy, origin=(0.0, -0.02, 0.0), res=0.02)
    p_h, v_h = np.array([0.1, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    unrestricted = retraction_point(grid, p_h, v_h, delta=0.0)
    assert unrestricted.index[2] == 3  # the farthest cell is in the top layer
    planar = retraction_point(grid, p_h, v_h, delta=0.0, planar_height=0.021)
    assert planar.index[2] == 1 and planar.point[2] == pytest.approx(0.02)
    layer_points = grid.reachable_points[grid.reachable_indices[:, 2] == 1]
    best = np.linalg.norm(layer_points - p_h, axis=1).max()
    assert np.linalg.norm(planar.point - p_h) == pytest.approx(best)
    # Far outside the grid the nearest layer is the boundary layer.
    assert retraction_point(grid, p_h, v_h, planar_height=5.0).index[2] == 3
    assert retraction_point(grid, p_h, v_h, planar_height=-5.0).index[2] == 0


@settings(max_examples=200, deadline=None)
@given(problem=small_problems(), height=st.floats(-0.2, 0.2))
def test_planar_equals_brute_force_on_layer(
    problem: tuple[ReachableGrid, np.ndarray, np.ndarray, float], height: float
) -> None:
    grid, p_h, v_h, delta = problem
    layer = min(grid.shape[2] - 1, max(0, math.floor((height - grid.origin[2]) / grid.resolution + 0.5)))
    mask = grid.reachable_indices[:, 2] == layer
    result = retraction_point(grid, p_h, v_h, delta, planar_height=height)
    if not mask.any():
        assert not result.reachable and "z-layer" in (result.reason or "")
        return
    values = [brute_force_f(p, p_h, v_h, delta) for p in grid.reachable_points[mask]]
    assert result.index[2] == layer
    assert brute_force_f(result.point, p_h, v_h, delta) >= max(values) - 1e-12


def test_empty_grid_is_unreachable_not_an_error() -> None:
    grid = make_grid(np.zeros((4, 4, 2), dtype=bool))
    result = retraction_point(grid, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0])
    assert not result.reachable
    assert result.reason == "the reachable grid has no reachable cell"
    assert result.index == (-1, -1, -1) and np.all(np.isnan(result.point))
    assert result.g_hat == 0.0 and result.f_delta == -math.inf


def test_empty_layer_is_unreachable_not_an_error() -> None:
    occupancy = np.zeros((4, 4, 3), dtype=bool)
    occupancy[:, :, 2] = True
    result = retraction_point(make_grid(occupancy), [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], planar_height=0.0)
    assert not result.reachable
    assert result.reason is not None and "no reachable cell in the z-layer 0" in result.reason


def test_retraction_point_validates_inputs() -> None:
    grid = make_grid(np.ones((2, 2, 2), dtype=bool))
    with pytest.raises(InvalidRequestError, match=r"p_h must be finite"):
        retraction_point(grid, [math.nan, 0.0, 0.0], [1.0, 0.0, 0.0])
    with pytest.raises(InvalidRequestError, match=r"v_h must be a non-zero vector"):
        retraction_point(grid, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(InvalidRequestError, match=r"planar_height must be a finite number"):
        retraction_point(grid, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], planar_height=math.inf)
    with pytest.raises(InvalidRequestError, match=r"delta must be a number in \[0, 1\]"):
        retraction_point(grid, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], delta=2.0)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("offset", [0.0, 1e-13, 1e-10, 1e-7, 0.004999])
def test_target_next_to_a_cell_centre_is_scored_exactly(offset: float) -> None:
    grid = make_grid(np.ones((5, 5, 3), dtype=bool), origin=(0.3, -0.4, 0.1))  # far from Σ_sup origin: cancellation
    p_h = grid.cell_center((2, 2, 1)) + offset * np.array([1.0, -1.0, 0.5])
    for delta in (0.0, 0.5, DEFAULT_DELTA, 1.0):
        for planar in (None, 0.11):
            result = retraction_point(grid, p_h, [0.6, 0.0, 0.8], delta, planar_height=planar)
            layer = slice(None) if planar is None else grid.reachable_indices[:, 2] == 1
            values = [brute_force_f(p, p_h, np.array([0.6, 0.0, 0.8]), delta) for p in grid.reachable_points[layer]]
            assert brute_force_f(result.point, p_h, np.array([0.6, 0.0, 0.8]), delta) >= max(values) - 1e-12


@pytest.mark.parametrize(("x", "y", "deg"), [(0.16, 0.10, 0.0), (0.17, 0.10, -20.0), (0.18, 0.10, 10.0),
                                               (0.20, 0.10, 0.0), (0.18, 0.06, -20.0)])
def test_climb_reaches_the_grid_argmax(x: float, y: float, deg: float) -> None:
    """The per-cycle hill-climb, repeated from the stance toe, ends on the exact argmax p_r (eq 7)."""
    from wbc_kick.reach.planner import load_grids, plan_for_foot
    from wbc_kick.reach.request import KickRequest
    from wbc_kick.reach.retraction import MAX_RETRACTION_DISTANCE, climb_step

    grid = load_grids("physical")["left"]
    plan = plan_for_foot(KickRequest.planar(x, y, deg, 0.0325, foot="left"), "left", grid, 0.0325, DEFAULT_DELTA,
                         True, with_path=False, toe_lift=0.005)
    assert plan.reachable
    p_f, v_h = plan.geometry.foot_target, plan.geometry.hit_direction
    height = float(np.clip(p_f[2], grid.bounds[2, 0], grid.bounds[2, 1]))
    toe = np.array([0.055, 0.0856, 0.055])  # the lifted stance toe of the left foot
    for _ in range(100):
        cell = climb_step(grid, toe, p_f, v_h, DEFAULT_DELTA, height, max_distance=MAX_RETRACTION_DISTANCE)
        assert cell is not None
        if np.allclose(cell, toe):
            break
        toe = cell
    np.testing.assert_allclose(toe, plan.retraction.point, atol=1e-9)


def _climb_by_definition(grid: ReachableGrid, toe: np.ndarray, p_f: np.ndarray, v_h: np.ndarray, height: float,
                         radius: int, max_distance: float) -> np.ndarray:
    """climb_step as its docstring defines it, over integer cell indices (the reference of the test below)."""
    layer = int(np.clip(grid.rounded_index(0.0, 0.0, height)[2], 0, grid.shape[2] - 1))
    cells = np.argwhere(grid.occupancy[:, :, layer])
    centres = grid.origin + grid.resolution * np.column_stack([cells, np.full(len(cells), layer)])
    start = int(np.argmin(np.sum((centres[:, :2] - toe[:2]) ** 2, axis=1)))
    near = np.flatnonzero(np.max(np.abs(cells - cells[start]), axis=1) <= radius)
    scores = f_delta(centres[near], p_f, v_h, DEFAULT_DELTA)
    far = np.linalg.norm(centres[near] - p_f, axis=1) > max_distance
    scores = np.where(far & (near != start), -np.inf, scores)
    best, own = int(np.argmax(scores)), int(np.flatnonzero(near == start)[0])
    return centres[near[best]] if scores[best] > scores[own] + 1e-12 else centres[start]


def test_climb_step_is_its_definition_over_cell_indices() -> None:
    """The neighbourhood of radius r cells (read from the index lookup where the toe's cell is reachable,
    else from the centres' coordinates) is the one over indices."""
    from wbc_kick.reach.planner import load_grids
    from wbc_kick.reach.retraction import MAX_RETRACTION_DISTANCE, climb_step

    grid = load_grids("physical")["left"]
    rng = np.random.default_rng(7)
    for _ in range(40):
        toe = np.array([rng.uniform(0.0, 0.2), rng.uniform(0.0, 0.2), 0.03])
        p_f = np.array([rng.uniform(0.1, 0.2), rng.uniform(0.05, 0.15), 0.04])
        angle = rng.uniform(-0.8, 0.8)
        v_h = np.array([math.cos(angle), math.sin(angle), 0.0])
        for radius in (1, 4):
            cell = climb_step(grid, toe, p_f, v_h, DEFAULT_DELTA, 0.03, radius, MAX_RETRACTION_DISTANCE)
            assert cell is not None
            expected = _climb_by_definition(grid, toe, p_f, v_h, 0.03, radius, MAX_RETRACTION_DISTANCE)
            np.testing.assert_array_equal(cell, expected)


def test_one_hill_climb_serves_every_cycle_of_its_plan() -> None:
    """The controller's HillClimb steps each toe as the definition does, keeping the layer's scores
    while the plan's objects and the layer stay (also when made ahead by ``prepare``), and computing them
    anew for another p_h (even an equal copy) or layer."""
    from wbc_kick.reach.planner import load_grids
    from wbc_kick.reach.retraction import MAX_RETRACTION_DISTANCE, HillClimb

    grid = load_grids("physical")["left"]
    rng = np.random.default_rng(3)
    p_f, v_h = np.array([0.16, 0.1, 0.04]), np.array([math.cos(0.3), math.sin(0.3), 0.0])
    climb = HillClimb()
    scores = None
    for _ in range(30):
        toe = np.array([rng.uniform(0.0, 0.2), rng.uniform(0.0, 0.2), 0.03])
        cell = climb.step(grid, toe, p_f, v_h, DEFAULT_DELTA, 0.03, max_distance=MAX_RETRACTION_DISTANCE)
        np.testing.assert_array_equal(cell, _climb_by_definition(grid, toe, p_f, v_h, 0.03, 4, MAX_RETRACTION_DISTANCE))
        assert scores is None or climb.scores is scores  # kept
        scores = climb.scores
    climb.prepare(grid, p_f, v_h, DEFAULT_DELTA, 0.03 + 0.3 * grid.resolution, MAX_RETRACTION_DISTANCE)
    assert climb.scores is scores  # a height in the same layer: kept
    primed = HillClimb()
    primed.prepare(grid, p_f, v_h, DEFAULT_DELTA, 0.03, MAX_RETRACTION_DISTANCE)  # as the controller, on a plan
    made = primed.scores
    primed.step(grid, toe, p_f, v_h, DEFAULT_DELTA, 0.03, max_distance=MAX_RETRACTION_DISTANCE)
    assert primed.scores is made
    other = p_f + np.array([0.02, 0.0, 0.0])
    toe = np.array([0.05, 0.08, 0.03])
    for p_h, height in ((p_f.copy(), 0.03), (other, 0.03), (p_f, 0.045)):
        cell = climb.step(grid, toe, p_h, v_h, DEFAULT_DELTA, height, max_distance=MAX_RETRACTION_DISTANCE)
        assert climb.scores is not scores
        scores = climb.scores
        np.testing.assert_array_equal(cell, _climb_by_definition(grid, toe, p_h, v_h, height, 4,
                                                                 MAX_RETRACTION_DISTANCE))
