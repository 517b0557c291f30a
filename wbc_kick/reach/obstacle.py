"""An obstacle standing on the floor (an opponent's leg): a vertical cylinder the kicking foot
must not touch. The planner masks the reachable cells whose foot would come near it, so the
retraction point, the execution path and the reachable-space rows all go around it."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from wbc_kick.errors import InvalidRequestError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.support import SupportPolygon, sole_footprint
from wbc_kick.reach.grid import ReachableGrid

#: Clearance kept between the kicking foot's outline (as commanded) and the obstacle [m]: the real
#: foot lags and sags up to about 2 cm off the commanded one during a swing (seen).
OBSTACLE_MARGIN = 0.03
#: An obstacle must stand at least this far from both feet at the start [m].
START_CLEARANCE = 0.005


@dataclass(frozen=True)
class Obstacle:
    """A vertical cylinder of ``radius`` [m] standing at (x, y) [m] on the floor."""

    x: float
    y: float
    radius: float

    def __post_init__(self) -> None:
        values = (self.x, self.y, self.radius)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values) or not (
                0.0 < self.radius <= 0.2):
            raise InvalidRequestError(f"obstacle must be finite x, y [m] and a radius in (0, 0.2] m, got {values}")


def mask_obstacle(grid: ReachableGrid, obstacle: Obstacle, margin: float = OBSTACLE_MARGIN) -> ReachableGrid:
    """A copy of ``grid`` (Σ_sup of the support foot; ``obstacle`` in the same frame) without
    the cells where the kicking sole's outline around its toe point, unyawed or turned by the
    cell's required yaw, would come within ``radius + margin`` of the obstacle's axis. The polygon
    rows' worst violation stands in for the distance outside the outline, which never exceeds it,
    so the mask errs on the safe side."""
    side = grid.foot
    outline = sole_footprint(side) - np.array([nd.TOE_CENTER_X, nd.TOE_CENTER_Y_LEFT * (1 if side == "left" else -1)])
    polygon = SupportPolygon.from_points(outline)
    # Every cell the toe may be in: the reachable ones and those it may pass (a stage-1 posture).
    cells = np.argwhere(grid.occupancy | grid.has_posture)
    toes = grid.origin[:2] + grid.resolution * cells[:, :2]
    relative = np.array([obstacle.x, obstacle.y]) - toes  # the obstacle in each cell's foot frame
    if grid.required_yaw is not None:  # a turned-in cell's foot is turned: rotate by −yaw (0 elsewhere)
        yaw = np.nan_to_num(grid.required_yaw[tuple(cells.T)].astype(float))
        cos, sin = np.cos(yaw), np.sin(yaw)
        relative = np.stack([cos * relative[:, 0] + sin * relative[:, 1],
                             cos * relative[:, 1] - sin * relative[:, 0]], axis=1)
    inside_by = (polygon.b[:, None] - polygon.A @ relative.T).min(axis=0)
    near = tuple(cells[inside_by > -(obstacle.radius + margin)].T)
    occupancy = grid.occupancy.copy()
    occupancy[near] = False
    postures = None
    if grid.postures is not None:  # a masked cell is no longer passable either
        postures = np.array(grid.postures)
        postures[near] = np.nan
    return replace(grid, occupancy=occupancy, postures=postures,
                   meta={**grid.meta, "obstacle": [obstacle.x, obstacle.y, obstacle.radius]})
