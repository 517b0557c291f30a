"""The kick plan of the last tick, kept while the request has not moved.

Planning (:func:`~wbc_kick.reach.planner.plan_for_foot`: eqs 1–3, the f_δ argmax over the grid,
the connectivity check) is the dearest step of a tick after the QP (≈ 120 µs of ≈ 1.5 ms). A ball
at rest is seen a few µm apart from tick to tick (the support sole sways under Σ_sup), so replanning
every tick mostly recomputes the same plan. :class:`PlanMemo` keeps it while the ball estimate stays
within ``tolerance`` [m] of the position it was planned for, the direction is the same and the
grid is the same object; a moving or re-estimated ball, a new direction or a masked grid replans.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.planner import KickPlan
from wbc_kick.reach.request import KickRequest


class PlanMemo:
    """The last plan per grid, reused while the request stays within ``tolerance`` [m] (0: never)."""

    def __init__(self, tolerance: float) -> None:
        self.tolerance = tolerance
        self._plans: dict[int, tuple[KickRequest, KickPlan]] = {}
        #: Plans computed and plans reused (for profiles and tests).
        self.computed = 0
        self.reused = 0

    def plan(self, request: KickRequest, grid: ReachableGrid,
             make: Callable[[KickRequest, ReachableGrid], KickPlan]) -> KickPlan:
        """``make(request, grid)``, or the plan kept for ``grid`` when its request was this one
        within the tolerance."""
        kept = self._plans.get(id(grid))
        if kept is not None and self.tolerance > 0.0:
            old, plan = kept
            moved = float(np.linalg.norm(request.ball_position - old.ball_position))
            if (moved <= self.tolerance and request.foot == old.foot
                    and np.array_equal(request.direction, old.direction)):
                self.reused += 1
                return plan
        plan = make(request, grid)
        self.computed += 1
        self._plans[id(grid)] = (request, plan)
        return plan
