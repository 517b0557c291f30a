"""Stage 2 of the reachable space: the physical verification runs the controller in MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest

from wbc_kick.errors import ConfigError
from wbc_kick.experiments.physical_grid import (
    PhysicalGridSpec,
    _serpentine,
    generate_physical_grid,
    verify_layer,
)
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_file import CELL_REASONS
from wbc_kick.reach.planner import load_grids


def test_serpentine_alternates_rows():
    cells = np.array([[0, 0], [0, 1], [1, 0], [1, 1], [2, 0]])
    assert _serpentine(cells).tolist() == [[0, 0], [0, 1], [1, 1], [1, 0], [2, 0]]


def test_a_few_cells_are_verified_in_physics():
    grid = load_grids("kinematic")["left"]
    layer = grid.rounded_index(0.0, 0.0, 0.045)[2]
    # Keep three reachable cells near the one-leg stance's toe so the episode is short.
    occupancy = np.zeros_like(grid.occupancy)
    near = np.argwhere(grid.occupancy[:, :, layer])
    centres = grid.origin[:2] + grid.resolution * near
    chosen = near[np.argsort(np.linalg.norm(centres - (0.05, 0.09), axis=1))[:3]]
    occupancy[chosen[:, 0], chosen[:, 1], layer] = True
    small = ReachableGrid(occupancy, grid.origin, grid.resolution, "kinematic", "left", grid.model_hash,
                          grid.generator_version, postures=grid.postures)
    spec = PhysicalGridSpec(dwell_ticks=15)
    result = verify_layer(small, layer, spec)
    k, ok, reached = result.layer, result.ok, result.reached
    assert k == layer
    distances = []
    visited = result.reason[chosen[:, 0], chosen[:, 1]]
    assert np.all(visited != CELL_REASONS.index("not_kinematic")), "every visited cell gets a reason"
    assert np.array_equal(visited == CELL_REASONS.index("ok"), ok[chosen[:, 0], chosen[:, 1]])
    assert np.all(result.reason[~occupancy[:, :, layer]] == CELL_REASONS.index("not_kinematic"))
    for i, j in chosen:
        assert np.all(np.isfinite(reached[i, j])), "every visited cell records the reached point"
        distance = float(np.linalg.norm(reached[i, j] - small.cell_center((i, j, layer))))
        distances.append(distance)
        # The generator's rule: a cell is kept only if the toe came within its tolerance (15 mm).
        if ok[i, j]:
            assert distance <= spec.tolerance, f"cell {(i, j)} kept at {distance * 1e3:.1f} mm"
    within = sum(d <= spec.tolerance for d in distances)
    assert within >= 2 and ok[chosen[:, 0], chosen[:, 1]].sum() >= 2, f"reached at {np.round(distances, 4)} m"
    assert not ok[~occupancy[:, :, layer]].any()


def test_bad_spec():
    with pytest.raises(ConfigError, match="dwell_ticks"):
        PhysicalGridSpec(dwell_ticks=0)
    with pytest.raises(ConfigError, match="yaw_momentum"):
        PhysicalGridSpec(yaw_momentum=-1.0)


def test_spec_weight_reaches_the_controller():
    """The verification runs at the spec's yaw-momentum weight, the kick's by default."""
    from wbc_kick.control.config import TaskWeights
    from wbc_kick.experiments.physical_grid import _new_session
    from wbc_kick.reach.planner import load_grids

    grid = load_grids("kinematic")["left"]
    for weight, expected in ((None, TaskWeights().yaw_momentum), (2.0, 2.0)):
        session, _ = _new_session(grid, PhysicalGridSpec(yaw_momentum=weight))
        assert session.controller.config.weights.yaw_momentum == expected
    # The committed grids were verified in each cell's stage-1 posture; --kick-posture holds the kick's own.
    for cell_posture in (True, False):
        session, _ = _new_session(grid, PhysicalGridSpec(cell_posture=cell_posture))
        assert session.controller.config.cell_posture is cell_posture


def _cells_near(grid: ReachableGrid, layer: int, point: tuple[float, float], count: int) -> np.ndarray:
    near = np.argwhere(grid.occupancy[:, :, layer])
    centres = grid.origin[:2] + grid.resolution * near
    return near[np.argsort(np.linalg.norm(centres - point, axis=1))[:count]]


def _only(grid: ReachableGrid, layer: int, cells: np.ndarray) -> ReachableGrid:
    occupancy = np.zeros_like(grid.occupancy)
    occupancy[cells[:, 0], cells[:, 1], layer] = True
    return ReachableGrid(occupancy, grid.origin, grid.resolution, "kinematic", "left", grid.model_hash,
                         grid.generator_version, postures=grid.postures, reason=grid.reason)


def test_extending_a_physical_grid_verifies_only_the_new_cells():
    grid = load_grids("kinematic")["left"]
    layer = grid.rounded_index(0.0, 0.0, 0.045)[2]
    cells = _cells_near(grid, layer, (0.05, 0.09), 4)
    spec = PhysicalGridSpec(dwell_ticks=10)
    base = generate_physical_grid(_only(grid, layer, cells[:2]), spec, jobs=1, progress=False, layers=[layer])
    extended = generate_physical_grid(_only(grid, layer, cells), spec, jobs=1, progress=False, layers=[layer],
                                      extend=base)
    old, new = tuple(cells[:2].T), tuple(cells[2:].T)
    for name in ("reached", "reason", "blocked_joint"):  # the cells base verified keep its verdicts exactly
        np.testing.assert_array_equal(getattr(extended, name)[(*old, layer)], getattr(base, name)[(*old, layer)])
    assert np.array_equal(extended.occupancy[(*old, layer)], base.occupancy[(*old, layer)])
    assert np.all(np.isfinite(base.reached[(*old, layer)])) and np.all(np.isnan(base.reached[(*new, layer)]))
    assert np.all(np.isfinite(extended.reached[(*new, layer)])), "the new cells are visited"
    assert np.all(extended.reason[(*new, layer)] != CELL_REASONS.index("not_kinematic"))
    kept = int(extended.occupancy[(*new, layer)].sum())
    assert extended.meta["extensions"] == [
        {"cells_verified": 2, "cells_kept": kept, "kinematic_generator_version": grid.generator_version}]


def test_a_grid_of_other_cells_cannot_be_extended():
    grid = load_grids("kinematic")["left"]
    other = load_grids("physical")["right"]
    with pytest.raises(ConfigError, match="same foot"):
        generate_physical_grid(grid, jobs=1, progress=False, layers=[0], extend=other)
