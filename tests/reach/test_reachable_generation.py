"""The committed stage-1 grids: made for this model, reproducible, mirror images of each other."""

from __future__ import annotations

import numpy as np
import pytest

from wbc_kick.errors import GridError
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.kinematic_grid import KinematicGridSpec, check_layers, grid_layout
from wbc_kick.reach.planner import grid_file, load_grids


@pytest.fixture(scope="module")
def grids():
    return load_grids("kinematic")


def test_committed_grids_match_the_model(grids):
    for foot, grid in grids.items():
        assert grid.stage == "kinematic" and grid.foot == foot
        assert grid.resolution == pytest.approx(0.01)
        assert grid.reachable_count > 5000, f"{foot}: only {grid.reachable_count} cells"
        assert "l_toe" in grid.meta["foot_point"] or "r_toe" in grid.meta["foot_point"]


def test_grid_layout_is_what_the_generator_uses(grids):
    origin, shape = grid_layout(KinematicGridSpec(foot="left"))
    assert np.allclose(grids["left"].origin, origin) and grids["left"].shape == shape


def test_committed_grid_is_reproduced_on_a_layer(grids):
    layer = 3
    recomputed = check_layers(KinematicGridSpec(foot="left"), [layer])[:, :, 0]
    committed = grids["left"].occupancy[:, :, layer]
    assert committed.sum() > 100
    assert np.array_equal(recomputed, committed), f"{(recomputed != committed).sum()} cells differ"


def test_left_and_right_grids_mirror_each_other(grids):
    mirrored = grids["left"].mirrored()
    right = grids["right"]
    assert np.allclose(mirrored.origin, right.origin) and mirrored.shape == right.shape
    a, b = mirrored.occupancy, right.occupancy
    iou = (a & b).sum() / (a | b).sum()
    # The model is mirror-symmetric up to the documented joint-limit differences (RKneePitch,
    # RAnklePitch ranges) and its IK warm starts, so a small fraction of boundary cells differ.
    assert iou > 0.95, f"left/right IoU {iou:.3f}"


def test_grid_for_another_model_is_rejected(tmp_path, grids):
    path = tmp_path / "other.npz"
    grid = grids["left"]
    ReachableGrid(grid.occupancy, grid.origin, grid.resolution, grid.stage, grid.foot, "0123456789abcdef",
                  grid.generator_version).save(path)
    with pytest.raises(GridError, match="regenerate"):
        load_grids(path=path)


def test_missing_grid_file_names_the_command(monkeypatch, tmp_path):
    from wbc_kick.model import files as paths

    (tmp_path / "nao").mkdir()
    (tmp_path / "nao" / "nao.urdf").write_bytes(paths.model_file("nao.urdf").read_bytes())
    monkeypatch.setenv(paths.MODELS_ENV, str(tmp_path))
    assert not grid_file("kinematic", "left").exists()
    with pytest.raises(GridError, match="wbc-kick reachable generate"):
        load_grids("kinematic")
