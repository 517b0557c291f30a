"""The execution's toe route (paper §II.A): from where the retraction ended, through the reachable
grid to p_f, and on through the ball along v_h.
"""

from __future__ import annotations

import math

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.toe_route import ToeRoute
from wbc_kick.control.wrapup import TOE_ABOVE_SOLE
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_path import pull_string, shortest_path
from wbc_kick.reach.request import KickGeometry


def grid_route(grid: ReachableGrid, start: FloatArray, goal: FloatArray, tail: FloatArray,
               clearance: float) -> FloatArray:
    """Toe route points [m] from ``start`` to ``goal`` through the reachable grid, pulled taut,
    on through the points ``tail``, kept ``clearance`` [m] (sole over the floor) above the floor."""
    path = shortest_path(grid, start, goal)
    middle = [*path.waypoints[1:-1]] if path.reachable else []
    pts = np.vstack([pull_string(grid, np.array([start, *middle, goal])), np.atleast_2d(tail)])
    pts[:, 2] = np.maximum(pts[:, 2], TOE_ABOVE_SOLE + clearance)
    return pts


def approach_point(grid: ReachableGrid, toe: FloatArray, p_f: FloatArray, v_h: FloatArray,
                   approach_distance: float) -> FloatArray:
    """p_f − d v_h for the longest d ≤ ``approach_distance`` [m] whose point is within a cell
    diagonal of a reachable cell and not ahead of the toe along v_h; p_f itself if none is."""
    near = grid.resolution * math.sqrt(3.0)
    for d in np.linspace(approach_distance, 0.0, 6)[:-1]:
        point = p_f - d * v_h
        if float((point - toe) @ v_h) >= 0.0 and grid.nearest_reachable(point, near) is not None:
            return point
    return p_f


def execution_route(grid: ReachableGrid, toe: FloatArray, geometry: KickGeometry, config: KickConfig,
                    shorten_follow_through: bool = False) -> ToeRoute:
    """The toe route of the execution, at ``execution_speed × power`` [m/s].

    The ball leaves along the line from the toe centre to the ball centre at contact, so the last
    stretch before p_f runs along v_h even when the retraction ended off that line. With
    ``shorten_follow_through`` (an obstacle masks the grid) the follow-through is cut back until
    its end is near a reachable cell, so it does not carry the foot into the obstacle either.
    """
    c = config
    p_f, v_h = geometry.foot_target, geometry.hit_direction
    approach = approach_point(grid, toe, p_f, v_h, c.approach_distance)
    follow = c.follow_through
    if shorten_follow_through:
        near = grid.resolution * math.sqrt(3.0)
        while follow > 0.0 and grid.nearest_reachable(p_f + v_h * follow, near) is None:
            follow = max(follow - 0.01, 0.0)
    points = grid_route(grid, toe, approach, np.array([p_f, p_f + v_h * follow]), c.clearance)
    return ToeRoute(points, c.execution_speed * c.power, c.execution_acceleration)
