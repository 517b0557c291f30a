"""The kick plan of the last tick, kept while the request has not moved.

Planning (:func:`~wbc_kick.reach.planner.plan_for_foot`: eqs 1–3, the f_δ argmax over the grid,
the connectivity check) is the dearest step of a tick after the QP (≈ 120 µs of ≈ 1.5 ms). A ball
at rest is seen a few µm apart from tick to tick (the support sole sways under Σ_sup), so replanning
every tick mostly recomputes the same plan. :class:`PlanMemo` keeps it while the ball estimate stays
within ``tolerance`` [m] of the position it was planned for, the direction is the same and the
grid and the planner are the same objects; a moving or re-estimated ball, a new direction or a
masked grid replans.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.planner import KickPlan
from wbc_kick.reach.request import KickRequest


class PlanMemo:
    """The last plan per grid and planner, reused while the request stays within ``tolerance`` [m]
    (0: never)."""

    def __init__(self, tolerance: float) -> None:
        self.tolerance = tolerance
        self._plans: dict[tuple[int, int], tuple[FloatArray, list[float], str, KickPlan]] = {}
        #: Plans computed and plans reused (for profiles and tests).
        self.computed = 0
        self.reused = 0

    def plan(self, position: FloatArray, direction: FloatArray, foot: str, grid: ReachableGrid,
             make: Callable[[KickRequest, ReachableGrid], KickPlan]) -> KickPlan:
        """``make(KickRequest(position, direction, foot), grid)``, or the plan kept for ``grid`` when
        it was made by this planner (a bound method counts as its function) for this direction and
        foot and a ball within the tolerance of ``position`` [m]. The request is built, and
        validated (:class:`~wbc_kick.errors.InvalidRequestError`), only when a plan is made: a kept
        plan's ball is within the tolerance of a validated one and not below the ground."""
        key = (id(grid), id(getattr(make, "__func__", make)))
        kept = self._plans.get(key)
        if kept is not None and self.tolerance > 0.0:
            old_position, old_direction, old_foot, plan = kept
            # Floats, not numpy: on 3-vectors np.linalg.norm and np.array_equal cost ~8 µs each here.
            dx, dy, dz = (position - old_position).tolist()
            moved = math.sqrt(dx * dx + dy * dy + dz * dz)
            if (moved <= self.tolerance and position[2] >= 0.0 and foot == old_foot
                    and np.asarray(direction, dtype=float).tolist() == old_direction):
                self.reused += 1
                return plan
        request = KickRequest(position, direction, foot)
        plan = make(request, grid)
        self.computed += 1
        self._plans[key] = (request.ball_position, np.asarray(direction, dtype=float).tolist(), foot, plan)
        return plan
