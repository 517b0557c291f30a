"""Reachable-space figures are written without a display."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wbc_kick.errors import ConfigError
from wbc_kick.plots.grid import plot_reachable_3d, plot_reachable_slice, save_reachable_figure
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.request import KickRequest, kick_geometry
from wbc_kick.reach.retraction import retraction_point


def disc_grid() -> ReachableGrid:
    x, y, _ = np.meshgrid(np.arange(20), np.arange(20), np.arange(6), indexing="ij")
    return ReachableGrid(
        occupancy=(x - 10) ** 2 + (y - 10) ** 2 < 81,
        origin=np.array([-0.05, -0.1, 0.0]),
        resolution=0.01,
        stage="kinematic",
        foot="left",
        model_hash="test",
        generator_version="test",
    )


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_save_reachable_figure(tmp_path: Path, suffix: str) -> None:
    grid = disc_grid()
    geometry = kick_geometry(KickRequest.planar(0.12, 0.0, 20.0, 0.0325), 0.0325)
    retraction = retraction_point(grid, geometry.foot_target, geometry.hit_direction, planar_height=0.0325)
    assert retraction.reachable
    path = save_reachable_figure(grid, tmp_path / f"grid{suffix}", geometry, retraction)
    assert path.is_file() and path.stat().st_size > 1000
    if suffix == ".png":
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figure_without_annotations_and_empty_grid(tmp_path: Path) -> None:
    assert save_reachable_figure(disc_grid(), tmp_path / "plain.png").stat().st_size > 1000
    empty = ReachableGrid(np.zeros((3, 3, 3), dtype=bool), np.zeros(3), 0.01, "kinematic", "right", "t", "t")
    assert save_reachable_figure(empty, tmp_path / "empty.png").stat().st_size > 0


def test_axes_functions_return_axes() -> None:
    grid = disc_grid()
    assert plot_reachable_3d(grid).get_title().startswith("reachable space, left foot")
    assert plot_reachable_slice(grid, 0.03).get_title() == "layer k=3, z = 0.030 m"


def test_unsupported_suffix(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"figure file type '\.bmp' is not supported; use one of \.png, \.svg, \.pdf"):
        save_reachable_figure(disc_grid(), tmp_path / "grid.bmp")
