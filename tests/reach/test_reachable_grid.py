"""ReachableGrid: queries, mirroring and the .npz file format."""

from __future__ import annotations

import json
import math
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from wbc_kick.errors import GridError, InvalidRequestError
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_file import CELL_REASONS, GRID_FORMAT, GRID_FORMAT_VERSION, POSTURE_JOINTS


def make_grid(occupancy: np.ndarray | None = None, **changes: Any) -> ReachableGrid:
    if occupancy is None:
        occupancy = np.random.default_rng(0).random((6, 5, 4)) < 0.5
    fields: dict[str, Any] = {
        "occupancy": occupancy,
        "origin": np.array([-0.05, 0.02, 0.0]),
        "resolution": 0.01,
        "stage": "kinematic",
        "foot": "left",
        "model_hash": "abc123",
        "generator_version": "0.1.0",
    }
    fields.update(changes)
    return ReachableGrid(**fields)


def with_reached(grid: ReachableGrid) -> ReachableGrid:
    reached = np.full((*grid.shape, 3), np.nan)
    reached[grid.occupancy] = grid.reachable_points + 0.001
    return make_grid(grid.occupancy, reached=reached, stage="physical", meta={"point": "toe", "n": [1, 2]})


def write_npz(path: Path, metadata: dict[str, Any] | str | None, **arrays_: np.ndarray) -> Path:
    if metadata is not None:
        arrays_["metadata"] = np.array(metadata if isinstance(metadata, str) else json.dumps(metadata))
    np.savez(path, **arrays_)  # type: ignore[arg-type]
    return path


# ------------------------------------------------------------------ construction and queries


def test_derived_arrays() -> None:
    grid = make_grid()
    assert grid.shape == (6, 5, 4)
    np.testing.assert_allclose(grid.bounds, [[-0.05, 0.0], [0.02, 0.06], [0.0, 0.03]], atol=1e-15)
    assert grid.reachable_count == int(grid.occupancy.sum())
    assert grid.reachable_indices.shape == (grid.reachable_count, 3)
    np.testing.assert_array_equal(grid.reachable_indices, np.argwhere(grid.occupancy))  # C order
    np.testing.assert_allclose(grid.reachable_points, grid.origin + 0.01 * grid.reachable_indices)
    assert np.all(grid.flat_index[grid.occupancy] == np.arange(grid.reachable_count))
    assert np.all(grid.flat_index[~grid.occupancy] == -1)
    assert not grid.occupancy.flags.writeable and not grid.reachable_points.flags.writeable
    assert grid.reachable_points is grid.reachable_points  # cached


def test_prepare_computes_every_derived_array_once() -> None:
    """prepare() fills every cached derived array (none is left for a control tick's first use),
    and the arrays are the ones later reads return."""
    grid = make_grid()
    cached = [name for name, value in vars(ReachableGrid).items() if isinstance(value, cached_property)]
    assert {"graph", "passable_boxes", "has_posture", "z_slices"} <= set(cached)
    assert grid.prepare() is grid
    assert all(name in grid.__dict__ for name in cached)
    assert grid.passable_boxes is grid.__dict__["passable_boxes"]


def test_passable_boxes_are_each_cell_widened_towards_its_passable_neighbours() -> None:
    """passable_boxes (computed for the whole grid at once) against the per-cell definition: the
    cell's box, widened by one cell along each axis where the face neighbour is passable; cells at
    the grid's edge are not widened outwards."""
    grid = make_grid()
    low, high = grid.passable_boxes
    assert low.shape == high.shape == (*grid.shape, 3) and not low.flags.writeable
    for index in np.ndindex(*grid.shape):
        centre = grid.cell_center(index)
        lo, hi = centre - 0.005, centre + 0.005
        for axis in range(3):
            for sign in (-1, 1):
                neighbour = list(index)
                neighbour[axis] += sign
                if 0 <= neighbour[axis] < grid.shape[axis] and grid.passable[tuple(neighbour)]:
                    if sign < 0:
                        lo[axis] -= 0.01
                    else:
                        hi[axis] += 0.01
        np.testing.assert_allclose(low[index], lo, atol=1e-15)
        np.testing.assert_allclose(high[index], hi, atol=1e-15)


def test_point_queries() -> None:
    occupancy = np.zeros((4, 4, 2), dtype=bool)
    occupancy[1, 2, 1] = True
    grid = make_grid(occupancy, origin=np.zeros(3))
    center = grid.cell_center((1, 2, 1))
    np.testing.assert_allclose(center, [0.01, 0.02, 0.01])
    assert grid.index_of(center + 0.0049) == (1, 2, 1)
    assert grid.contains(center + np.array([0.004, -0.004, 0.0]))
    assert not grid.contains(grid.cell_center((0, 0, 0)))
    assert grid.index_of([-0.004, 0.0, 0.0]) == (0, 0, 0)  # inside the half cell around the first centre
    assert grid.index_of([-0.006, 0.0, 0.0]) is None
    assert grid.index_of([0.0, 0.0, 0.5]) is None
    assert grid.nearest_reachable([0.0, 0.0, 0.0]) == (1, 2, 1)
    assert grid.nearest_reachable([0.0, 0.0, 0.0], max_distance=0.01) is None
    assert grid.nearest_reachable(center + 0.005, max_distance=0.009) == (1, 2, 1)
    assert grid.nearest_reachable([5.0, 5.0, 5.0], max_distance=0.1) is None
    with pytest.raises(InvalidRequestError, match=r"outside the grid of shape \(4, 4, 2\)"):
        grid.cell_center((4, 0, 0))
    with pytest.raises(InvalidRequestError, match=r"point must be finite"):
        grid.index_of([math.nan, 0.0, 0.0])
    assert make_grid(np.zeros((2, 2, 2), dtype=bool)).nearest_reachable([0.0, 0.0, 0.0]) is None


@settings(max_examples=100, deadline=None)
@given(
    occupancy=arrays(np.bool_, st.tuples(st.integers(1, 5), st.integers(1, 5), st.integers(1, 4))),
    point=st.tuples(*[st.floats(-0.1, 0.1)] * 3),
    max_distance=st.floats(0.0, 0.2),
)
def test_nearest_reachable_matches_brute_force(
    occupancy: np.ndarray, point: tuple[float, float, float], max_distance: float
) -> None:
    grid = make_grid(occupancy)
    found = grid.nearest_reachable(point, max_distance)
    distances = np.linalg.norm(grid.reachable_points - np.array(point), axis=1)
    if distances.size == 0 or distances.min() > max_distance:
        assert found is None
        return
    assert found is not None
    assert np.linalg.norm(grid.cell_center(found) - np.array(point)) == pytest.approx(distances.min(), abs=1e-12)


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"stage": "guessed"}, r"unknown grid stage 'guessed'; valid stages: kinematic, physical"),
        ({"foot": "auto"}, r"unknown grid foot 'auto'; valid feet: left, right"),
        ({"resolution": 0.0}, r"resolution must be a finite number > 0 m"),
        ({"resolution": math.nan}, r"resolution must be a finite number > 0 m"),
        ({"origin": np.array([0.0, math.inf, 0.0])}, r"origin must be a finite 3-vector"),
        ({"origin": np.zeros(2)}, r"origin must be a finite 3-vector"),
        ({"occupancy": np.zeros((3, 3), dtype=bool)}, r"occupancy must have shape \(nx, ny, nz\)"),
        ({"occupancy": np.zeros((3, 3, 3))}, r"occupancy must be a bool array, got dtype float64"),
        ({"reached": np.zeros((6, 5, 4, 2))}, r"reached must have shape \(6, 5, 4, 3\)"),
        ({"reached": np.full((6, 5, 4, 3), np.inf)}, r"reached must be finite or NaN"),
        ({"meta": {"x": object()}}, r"meta must be a JSON-serialisable dict"),
        ({"model_hash": 5}, r"model_hash must be a str"),
    ],
)
def test_constructor_validation(changes: dict[str, Any], match: str) -> None:
    with pytest.raises(GridError, match=match):
        make_grid(**changes)


# ------------------------------------------------------------------ mirroring


def test_mirrored_twice_is_identity() -> None:
    grid = with_reached(make_grid())
    twice = grid.mirrored().mirrored()
    np.testing.assert_array_equal(twice.occupancy, grid.occupancy)
    np.testing.assert_allclose(twice.origin, grid.origin, atol=1e-15)
    np.testing.assert_array_equal(twice.reached, grid.reached)
    assert twice.foot == grid.foot and twice.meta == grid.meta and twice.model_hash == grid.model_hash


def test_mirrored_maps_y_to_minus_y_and_swaps_foot() -> None:
    grid = with_reached(make_grid())
    mirror = grid.mirrored()
    assert mirror.foot == "right" and grid.foot == "left"
    assert mirror.reachable_count == grid.reachable_count
    flipped = grid.reachable_points * np.array([1.0, -1.0, 1.0])
    assert all(mirror.contains(point) for point in flipped)
    ordered = np.lexsort(flipped.T[::-1])
    np.testing.assert_allclose(flipped[ordered], mirror.reachable_points, atol=1e-15)
    np.testing.assert_allclose(mirror.bounds[1], [-0.06, -0.02], atol=1e-15)
    # The reached point of a cell moves with it, with y negated.
    index = tuple(grid.reachable_indices[0])
    mirrored_index = mirror.index_of(grid.cell_center(index) * np.array([1.0, -1.0, 1.0]))
    assert grid.reached is not None and mirror.reached is not None and mirrored_index is not None
    np.testing.assert_allclose(mirror.reached[mirrored_index], grid.reached[index] * np.array([1.0, -1.0, 1.0]))


# ------------------------------------------------------------------ file format


def test_save_load_round_trip(tmp_path: Path) -> None:
    grid = with_reached(make_grid())
    path = grid.save(tmp_path / "sub" / "grid.npz")
    assert path.is_file()
    assert [p.name for p in path.parent.iterdir()] == ["grid.npz"]  # no temp file left behind
    loaded = ReachableGrid.load(path, expected_model_hash="abc123")
    np.testing.assert_array_equal(loaded.occupancy, grid.occupancy)
    np.testing.assert_array_equal(loaded.origin, grid.origin)
    np.testing.assert_array_equal(loaded.reached, grid.reached)
    for name in ("resolution", "stage", "foot", "model_hash", "generator_version", "meta"):
        assert getattr(loaded, name) == getattr(grid, name)


def test_round_trip_without_reached(tmp_path: Path) -> None:
    grid = make_grid()
    loaded = ReachableGrid.load(grid.save(tmp_path / "g.npz"))
    assert loaded.reached is None
    np.testing.assert_array_equal(loaded.occupancy, grid.occupancy)


def test_save_overwrites_atomically(tmp_path: Path) -> None:
    path = tmp_path / "g.npz"
    make_grid(stage="kinematic").save(path)
    make_grid(stage="physical").save(path)
    assert ReachableGrid.load(path).stage == "physical"


def good_metadata(grid: ReachableGrid) -> dict[str, Any]:
    return grid.metadata()


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(GridError, match=r"grid file not found: .*nope\.npz"):
        ReachableGrid.load(tmp_path / "nope.npz")


def test_random_bytes(tmp_path: Path) -> None:
    path = tmp_path / "junk.npz"
    path.write_bytes(np.random.default_rng(0).bytes(4096))
    with pytest.raises(GridError, match=r"not a readable reachable-grid \.npz file \(corrupt or truncated\)"):
        ReachableGrid.load(path)


@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_truncated_file(tmp_path: Path, fraction: float) -> None:
    path = with_reached(make_grid()).save(tmp_path / "g.npz")
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(GridError, match=r"corrupt or truncated"):
        ReachableGrid.load(path)


def test_single_array_file(tmp_path: Path) -> None:
    path = tmp_path / "g.npz"
    with path.open("wb") as stream:
        np.save(stream, np.zeros(3))
    with pytest.raises(GridError, match=r"not a reachable-grid \.npz archive"):
        ReachableGrid.load(path)


def test_missing_array(tmp_path: Path) -> None:
    grid = make_grid()
    path = write_npz(tmp_path / "g.npz", good_metadata(grid))
    with pytest.raises(GridError, match=r"missing required array\(s\) \['occupancy'\]"):
        ReachableGrid.load(path)
    path = write_npz(tmp_path / "h.npz", None, occupancy=grid.occupancy)
    with pytest.raises(GridError, match=r"missing required array\(s\) \['metadata'\]"):
        ReachableGrid.load(path)


def test_missing_metadata_key(tmp_path: Path) -> None:
    grid = make_grid()
    metadata = good_metadata(grid)
    del metadata["model_hash"]
    path = write_npz(tmp_path / "g.npz", metadata, occupancy=grid.occupancy)
    with pytest.raises(GridError, match=r"metadata is missing key\(s\) \['model_hash'\]"):
        ReachableGrid.load(path)


def test_wrong_model_hash(tmp_path: Path) -> None:
    path = make_grid().save(tmp_path / "g.npz")
    with pytest.raises(
        GridError,
        match=r"grid was made for model abc123, current model is def456; regenerate with `wbc-kick reachable generate`",
    ):
        ReachableGrid.load(path, expected_model_hash="def456")


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("format_version", 3, rf"unsupported grid format_version 3; this wbc_kick reads version {GRID_FORMAT_VERSION}"),
        ("format_version", 1, r"format_version 1 is no longer read .*regenerate it with "
                              r"`wbc-kick reachable generate --stage kinematic --foot left`"),
        ("format", "something.else", rf"format is 'something.else', expected '{GRID_FORMAT}'"),
        ("shape", [6, 5, 3], r"occupancy has shape \(6, 5, 4\) but the metadata says \(6, 5, 3\)"),
        ("shape", [6, 5], r"metadata shape must be 3 positive integers"),
        ("origin", [0.0, float("nan"), 0.0], r"resolution and origin must be finite numbers"),
        ("resolution", float("inf"), r"resolution and origin must be finite numbers"),
        ("stage", "guessed", r"invalid grid contents: unknown grid stage 'guessed'"),
    ],
)
def test_bad_metadata(tmp_path: Path, key: str, value: Any, match: str) -> None:
    grid = make_grid()
    metadata = good_metadata(grid)
    metadata[key] = value
    path = write_npz(tmp_path / "g.npz", metadata, occupancy=grid.occupancy)
    with pytest.raises(GridError, match=match):
        ReachableGrid.load(path)


def test_metadata_not_json(tmp_path: Path) -> None:
    path = write_npz(tmp_path / "g.npz", "{not json", occupancy=make_grid().occupancy)
    with pytest.raises(GridError, match=r"metadata is not valid JSON"):
        ReachableGrid.load(path)


def test_inconsistent_reached_shape(tmp_path: Path) -> None:
    grid = make_grid()
    path = write_npz(tmp_path / "g.npz", good_metadata(grid), occupancy=grid.occupancy, reached=np.zeros((2, 2, 2, 3)))
    with pytest.raises(GridError, match=r"g.npz: invalid grid contents: reached must have shape \(6, 5, 4, 3\), "
                                        r"got shape \(2, 2, 2, 3\)"):
        ReachableGrid.load(path)


def test_info_dict(tmp_path: Path) -> None:
    grid = with_reached(make_grid())
    info = grid.info_dict()
    for key in (
        "stage",
        "foot",
        "resolution_m",
        "reachable_cells",
        "bounds_m",
        "shape",
        "origin_m",
        "model_hash",
        "generator_version",
    ):
        assert key in info
    assert info["reachable_cells"] == grid.reachable_count
    assert info["shape"] == [6, 5, 4]
    assert np.array(info["bounds_m"]).shape == (3, 2)
    assert info["meta"] == {"point": "toe", "n": [1, 2]}
    json.dumps(info, allow_nan=False)
    assert make_grid(np.zeros((2, 2, 2), dtype=bool)).info_dict()["reachable_bounds_m"] is None


# ------------------------------------------------------------------ postures and reasons (format 2)


def with_postures(grid: ReachableGrid) -> ReachableGrid:
    rng = np.random.default_rng(1)
    postures = np.full((*grid.shape, len(POSTURE_JOINTS)), np.nan, dtype=np.float32)
    postures[grid.occupancy] = rng.uniform(-1, 1, (grid.reachable_count, len(POSTURE_JOINTS)))
    reason = np.where(grid.occupancy, CELL_REASONS.index("ok"), CELL_REASONS.index("short")).astype(np.uint8)
    blocked = np.where(grid.occupancy, 0, -(POSTURE_JOINTS.index("LAnkleRoll") + 1)).astype(np.int8)
    blocked[0, 0, 0] = POSTURE_JOINTS.index("RHipRoll") + 1
    return make_grid(grid.occupancy, postures=postures, reason=reason, blocked_joint=blocked)


def test_postures_and_reasons_round_trip(tmp_path: Path) -> None:
    grid = with_postures(make_grid())
    loaded = ReachableGrid.load(grid.save(tmp_path / "g.npz"))
    np.testing.assert_array_equal(loaded.postures, grid.postures)
    np.testing.assert_array_equal(loaded.reason, grid.reason)
    np.testing.assert_array_equal(loaded.blocked_joint, grid.blocked_joint)
    index = tuple(int(i) for i in grid.reachable_indices[0])
    np.testing.assert_allclose(loaded.posture_at(index), grid.postures[index])
    assert np.array_equal(loaded.has_posture, grid.occupancy)
    info = loaded.info_dict()
    assert info["has_postures"] is True
    assert sum(info["reason_counts"].values()) == grid.occupancy.size
    assert info["reason_counts"]["ok"] == grid.reachable_count
    assert info["blocked_joint_counts"]["RHipRoll upper"] == int(grid.blocked_joint[0, 0, 0] > 0)
    json.dumps(info, allow_nan=False)


def test_nearest_posture_finds_cells_with_a_solution() -> None:
    grid = with_postures(make_grid())
    index = grid.nearest_posture(grid.reachable_points[0] + 0.001, 0.02)
    assert index is not None and grid.has_posture[index]
    assert make_grid().nearest_posture(grid.reachable_points[0], 0.02) is None


def test_mirrored_postures_swap_sides_and_flip_rolls() -> None:
    grid = with_postures(make_grid())
    mirror = grid.mirrored()
    twice = mirror.mirrored()
    np.testing.assert_array_equal(twice.postures, grid.postures)
    np.testing.assert_array_equal(twice.blocked_joint, grid.blocked_joint)
    index = tuple(int(i) for i in grid.reachable_indices[0])
    other = mirror.index_of(grid.cell_center(index) * np.array([1.0, -1.0, 1.0]))
    assert other is not None
    left_roll, right_roll = POSTURE_JOINTS.index("LHipRoll"), POSTURE_JOINTS.index("RHipRoll")
    pitch, yaw_pitch = POSTURE_JOINTS.index("LKneePitch"), POSTURE_JOINTS.index("LHipYawPitch")
    assert mirror.postures[other][right_roll] == -grid.postures[index][left_roll]
    assert mirror.postures[other][POSTURE_JOINTS.index("RKneePitch")] == grid.postures[index][pitch]
    assert mirror.postures[other][yaw_pitch] == grid.postures[index][yaw_pitch]
    # RHipRoll at its upper limit mirrors to LHipRoll at its lower limit.
    corner = mirror.index_of(grid.cell_center((0, 0, 0)) * np.array([1.0, -1.0, 1.0]))
    assert corner is not None and mirror.blocked_joint[corner] == -(left_roll + 1)


def test_bad_postures_and_codes() -> None:
    grid = make_grid()
    with pytest.raises(GridError, match="postures must have shape"):
        make_grid(grid.occupancy, postures=np.zeros((6, 5, 4, 3)))
    with pytest.raises(GridError, match="reason codes must be within"):
        make_grid(grid.occupancy, reason=np.full(grid.shape, 200, dtype=np.uint8))
    with pytest.raises(GridError, match="blocked_joint must be an integer array"):
        make_grid(grid.occupancy, blocked_joint=np.zeros((2, 2, 2), dtype=np.int8))


def test_posture_joints_are_the_actuated_joints() -> None:
    from wbc_kick.model import nao_data as nd

    assert tuple(POSTURE_JOINTS) == tuple(nd.ACTUATED_JOINT_NAMES)


def with_required_yaw(grid: ReachableGrid) -> ReachableGrid:
    yaws = np.full(grid.shape, np.nan, dtype=np.float32)
    first = tuple(int(i) for i in grid.reachable_indices[0])
    yaws[first] = -0.4  # one turned-in cell
    return make_grid(grid.occupancy, required_yaw=yaws)


def test_required_yaws_round_trip_and_mirror(tmp_path: Path) -> None:
    grid = with_required_yaw(make_grid())
    loaded = ReachableGrid.load(grid.save(tmp_path / "g.npz"))
    np.testing.assert_array_equal(loaded.required_yaw, grid.required_yaw)
    assert loaded.info_dict()["turned_in_cells"] == 1 and make_grid().info_dict()["turned_in_cells"] == 0
    first = tuple(int(i) for i in grid.reachable_indices[0])
    mirror = grid.mirrored()
    other = mirror.index_of(grid.cell_center(first) * np.array([1.0, -1.0, 1.0]))
    assert other is not None and mirror.required_yaw[other] == pytest.approx(0.4), "a turned-in yaw changes sign"
    assert np.isnan(mirror.required_yaw).sum() == grid.occupancy.size - 1
    np.testing.assert_array_equal(mirror.mirrored().required_yaw, grid.required_yaw)


def test_bad_required_yaws() -> None:
    grid = make_grid()
    with pytest.raises(GridError, match=r"required_yaw must have shape \(6, 5, 4\)"):
        make_grid(grid.occupancy, required_yaw=np.zeros((6, 5)))
    with pytest.raises(GridError, match="required_yaw must be finite or NaN"):
        make_grid(grid.occupancy, required_yaw=np.full(grid.shape, np.inf))
