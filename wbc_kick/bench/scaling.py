"""Scaling studies: argmax time against grid resolution, tick time against active rows and IPOPT's cap."""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import formulations
from wbc_kick.bench.replay import RecordedTick, TickStats, median_iterations, replay
from wbc_kick.bench.setup import CASADI_ITERATION_CAPS, GRID_RESOLUTIONS_MM
from wbc_kick.errors import ConfigError
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.retraction import DEFAULT_DELTA, retraction_point
from wbc_kick.stats import finite_median, percentiles_us

# ------------------------------------------------------------------ scaling


def resample_grid(grid: ReachableGrid, resolution: float) -> ReachableGrid:
    """``grid`` at another ``resolution`` [m], an integer multiple or fraction of its own.

    Coarser: a cell is reachable if any fine cell inside it is (the box is padded to whole
    blocks). Finer: every sub-cell takes its cell's occupancy. The box keeps its lower corner.
    """
    ratio = resolution / grid.resolution
    corner = grid.origin - 0.5 * grid.resolution
    if ratio >= 1.0 and abs(ratio - round(ratio)) < 1e-9:
        factor = round(ratio)
        padded_shape = [-(-n // factor) * factor for n in grid.shape]
        padded = np.zeros(padded_shape, dtype=bool)
        padded[: grid.shape[0], : grid.shape[1], : grid.shape[2]] = grid.occupancy
        nx, ny, nz = (n // factor for n in padded_shape)
        occupancy = np.asarray(padded.reshape(nx, factor, ny, factor, nz, factor).any(axis=(1, 3, 5)), dtype=bool)
    elif ratio < 1.0 and abs(1.0 / ratio - round(1.0 / ratio)) < 1e-9:
        factor = round(1.0 / ratio)
        occupancy = np.repeat(np.repeat(np.repeat(grid.occupancy, factor, 0), factor, 1), factor, 2)
    else:
        raise ConfigError(f"resolution {resolution * 1e3:g} mm is not an integer multiple or fraction of the "
                          f"grid's {grid.resolution * 1e3:g} mm")
    meta = {**grid.meta, "resampled_from_m": grid.resolution}
    return ReachableGrid(occupancy, corner + 0.5 * resolution, resolution, grid.stage, grid.foot, grid.model_hash,
                         grid.generator_version, meta=meta)


def argmax_scaling(queries: int, resolutions_mm: Sequence[float] = GRID_RESOLUTIONS_MM,
                   seed: int = 0) -> list[dict[str, Any]]:
    """Time of ``retraction_point`` (eq 7) per grid resolution, planar and 3-D, on the same requests.

    The requests are toe targets at reachable cells of the committed grid (plus noise) with
    directions within ±60° of ahead; ``fdelta_loss_median`` is f_δ at the finest grid's argmax
    minus f_δ at this grid's (what the coarser grid costs the kick).
    """
    from wbc_kick.reach.planner import load_grids

    base = load_grids()["left"]
    rng = np.random.default_rng(seed)
    points = base.reachable_points
    targets = points[rng.integers(0, len(points), queries)] + rng.normal(0.0, 0.003, (queries, 3))
    angles = rng.uniform(-math.pi / 3, math.pi / 3, queries)
    directions = np.stack([np.cos(angles), np.sin(angles), np.zeros(queries)], axis=1)
    grids = {mm: resample_grid(base, mm * 1e-3) for mm in resolutions_mm}
    finest = grids[min(resolutions_mm)]
    best = [float(retraction_point(finest, p, v, DEFAULT_DELTA, float(p[2])).f_delta)
            for p, v in zip(targets, directions, strict=True)]
    rows = []
    for mm, grid in grids.items():
        _ = grid.quadratic_features, grid.z_slices  # one-off caches, not part of a query
        for planar in (True, False):
            times, values = [], []
            for p, v in zip(targets, directions, strict=True):
                height = float(p[2]) if planar else None
                start = time.perf_counter()
                result = retraction_point(grid, p, v, DEFAULT_DELTA, height)
                times.append(time.perf_counter() - start)
                values.append(result.f_delta)
            row: dict[str, Any] = {"resolution_mm": mm, "planar": planar, "cells": grid.reachable_count,
                                   "queries": queries}
            row.update({f"argmax_us_{k}": v for k, v in percentiles_us(times).items()})
            if planar:
                losses = np.array(best) - np.array(values)
                finite = losses[np.isfinite(losses)]
                row["fdelta_loss_median"] = float(np.median(finite)) if finite.size else None
            rows.append(row)
    return rows


def active_constraint_scaling(stats: dict[str, TickStats]) -> list[dict[str, Any]]:
    """Replay tick time [µs] per formulation and number of active rows at the recorded solution."""
    rows = []
    for name, s in stats.items():
        active = np.asarray(s.active)
        ticks = np.asarray(s.tick_s)
        for count in sorted(set(active.tolist())):
            chosen = ticks[active == count]
            rows.append({"formulation": name, "active_rows": int(count), "ticks": int(chosen.size),
                         "tick_us_p50": float(np.median(chosen)) * 1e6,
                         "tick_us_p90": float(np.percentile(chosen, 90)) * 1e6})
    return rows


def casadi_scaling(kicks: Sequence[Sequence[RecordedTick]], caps: Sequence[int] = CASADI_ITERATION_CAPS,
                   advance: Callable[[int], object] = lambda n: None) -> list[dict[str, Any]] | str:
    """casadi tick time and status per IPOPT iteration cap on the replayed ticks (or why not)."""
    rows = []
    for cap in caps:
        try:
            formulation = formulations.create("casadi", max_iter=cap)
        except Exception as exc:  # unavailable, or a formulation without this setting
            return f"casadi scaling skipped: {exc}"
        stats = replay({"casadi": formulation}, kicks)["casadi"]
        advance(1)
        statuses = Counter(stats.statuses)
        rows.append({"max_iter": cap, "ticks": len(stats.tick_s), **{f"tick_us_{k}": v for k, v in
                                                                     percentiles_us(stats.tick_s).items()},
                     "iterations_p50": median_iterations(stats.iterations), "solved": statuses.get("solved", 0),
                     "inaccurate": statuses.get("inaccurate", 0),
                     "max_iter_reached": statuses.get("max_iter", 0),
                     "fdelta_gap_median": finite_median(stats.fdelta_gap)})
    return rows
