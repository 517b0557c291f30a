"""The execution's toe route (paper §II.A): from where the retraction ended, through the reachable
grid to p_f, and on through the ball along v_h; and its lean across the body.
"""

from __future__ import annotations

import math

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.foot_yaw import required_yaw
from wbc_kick.control.toe_route import ToeRoute
from wbc_kick.control.wrapup import TOE_ABOVE_SOLE
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_path import line_in_grid, pull_string, shortest_path
from wbc_kick.reach.request import KickGeometry


def grid_route(grid: ReachableGrid, start: FloatArray, goal: FloatArray, tail: FloatArray,
               clearance: float) -> FloatArray:
    """Toe route points [m] from ``start`` to ``goal`` through the reachable grid, pulled taut,
    on through the points ``tail``, kept ``clearance`` [m] (sole over the floor) above the floor.

    Where the straight line from ``start`` to ``goal`` stays in passable cells, the pulled path is
    that line whatever the grid path was (pull_string tries the farthest point first), so the
    shortest path is not searched: Dijkstra over the ~10k cells took 1–2 ms, on the tick the swing
    starts."""
    if line_in_grid(grid, start, goal, passable=True):
        taut = np.array([start, goal])
    else:
        path = shortest_path(grid, start, goal)
        middle = [*path.waypoints[1:-1]] if path.reachable else []
        taut = pull_string(grid, np.array([start, *middle, goal]))
    pts = np.vstack([taut, np.atleast_2d(tail)])
    pts[:, 2] = np.maximum(pts[:, 2], TOE_ABOVE_SOLE + clearance)
    return pts


def approach_point(grid: ReachableGrid, toe: FloatArray, p_f: FloatArray, v_h: FloatArray,
                   approach_distance: float) -> FloatArray:
    """p_f − d v_h for the longest d ≤ ``approach_distance`` [m] whose point is within a cell
    diagonal of a reachable cell and not ahead of the toe along v_h; p_f itself if none is."""
    near = grid.resolution * math.sqrt(3.0)
    for d in np.linspace(approach_distance, 0.0, 6)[:-1]:
        point = p_f - d * v_h
        if float((point - toe) @ v_h) < 0.0:
            continue
        # A point in a reachable cell is within half a diagonal of its centre: no search needed.
        if grid.contains(point) or grid.nearest_reachable(point, near) is not None:
            return point
    return p_f


def turned_in_across(grid: ReachableGrid, geometry: KickGeometry, foot: str) -> bool:
    """Whether the swing to ``geometry`` runs across the body (v_h towards the support foot) to a p_f
    whose nearest reachable cell is a turned-in one (:func:`~wbc_kick.control.foot_yaw.required_yaw`)."""
    if (1.0 if foot == "left" else -1.0) * float(geometry.hit_direction[1]) >= 0.0:
        return False
    return required_yaw(grid, geometry.foot_target) is not None


def execution_route(grid: ReachableGrid, toe: FloatArray, geometry: KickGeometry, config: KickConfig,
                    shorten_follow_through: bool = False, foot: str = "left",
                    turned_in_cells: ReachableGrid | None = None) -> ToeRoute:
    """The toe route of the execution, at ``execution_speed × power`` [m/s].

    The ball leaves along the line from the toe centre to the ball centre at contact, so the last
    stretch before p_f runs along v_h even when the retraction ended off that line. With
    ``shorten_follow_through`` (an obstacle masks the grid) the follow-through is cut back until
    its end is near a reachable cell, so it does not carry the foot into the obstacle either.

    With ``turned_in_cells`` (:func:`~wbc_kick.reach.planner.turned_in_only` of ``grid``; passed with
    ``KickConfig.turned_in_cells`` and for a ``turned_in_fallback`` kick), a swing of ``foot`` across
    the body to a turned-in p_f (:func:`turned_in_across`) passes within millimetres of the support
    foot's toe, and past p_f v_h runs towards it: it runs at ``turned_in_power`` of the speed, and
    with ``turned_in_follow_through`` the support foot is its obstacle: the follow-through ends near
    a turned-in cell (beyond them lie a straight foot's cells).
    """
    c = config
    p_f, v_h = geometry.foot_target, geometry.hit_direction
    across = turned_in_cells is not None and turned_in_across(grid, geometry, foot)
    cells = turned_in_cells if turned_in_cells is not None and across and c.turned_in_follow_through else grid
    approach = approach_point(grid, toe, p_f, v_h, c.approach_distance)
    follow = c.follow_through
    if shorten_follow_through or cells is not grid:
        near = grid.resolution * math.sqrt(3.0)
        while follow > 0.0 and cells.nearest_reachable(p_f + v_h * follow, near) is None:
            follow = max(follow - 0.01, 0.0)
    points = grid_route(grid, toe, approach, np.array([p_f, p_f + v_h * follow]), c.clearance)
    speed = c.execution_speed * c.power * (c.turned_in_power if across else 1.0)
    return ToeRoute(points, speed, c.execution_acceleration)


def across_lean(hit_direction: FloatArray, foot: str, lean: float) -> FloatArray:
    """The execution's CoM-target shift (x, y) [m] in Σ_sup towards the kicking ``foot``: ``lean`` [m] at
    45° across the body, in proportion to v_h's component towards the support foot (0 for a swing that
    does not cross; ``KickConfig.across_lean``)."""
    side = 1.0 if foot == "left" else -1.0  # the kicking foot's side of the support sole (Σ_sup y)
    across = max(0.0, -side * float(hit_direction[1]))
    return np.array([0.0, side * lean * across / math.sin(math.pi / 4)])
