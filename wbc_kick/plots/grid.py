"""Figures of the reachable space (paper Figs. 3 and 4), drawn on ``matplotlib.figure.Figure``.

No pyplot: figures are created directly and rendered by the file-format backend on ``savefig``,
so nothing touches matplotlib's global figure manager or backend choice.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from wbc_kick.errors import ConfigError
from wbc_kick.paths import FIGURE_SUFFIXES
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.request import KickGeometry
from wbc_kick.reach.retraction import RetractionResult


def plot_reachable_3d(grid: ReachableGrid, ax: Any | None = None) -> Any:
    """Scatter the reachable cell centres in 3-D [m] (like Fig. 3); returns the 3-D axes."""
    if ax is None:
        ax = Figure(figsize=(6, 5)).add_subplot(projection="3d")
    points = grid.reachable_points
    if grid.reachable_count:
        # Colour by height so the layers stay readable in a flat image.
        ax.scatter(points[:, 0], points[:, 1], points[:, 2], c=points[:, 2], cmap="viridis", s=4, depthshade=True)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"reachable space, {grid.foot} foot ({grid.stage}, {grid.reachable_count} cells)")
    return ax


def _layer(grid: ReachableGrid, height: float) -> int:
    return min(grid.shape[2] - 1, max(0, grid.rounded_index(0.0, 0.0, float(height))[2]))


def plot_reachable_slice(
    grid: ReachableGrid,
    height: float,
    geometry: KickGeometry | None = None,
    retraction: RetractionResult | None = None,
    ax: Axes | None = None,
) -> Axes:
    """The xy-layer of cells nearest ``height`` [m] (like Fig. 4, left).

    Reachable cells are blue; p_f is a red dot with the requested direction v_h as an arrow, p_h a
    red cross, the retraction point p_r a red square, and the resulting foot motion v_f = p_f − p_r
    a dashed line.
    """
    if ax is None:
        ax = Figure(figsize=(6, 5)).add_subplot()
    layer = _layer(grid, height)
    res = grid.resolution
    (x0, x1), (y0, y1) = grid.bounds[0], grid.bounds[1]
    ax.imshow(
        grid.occupancy[:, :, layer].T,
        origin="lower",
        extent=(x0 - res / 2, x1 + res / 2, y0 - res / 2, y1 + res / 2),
        cmap="Blues",
        vmin=0,
        vmax=1.6,
        interpolation="nearest",
    )
    if geometry is not None:
        p_f, p_h, v_h = geometry.foot_target, geometry.hitting_spot, geometry.hit_direction
        arrow = 0.25 * float(max(x1 - x0, y1 - y0, res))
        ax.plot(p_f[0], p_f[1], "o", color="red", label="p_f")
        ax.plot(p_h[0], p_h[1], "x", color="red", label="p_h")
        ax.annotate(
            "",
            xy=(p_f[0] + arrow * v_h[0], p_f[1] + arrow * v_h[1]),
            xytext=(p_f[0], p_f[1]),
            arrowprops={"arrowstyle": "->", "color": "red", "lw": 1.5},
        )
    if retraction is not None and retraction.reachable:
        p_r = retraction.point
        label = f"p_r (ĝ={retraction.g_hat:.3f})"
        ax.plot(p_r[0], p_r[1], "s", color="red", fillstyle="none", markersize=9, label=label)
        if geometry is not None:
            p_f = geometry.foot_target
            ax.plot([p_r[0], p_f[0]], [p_r[1], p_f[1]], "--", color="red", lw=1, label="v_f")
    z = float(grid.origin[2] + layer * res)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(f"layer k={layer}, z = {z:.3f} m")
    if geometry is not None or (retraction is not None and retraction.reachable):
        ax.legend(loc="best", fontsize="small")
    return ax


def save_reachable_figure(
    grid: ReachableGrid,
    path: str | os.PathLike[str],
    geometry: KickGeometry | None = None,
    retraction: RetractionResult | None = None,
    height: float | None = None,
) -> Path:
    """Write a 2-panel figure (3-D grid | xy slice) to ``path`` (.png, .svg or .pdf).

    The slice height defaults to p_f's height, else p_r's, else the layer with most reachable cells.
    """
    target = Path(path)
    if target.suffix.lower() not in FIGURE_SUFFIXES:
        raise ConfigError(
            f"figure file type {target.suffix!r} is not supported; use one of {', '.join(FIGURE_SUFFIXES)}"
        )
    if height is None:
        if geometry is not None:
            height = float(geometry.foot_target[2])
        elif retraction is not None and retraction.reachable:
            height = float(retraction.point[2])
        else:
            fullest = int(np.argmax(grid.occupancy.sum(axis=(0, 1))))
            height = float(grid.origin[2] + fullest * grid.resolution)
    figure = Figure(figsize=(12, 5), layout="constrained")
    plot_reachable_3d(grid, figure.add_subplot(1, 2, 1, projection="3d"))
    plot_reachable_slice(grid, height, geometry, retraction, figure.add_subplot(1, 2, 2))
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=120)
    return target
