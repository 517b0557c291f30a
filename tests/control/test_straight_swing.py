"""A swing that does not turn the foot in keeps out of the turned-in cells (foot_yaw.turns_in)."""

from __future__ import annotations

import numpy as np
import pytest

from wbc_kick.control.foot_yaw import STRAIGHT_FOOT_YAW, turns_in
from wbc_kick.reach.planner import load_grids


@pytest.mark.parametrize(("yaw", "left", "right"), [
    (0.0, False, False), (0.1, False, True), (0.099, False, False), (-0.099, False, False),
    (-STRAIGHT_FOOT_YAW, True, False), (-0.4, True, False), (0.4, False, True)])
def test_a_foot_turns_in_from_half_the_smallest_turn_stage_1_tried(yaw, left, right):
    assert STRAIGHT_FOOT_YAW == pytest.approx(0.1)
    assert turns_in(yaw, "left") is left and turns_in(yaw, "right") is right


def test_a_far_ball_kicked_outward_retracts_outside_the_turned_in_cells():
    """The nominal sets' three falls: a far ball in front of the kicking foot kicked 41° outward.
    Its f_δ argmax lies in a turned-in cell (0.13, 0.06, 0.04), where the sole, turned 0.1 rad out,
    put its heel on the support foot's toe: the real toe stopped 4 cm short and the swing stubbed the
    floor. Now the controller plans it without those cells; their best retraction is poorly aligned
    (ĝ 0.85 < ``g_hat_min``), so the kick breaks off ``low_precision`` instead of falling."""
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    session = KickSession(KickSetup(ball_xy=(0.2177, 0.0795), direction_deg=41.46, foot="auto", vision="truth",
                                    seed=150))
    controller = session.controller
    assert session.foot == "left"
    full = load_grids("physical", turned_in=True)["left"]
    argmax = controller._plan(session._ball_in_support(), full.prepare())
    assert argmax.reachable and np.isfinite(full.required_yaw[full.index_of(argmax.retraction.point)])
    session.step()
    assert controller.grid.required_yaw is None, "the grid without the turned-in cells"
    result = session.run()
    assert not result["fell"]
    assert result["outcome"] == "aborted" and result["abort_reason"] == "low_precision"


def test_a_swing_that_turns_the_foot_in_keeps_the_turned_in_cells():
    """A ball in front of the kicking foot kicked −30° across the body: the sole turns in 0.4 rad,
    and its swing may pass the turned-in cells (``turned_in_swing``), as before."""
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    session = KickSession(KickSetup(ball_xy=(0.16, 0.10), direction_deg=-30.0, vision="truth"))
    session.step()
    controller = session.controller
    assert controller.plan is not None
    assert turns_in(controller.foot_yaw(controller.grid, controller.plan.geometry), "left")
    assert controller.grid.required_yaw is not None and np.isfinite(controller.grid.required_yaw).any()
