"""The paper's reference solver end to end: request → hitting spot → retraction point → path.

This is what the ``grid`` formulation tracks and what every formulation's optimality gap is
measured against. It never raises for an unreachable request: it returns a plan with
``reachable=False`` and a reason (it runs inside the control loop).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.errors import GridError, UnknownNameError
from wbc_kick.model.files import model_hash, models_dir
from wbc_kick.model.frames import stand_to_support
from wbc_kick.model.stance import FEET, other_foot
from wbc_kick.reach.grid import GRID_STAGES, ReachableGrid
from wbc_kick.reach.grid_path import ExecutionPath, no_path, shortest_path
from wbc_kick.reach.request import KickGeometry, KickRequest, kick_geometry
from wbc_kick.reach.retraction import DEFAULT_DELTA, MAX_RETRACTION_DISTANCE, RetractionResult, retraction_point


def grid_file(stage: str, foot: str) -> Path:
    """Path of the committed grid of ``stage`` for the kicking ``foot``."""
    if stage not in GRID_STAGES:
        raise UnknownNameError("grid stage", stage, GRID_STAGES)
    if foot not in FEET:
        raise UnknownNameError("foot", foot, FEET)
    return models_dir() / "nao" / "reachable" / f"{stage}_{foot}.npz"


def load_grids(stage: str = "kinematic", path: Path | None = None, foot: str | None = None,
               turned_in: bool = True) -> dict[str, ReachableGrid]:
    """Kicking foot → grid. ``path`` loads one file (its foot; the other foot is its mirror).
    ``turned_in=False`` drops the cells reached only with the sole turned in
    (:func:`without_turned_in`, what a kick plans in unless ``KickConfig.turned_in_cells``).

    Raises :class:`GridError` for a missing or corrupt file or one made for another model.
    """
    expected = model_hash()
    if path is not None:
        grid = ReachableGrid.load(path, expected_model_hash=expected)
        if foot is not None and grid.foot != foot:
            grid = grid.mirrored()
        grids = {grid.foot: grid, other_foot(grid.foot): grid.mirrored()}
    else:
        grids = {}
        for side in FEET:
            file = grid_file(stage, side)
            if not file.is_file():
                raise GridError(f"no {stage} grid for the {side} foot at {file}; "
                                f"generate it with `wbc-kick reachable generate --stage {stage} --foot {side}`")
            grids[side] = ReachableGrid.load(file, expected_model_hash=expected)
    return grids if turned_in else {side: without_turned_in(grid) for side, grid in grids.items()}


def without_turned_in(grid: ReachableGrid) -> ReachableGrid:
    """``grid`` without its turned-in cells (a finite ``required_yaw``): not reachable, no posture,
    so the toe does not pass them either. The other cells and arrays stay as they are."""
    if grid.required_yaw is None:
        return grid
    turned = np.isfinite(grid.required_yaw)
    postures = None if grid.postures is None else np.where(turned[..., None], np.nan, grid.postures)
    return replace(grid, occupancy=grid.occupancy & ~turned, postures=postures, required_yaw=None,
                   meta={**grid.meta, "turned_in_cells": "dropped"})


def turned_in_only(grid: ReachableGrid) -> ReachableGrid | None:
    """``grid``'s turned-in cells alone (stage 1 reached them only with the sole turned in),
    prepared; None when it has none."""
    if grid.required_yaw is None:
        return None
    return replace(grid, occupancy=grid.occupancy & np.isfinite(grid.required_yaw)).prepare()


@dataclass(frozen=True, eq=False)
class KickPlan:
    """A planned kick in Σ_sup of the support foot.

    Attributes:
        foot: kicking foot.
        request: the request, in Σ_sup.
        geometry: p_h, p_f, v_h (eqs 1–3).
        retraction: p_r and f_δ(p_r), ĝ(p_r) (eqs 4–7).
        path: shortest grid path p_r → p_f (§IV.B).
        reachable: whether p_f and p_r are reachable and connected.
        reason: why not, else None.
    """

    foot: str
    request: KickRequest
    geometry: KickGeometry
    retraction: RetractionResult
    path: ExecutionPath
    reachable: bool
    reason: str | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (metres, Σ_sup)."""
        def vec(v: Any) -> list[float] | None:
            arr = np.asarray(v, dtype=float)
            return None if not np.all(np.isfinite(arr)) else [round(float(x), 6) for x in arr]

        return {
            "foot": self.foot,
            "support_foot": other_foot(self.foot),
            "frame": f"support sole ({other_foot(self.foot)})",
            "ball_m": vec(self.request.ball_position),
            "direction": vec(self.request.direction),
            "hitting_spot_m": vec(self.geometry.hitting_spot),
            "foot_target_m": vec(self.geometry.foot_target),
            "retraction_point_m": vec(self.retraction.point),
            "f_delta": None if not math.isfinite(self.retraction.f_delta) else round(self.retraction.f_delta, 6),
            "g_hat": round(self.retraction.g_hat, 6),
            "reachable": self.reachable,
            "reason": self.reason,
            "path_length_m": None if not math.isfinite(self.path.length_m) else round(self.path.length_m, 6),
            "path_waypoints": len(self.path.waypoints),
        }


def plan_for_foot(request: KickRequest, foot: str, grid: ReachableGrid, ball_radius: float,
                  delta: float = DEFAULT_DELTA, planar: bool = True, with_path: bool = True,
                  toe_lift: float = 0.0) -> KickPlan:
    """Plan a kick with ``foot``; ``request`` is in Σ_sup of the other foot.

    The grid holds the toe centre, so f_δ is evaluated about p_f (the toe centre's place at
    contact), which lies on the hitting line through p_h along v_h. ``toe_lift`` [m] raises p_f
    above that line: the toe is a vertical cylinder, so while the lift is below its half height
    the ball still meets its side and is pushed horizontally, and the sole clears the floor by
    that much more. Without ``with_path`` the path is not searched (the control loop needs it
    only when execution starts); p_r and p_f must then lie in one connected component of the grid.
    """
    geometry = kick_geometry(request, ball_radius, toe_lift=toe_lift)
    target = geometry.foot_target
    height = float(target[2]) if planar else None
    retraction = retraction_point(grid, target, geometry.hit_direction, delta=delta, planar_height=height,
                                  max_distance=MAX_RETRACTION_DISTANCE)
    capture = grid.resolution * math.sqrt(3)
    # The goal cell, found once: it decides reachability here and is the path check's goal below.
    goal = grid.nearest_reachable(target, capture)
    if not grid.contains(target) and goal is None:
        return KickPlan(foot, request, geometry, retraction, no_path("goal outside reachable space"), False,
                        "unreachable: foot target outside the grid")
    if not retraction.reachable:
        return KickPlan(foot, request, geometry, retraction, no_path(str(retraction.reason)), False,
                        f"unreachable: {retraction.reason}")
    if not with_path:
        empty = no_path("not searched")
        # p_r is the centre of a reachable cell, so that cell is the nearest reachable one (every other
        # centre is at least a cell away): its index is the start without another search.
        start = retraction.index
        labels = grid.component_labels
        flat = grid.flat_index
        connected = start is not None and goal is not None and labels[flat[start]] == labels[flat[goal]]
        return KickPlan(foot, request, geometry, retraction, empty, connected,
                        None if connected else "unreachable: no path")
    path = shortest_path(grid, retraction.point, target)
    reason = None if path.reachable else f"unreachable: {path.reason}"
    return KickPlan(foot, request, geometry, retraction, path, path.reachable, reason)


def plan_kick(request: KickRequest, grids: Mapping[str, ReachableGrid], ball_radius: float,
              delta: float = DEFAULT_DELTA, planar: bool = True, toe_lift: float = 0.0) -> KickPlan:
    """Plan ``request``. With ``foot="auto"`` the request is in Σ_stand and the foot whose grid
    makes it reachable with the higher ĝ(p_r) is chosen; otherwise it is in Σ_sup."""
    if request.foot != "auto":
        return plan_for_foot(request, request.foot, grids[request.foot], ball_radius, delta, planar,
                             toe_lift=toe_lift)
    plans = []
    for foot in FEET:
        local = KickRequest(stand_to_support(request.ball_position, other_foot(foot)), request.direction, foot)
        plans.append(plan_for_foot(local, foot, grids[foot], ball_radius, delta, planar, toe_lift=toe_lift))
    return max(plans, key=lambda p: (p.reachable, p.retraction.g_hat))
