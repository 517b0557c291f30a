"""Plans aimed at planning time: the retraction planned for the line the kick model says reaches the request."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbc_kick.control.aimed_planning import TURN_REUSE, AimedPlanner
from wbc_kick.control.config import KickConfig
from wbc_kick.geometry import direction_degrees, direction_vector
from wbc_kick.reach.kick_model import fit_kick_model
from wbc_kick.reach.planner import load_grids
from wbc_kick.reach.request import KickRequest

RADIUS = 0.0325


@pytest.fixture(scope="module")
def grid():
    return load_grids("physical", turned_in=False)["left"]


def _turning_model(turn_deg: float):
    """A model in which the ball always leaves ``turn_deg`` to the left of v_h, over a wide domain."""
    rng = np.random.default_rng(0)
    n = 120
    x = np.column_stack([rng.uniform(-1.2, 1.2, n), rng.uniform(-0.08, 0.08, n), rng.uniform(0.0, 0.25, n),
                         rng.uniform(0.0, 0.3, n), rng.uniform(-0.1, 0.3, n)])
    return fit_kick_model(x, np.full(n, turn_deg), training={"seed": 0})


def test_the_retraction_is_planned_for_the_aimed_line(grid):
    request = KickRequest(np.array([0.16, 0.10, RADIUS]), direction_vector(10.0), "left")
    config = KickConfig(aim_in_planning=True)
    reference = AimedPlanner(config, "left", RADIUS, None)(request, grid)
    planner = AimedPlanner(config, "left", RADIUS, _turning_model(5.0))
    plan = planner(request, grid)
    assert plan.reachable and reference.reachable
    assert plan.request is request  # the execution's aim corrects against the request itself
    # The ball leaves 5° left of v_h: v_h is planned 5° to the right of the request.
    assert planner.turn_deg == pytest.approx(-5.0, abs=0.6)
    assert direction_degrees(plan.geometry.hit_direction) == pytest.approx(10.0 + planner.turn_deg)
    # p_r moved with the line: it lies behind p_f along the aimed v_h, not the request's.
    behind = plan.geometry.foot_target - plan.retraction.point
    assert math.degrees(math.atan2(behind[1], behind[0])) == pytest.approx(10.0 + planner.turn_deg, abs=8.0)
    assert not np.allclose(plan.retraction.point, reference.retraction.point)


def test_the_turn_is_kept_while_the_ball_stays_and_off_means_the_reference(grid):
    model = _turning_model(5.0)
    planner = AimedPlanner(KickConfig(aim_in_planning=True), "left", RADIUS, model)
    request = KickRequest(np.array([0.16, 0.10, RADIUS]), direction_vector(10.0), "left")
    planner(request, grid)
    first = planner._turn
    nearby = KickRequest(request.ball_position + np.array([0.5 * TURN_REUSE, 0.0, 0.0]), request.direction, "left")
    planner(nearby, grid)
    assert planner._turn is first  # reused, not searched again
    off = AimedPlanner(KickConfig(aim_in_planning=False), "left", RADIUS, model)
    plan = off(request, grid)
    assert off.turn_deg == 0.0 and direction_degrees(plan.geometry.hit_direction) == pytest.approx(10.0)
