"""Plans whose retraction is aimed: the hit line the kick model says reaches the request.

Without a kick model (or with ``KickConfig.aim_in_planning`` off) a plan is the reference plan of
the request (:func:`~wbc_kick.reach.planner.plan_for_foot`). With one, the request's direction is
first turned by :func:`~wbc_kick.reach.aim.planning_turn` and the plan is made for the turned line,
so the toe waits at a retraction point on the line it will swing along; the plan keeps the
request itself, which the aim at the start of the execution corrects against again from the toe's
real place. The turn (two aims, ~10 ms) is kept while the ball stays within :data:`TURN_REUSE`
of where it was found: a camera estimate replans every millimetre, and a turn moves by a
fraction of a degree over a centimetre. The turn is kept whichever grid the next plan is made in:
a straight swing (:class:`~wbc_kick.control.kick_grids.SwingGridChoice`) is planned right after the
plan with the turned-in cells, and so aimed with the turn its line has there, where p_r lies on
the line. Found anew in the grid without them, from a p_r beside the line, the turn left nominal
seeds 1 and 2 farther off (p90 6.87° → 7.34° and 6.28° → 7.31°, 1 fall; session 18).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.geometry import direction_degrees, direction_vector
from wbc_kick.reach.aim import planning_turn
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.kick_model import KickModel
from wbc_kick.reach.planner import KickPlan, plan_for_foot
from wbc_kick.reach.request import KickRequest

#: A planning turn is reused while the ball is within this distance of where it was found [m].
TURN_REUSE = 0.01


class AimedPlanner:
    """Makes the controller's plans (no path search: it runs in the control loop).

    Args:
        config: the kick's settings (δ, planarity, toe lift, follow-through, ``aim_in_planning``).
        foot: the kicking foot.
        ball_radius: [m].
        kick_model: the model that aims, or None (reference plans only).
    """

    def __init__(self, config: KickConfig, foot: str, ball_radius: float, kick_model: KickModel | None) -> None:
        self.config = config
        self.foot = foot
        self.ball_radius = ball_radius
        self.kick_model = kick_model if config.aim_in_planning else None
        self._turn: tuple[FloatArray, FloatArray, float] | None = None
        #: The last plan's turn of the request's direction [deg] (0 without one).
        self.turn_deg = 0.0

    def reference(self, request: KickRequest, grid: ReachableGrid) -> KickPlan:
        """The request's own plan."""
        c = self.config
        return plan_for_foot(request, self.foot, grid, self.ball_radius, c.delta, c.planar, with_path=False,
                             toe_lift=c.toe_lift)

    def __call__(self, request: KickRequest, grid: ReachableGrid) -> KickPlan:
        """The plan for ``request`` in ``grid``: aimed when a model is given and the aimed plan is
        reachable with ĝ(p_r) ≥ ``g_hat_min``, else the reference plan."""
        plan = self.reference(request, grid)
        self.turn_deg = 0.0
        if self.kick_model is None or not plan.reachable:
            return plan
        turn = self._turn_for(request, plan, grid)
        if turn == 0.0:
            return plan
        direction = direction_vector(direction_degrees(request.direction) + turn)
        aimed = self.reference(KickRequest(request.ball_position, direction, request.foot), grid)
        if not aimed.reachable or aimed.retraction.g_hat < self.config.g_hat_min:
            return plan
        self.turn_deg = turn
        return dataclasses.replace(aimed, request=request)

    def _turn_for(self, request: KickRequest, plan: KickPlan, grid: ReachableGrid) -> float:
        ball = np.asarray(request.ball_position, dtype=float)
        kept = self._turn
        if kept is not None and np.array_equal(kept[1], request.direction) \
                and float(np.linalg.norm(ball - kept[0])) <= TURN_REUSE:
            return kept[2]
        assert self.kick_model is not None
        c = self.config
        turn = planning_turn(self.kick_model, request, plan.retraction.point, self.foot, self.ball_radius, grid,
                             c.follow_through, c.toe_lift)
        self._turn = (ball, np.array(request.direction, dtype=float), turn)
        return turn
