"""The kicking sole's yaw target: along the hit direction, or the yaw a turned-in cell needs.

The toe is round, so the ball's direction does not depend on the sole's yaw, and a small yaw along
v_h (clipped to ``max_foot_yaw``) keeps the swing clear of the support foot for most kicks. In
front of the support foot's toe, though, a straight foot's heel hits the support foot: stage 1
reaches those cells only with the sole turned in and stores that yaw in the grid's
``required_yaw`` (:mod:`~wbc_kick.reach.kinematic_grid`). A kick whose foot target p_f lies in such a
cell turns the sole to it, as stage 2 verified it. Kicks plan in those cells only with
``KickConfig.turned_in_cells``; otherwise their grids carry none and the yaw always follows v_h.
"""

from __future__ import annotations

import math

import numpy as np

from wbc_kick.geometry import direction_degrees
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.request import KickGeometry


class FootYawTarget:
    """Yaw target [rad] of the kicking sole in Σ_sup, looked up once per swing geometry.

    Args:
        max_foot_yaw: largest yaw along v_h [rad] outside turned-in cells.
    """

    def __init__(self, max_foot_yaw: float) -> None:
        self.max_foot_yaw = max_foot_yaw
        self._key: tuple[ReachableGrid, KickGeometry] | None = None
        self._required: float | None = None

    def required_yaw(self, grid: ReachableGrid, point: np.ndarray) -> float | None:
        """The yaw [rad] the reachable cell nearest ``point`` [m] (within a cell diagonal) needs, if any."""
        if grid.required_yaw is None:
            return None
        cell = grid.nearest_reachable(point, grid.resolution * math.sqrt(3.0))
        yaw = math.nan if cell is None else float(grid.required_yaw[cell])
        return None if math.isnan(yaw) else yaw

    def __call__(self, grid: ReachableGrid, geometry: KickGeometry) -> float:
        """The target for a swing to ``geometry`` (p_f, v_h) in ``grid``."""
        key = self._key
        if key is None or key[0] is not grid or key[1] is not geometry:
            self._key = (grid, geometry)
            self._required = self.required_yaw(grid, geometry.foot_target)
        if self._required is not None:
            return self._required
        limit = self.max_foot_yaw
        return float(np.clip(math.radians(direction_degrees(geometry.hit_direction)), -limit, limit))
