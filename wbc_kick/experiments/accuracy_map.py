"""An accuracy map: success, direction error and the predicted precision ĝ(p_r) over ball
positions × directions (every request is run; those no foot reaches end ``unreachable``)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.experiments.sweep import Row, grid_setups, run_sweep
from wbc_kick.session.setup import KickSetup

#: Default map: balls in the stand frame, in front of both feet [m]; directions [deg].
MAP_BALLS = tuple((x, y) for x in (0.15, 0.19) for y in np.round(np.arange(-0.10, 0.101, 0.025), 3).tolist())
MAP_DIRECTIONS = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
OUTCOME_CODE = {"kicked": 3, "missed": 2, "aborted": 1, "fell": 0}


def run_accuracy_map(balls: Sequence[tuple[float, float]] = MAP_BALLS, directions: Sequence[float] = MAP_DIRECTIONS,
                     base: KickSetup | None = None, jobs: int = 1, csv_path: Path | None = None,
                     progress: bool = True, resume: bool = False) -> dict[str, Any]:
    """Run balls × directions; ``{"balls", "directions", "rows", "summary"}`` (``csv_path``/``resume``:
    :func:`~wbc_kick.experiments.sweep.run_sweep`)."""
    base = base or KickSetup(foot="auto")
    rows = run_sweep(grid_setups(balls, directions, base), jobs=jobs, progress=progress, csv_path=csv_path,
                     resume=resume)
    kicked = [r for r in rows if r["outcome"] == "kicked"]
    summary = {"requests": len(rows), "kicked": len(kicked), "fell": sum(bool(r["fell"]) for r in rows),
               "aborted": sum(r["outcome"] == "aborted" for r in rows),
               "missed": sum(r["outcome"] == "missed" for r in rows),
               "direction_error_deg_median": _median([abs(r["direction_error_deg"]) for r in kicked])}
    return {"balls": [list(b) for b in balls], "directions": list(directions), "rows": rows, "summary": summary}


def _median(values: list[float]) -> float | None:
    return round(float(np.median(values)), 3) if values else None


def map_grids(report: dict[str, Any]) -> dict[str, np.ndarray]:
    """(balls × directions) arrays: outcome code (:data:`OUTCOME_CODE`), |direction error|
    [deg] (NaN unless kicked) and ĝ(p_r) (NaN where no retraction point was planned)."""
    balls = [tuple(b) for b in report["balls"]]
    directions = list(report["directions"])
    shape = (len(balls), len(directions))
    grids = {"outcome": np.full(shape, np.nan), "direction_error_deg": np.full(shape, np.nan),
             "g_hat": np.full(shape, np.nan)}
    for row in report["rows"]:
        i = balls.index((row["ball_x"], row["ball_y"]))
        j = directions.index(row["direction_deg"])
        grids["outcome"][i, j] = OUTCOME_CODE.get(row["outcome"], math.nan)
        if row["outcome"] == "kicked" and row["direction_error_deg"] is not None:
            grids["direction_error_deg"][i, j] = abs(row["direction_error_deg"])
        if row["g_hat"] is not None and math.isfinite(row["g_hat"]):
            grids["g_hat"][i, j] = row["g_hat"]
    return grids


def save_accuracy_map(report: dict[str, Any], path: Path) -> Path:
    """Three heatmaps side by side: outcome, |direction error| and ĝ(p_r)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    grids = map_grids(report)
    labels = [f"({x:.2f}, {y:+.3f})" for x, y in report["balls"]]
    fig = Figure(figsize=(13, 0.32 * len(labels) + 2.0), layout="constrained")
    axes = fig.subplots(1, 3, sharey=True)
    panels = (("outcome", "outcome (green kicked, orange missed, grey aborted, red fell)",
               ListedColormap(["#d62728", "#bbbbbb", "#ff7f0e", "#2ca02c"]), 0, 3),
              ("direction_error_deg", "|direction error| [deg] (kicked)", "viridis", 0, 20),
              ("g_hat", "ĝ(p_r), predicted precision", "magma", 0.9, 1.0))
    for ax, (key, title, cmap, low, high) in zip(axes, panels, strict=True):
        image = ax.imshow(grids[key], aspect="auto", cmap=cmap, vmin=low, vmax=high)
        ax.set_xticks(range(len(report["directions"])), [f"{d:+.0f}" for d in report["directions"]])
        ax.set_xlabel("requested direction [deg]")
        ax.set_title(title, fontsize=10)
        if key != "outcome":
            fig.colorbar(image, ax=ax, shrink=0.8)
    axes[0].set_yticks(range(len(labels)), labels, fontsize=8)
    axes[0].set_ylabel("ball (x, y) in the stand frame [m]")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def public(report: dict[str, Any]) -> dict[str, Any]:
    """The JSON of a map run: the summary, the axes and one row per request."""
    keep = ("ball_x", "ball_y", "direction_deg", "foot", "outcome", "abort_reason", "g_hat", "direction_error_deg",
            "lateral_deviation_max_m", "ball_speed_mps")
    rows: list[Row] = [{k: r.get(k) for k in keep} for r in report["rows"]]
    return {"summary": report["summary"], "balls": report["balls"], "directions": report["directions"],
            "requests": rows}
