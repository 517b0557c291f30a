"""The kicking sole's yaw target: along the hit direction, or the yaw a turned-in cell needs.

The toe is round, so the ball's direction does not depend on the sole's yaw, and a small yaw along
v_h keeps the swing clear of the support foot for most kicks: clipped to ``max_foot_yaw`` outward
(a yawed foot swings its heel towards the support leg) and to ``max_foot_yaw_in`` across the body
while p_f lies near the support foot (``inward_lateral``). There a straight foot moving diagonally
sweeps its inner side over the support foot's toe: the kicks of the nominal sets that fell were
balls in front of the support foot kicked 31–43° across, the kicking sole touching the support
sole. Farther out the larger inward limit tipped balls outside the kicking foot kicked across
over, so it holds only near the support foot (``KickConfig.max_foot_yaw_in``). In
front of the support foot's toe, though, a straight foot's heel hits the support foot: stage 1
reaches those cells only with the sole turned in and stores that yaw in the grid's
``required_yaw`` (:mod:`~wbc_kick.reach.kinematic_grid`). A kick whose foot target p_f lies in such a
cell turns the sole to it, as stage 2 verified it. ``KickConfig.turned_in_cells`` kicks such a p_f;
by default (``turned_in_swing``) the retraction and swing may pass those cells on the way to a p_f
outside them, with the yaw of that p_f, and only a request no foot reaches without them is kicked
in them (``turned_in_fallback``). A swing whose yaw does not turn the toe in (:func:`turns_in`) keeps
out of them: there its heel lies on the support foot's toe. The three kicks of the nominal sets that
fell (far balls in front of the kicking foot kicked 24–45° outward) had their retraction point in
such a cell with the sole turned 0.1 rad out; the real foot stopped 4 cm short against the support
foot, and the swing from there stubbed the floor.

A kick across the body of a ball outside the kicking foot is the opposite case: its p_f lies far
out (more than ``far_lateral`` from the support sole's axis) and the swing must come from farther
out still, where a straight foot cannot follow, the knee straight and the ankle roll at its limit
(the retraction stalled 5–11 cm short of p_r, and the swing swept sideways into the ball). The toe
turned out by ``far_yaw`` reaches 5 cm farther (``KickConfig.far_reach_yaw``); its heel swings
inward, where the support leg is far away.
"""

from __future__ import annotations

import math

import numpy as np

from wbc_kick.geometry import direction_degrees
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.kinematic_grid import TURN_IN_YAWS
from wbc_kick.reach.request import KickGeometry

#: A sole turned in by less than this [rad] is a straight foot for the turned-in cells: half the
#: smallest turn stage 1 tried on them (:data:`~wbc_kick.reach.kinematic_grid.TURN_IN_YAWS`).
STRAIGHT_FOOT_YAW = TURN_IN_YAWS[0] / 2


def turns_in(yaw: float, foot: str) -> bool:
    """Whether the kicking sole's yaw [rad, Σ_sup] turns ``foot``'s toe towards the support foot by at
    least :data:`STRAIGHT_FOOT_YAW` (the left foot turns in with a negative yaw)."""
    return (-yaw if foot == "left" else yaw) >= STRAIGHT_FOOT_YAW


def required_yaw(grid: ReachableGrid, point: np.ndarray) -> float | None:
    """The yaw [rad] the reachable cell nearest ``point`` [m] (within a cell diagonal) needs: a
    turned-in cell's; None for any other cell, or none near."""
    if grid.required_yaw is None:
        return None
    cell = grid.nearest_reachable(point, grid.resolution * math.sqrt(3.0))
    yaw = math.nan if cell is None else float(grid.required_yaw[cell])
    return None if math.isnan(yaw) else yaw


class FootYawTarget:
    """Yaw target [rad] of the kicking sole in Σ_sup, looked up once per swing geometry.

    Args:
        max_foot_yaw: largest yaw along v_h [rad] outside turned-in cells, turning the toe away from
            the support foot (outward: the heel then swings towards the support leg).
        max_foot_yaw_in: the same turning the toe towards the support foot (a kick across the
            body: the heel swings away from the support foot, and a straighter foot would sweep its
            inner side over the support foot's toe); None: ``max_foot_yaw``.
        foot: the kicking foot ("left": inward is a negative yaw).
        inward_lateral: ``max_foot_yaw_in`` holds while p_f lies at most this far [m] from the
            support sole's x axis towards the kicking side (Σ_sup); farther out, ``max_foot_yaw``.
        far_yaw: the yaw [rad] a kick across the body takes, the toe turned OUT (away from the
            support foot), while p_f lies more than ``far_lateral`` [m] from the support sole's x
            axis; 0: none.
    """

    def __init__(self, max_foot_yaw: float, max_foot_yaw_in: float | None = None, foot: str = "left",
                 inward_lateral: float = math.inf, far_yaw: float = 0.0, far_lateral: float = math.inf) -> None:
        inward = max_foot_yaw if max_foot_yaw_in is None else max_foot_yaw_in
        # (lowest, highest) yaw: the left foot turns in with a negative yaw, the right with a positive one
        self._limits = (-inward, max_foot_yaw) if foot == "left" else (-max_foot_yaw, inward)
        self._outer_limits = (-max_foot_yaw, max_foot_yaw)
        self._side = 1.0 if foot == "left" else -1.0
        self._inward_lateral = inward_lateral
        self._far_yaw, self._far_lateral = far_yaw, far_lateral
        self._key: tuple[ReachableGrid, KickGeometry] | None = None
        self._required: float | None = None

    def __call__(self, grid: ReachableGrid, geometry: KickGeometry) -> float:
        """The target for a swing to ``geometry`` (p_f, v_h) in ``grid``."""
        key = self._key
        if key is None or key[0] is not grid or key[1] is not geometry:
            self._key = (grid, geometry)
            self._required = required_yaw(grid, geometry.foot_target)
        if self._required is not None:
            return self._required
        lateral = self._side * float(geometry.foot_target[1])
        yaw = math.radians(direction_degrees(geometry.hit_direction))
        if self._far_yaw and lateral > self._far_lateral and self._side * yaw < 0.0:
            return self._side * self._far_yaw  # across the body from far out: the toe turned out
        lowest, highest = self._limits if lateral <= self._inward_lateral else self._outer_limits
        return float(np.clip(yaw, lowest, highest))
