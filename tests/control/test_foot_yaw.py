"""The kicking sole's yaw target: along v_h within max_foot_yaw, or the yaw a turned-in cell needs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbc_kick.control.config import KickConfig
from wbc_kick.control.foot_yaw import FootYawTarget, required_yaw
from wbc_kick.errors import ConfigError
from wbc_kick.geometry import direction_vector
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.request import KickGeometry


def _grid(turned: bool) -> ReachableGrid:
    occupancy = np.ones((5, 5, 2), dtype=bool)
    yaws = np.full(occupancy.shape, np.nan, dtype=np.float32)
    if turned:
        yaws[2, 2, 1] = -0.4
    return ReachableGrid(occupancy, np.array([0.08, 0.04, 0.03]), 0.01, "physical", "left", "m", "4",
                         required_yaw=yaws)


def _swing(foot_target: tuple[float, float, float], direction_deg: float) -> KickGeometry:
    p_f = np.array(foot_target)
    v_h = direction_vector(direction_deg)
    return KickGeometry(hitting_spot=p_f + 0.04 * v_h, foot_target=p_f, hit_direction=v_h)


def test_the_yaw_follows_v_h_within_the_limit():
    target = FootYawTarget(max_foot_yaw=0.1)
    grid = _grid(turned=False)
    assert target(grid, _swing((0.10, 0.06, 0.04), 3.0)) == pytest.approx(math.radians(3.0))
    assert target(grid, _swing((0.10, 0.06, 0.04), -30.0)) == pytest.approx(-0.1)


def test_across_the_body_the_yaw_may_turn_further():
    """The toe turned towards the support foot (a kick across the body) has its own, larger limit."""
    grid = _grid(turned=False)
    left = FootYawTarget(max_foot_yaw=0.1, max_foot_yaw_in=0.6, foot="left")
    assert left(grid, _swing((0.10, 0.06, 0.04), -30.0)) == pytest.approx(math.radians(-30.0))  # inward
    assert left(grid, _swing((0.10, 0.06, 0.04), -45.0)) == pytest.approx(-0.6)
    assert left(grid, _swing((0.10, 0.06, 0.04), 30.0)) == pytest.approx(0.1)  # outward
    right = FootYawTarget(max_foot_yaw=0.1, max_foot_yaw_in=0.6, foot="right")
    assert right(grid, _swing((0.10, -0.06, 0.04), 30.0)) == pytest.approx(math.radians(30.0))
    assert right(grid, _swing((0.10, -0.06, 0.04), -30.0)) == pytest.approx(-0.1)
    with pytest.raises(ConfigError, match="max_foot_yaw_in"):
        KickConfig(max_foot_yaw_in=-0.1)


def test_the_larger_inward_limit_holds_only_near_the_support_foot():
    """``inward_lateral``: the inward limit holds while p_f lies at most that far from the support
    sole towards the kicking side; a foot target farther out keeps the outward limit both ways."""
    grid = _grid(turned=False)
    left = FootYawTarget(max_foot_yaw=0.1, max_foot_yaw_in=0.4, foot="left", inward_lateral=0.09)
    assert left(grid, _swing((0.10, 0.06, 0.04), -20.0)) == pytest.approx(math.radians(-20.0))
    assert left(grid, _swing((0.10, 0.12, 0.04), -20.0)) == pytest.approx(-0.1)
    right = FootYawTarget(max_foot_yaw=0.1, max_foot_yaw_in=0.4, foot="right", inward_lateral=0.09)
    assert right(grid, _swing((0.10, -0.06, 0.04), 20.0)) == pytest.approx(math.radians(20.0))
    assert right(grid, _swing((0.10, -0.12, 0.04), 20.0)) == pytest.approx(0.1)


def test_a_kick_across_the_body_from_far_out_turns_the_toe_out():
    """``far_yaw``: p_f more than ``far_lateral`` out and v_h across the body → the toe turned OUT."""
    grid = _grid(turned=False)
    left = FootYawTarget(max_foot_yaw=0.1, max_foot_yaw_in=0.4, foot="left", inward_lateral=0.09,
                         far_yaw=0.5, far_lateral=0.15)
    assert left(grid, _swing((0.15, 0.19, 0.04), -40.0)) == pytest.approx(0.5)  # across, far out: out
    assert left(grid, _swing((0.15, 0.19, 0.04), 20.0)) == pytest.approx(0.1)  # outward: as before
    assert left(grid, _swing((0.15, 0.13, 0.04), -40.0)) == pytest.approx(-0.1)  # not far out: as before
    right = FootYawTarget(max_foot_yaw=0.1, max_foot_yaw_in=0.4, foot="right", inward_lateral=0.09,
                          far_yaw=0.5, far_lateral=0.15)
    assert right(grid, _swing((0.15, -0.19, 0.04), 40.0)) == pytest.approx(-0.5)
    assert right(grid, _swing((0.15, -0.19, 0.04), -20.0)) == pytest.approx(-0.1)
    off = FootYawTarget(max_foot_yaw=0.1, max_foot_yaw_in=0.4, foot="left", inward_lateral=0.09)
    assert off(grid, _swing((0.15, 0.19, 0.04), -40.0)) == pytest.approx(-0.1)
    for bad in (-0.1, 0.9, math.nan):
        with pytest.raises(ConfigError, match="far_reach_yaw"):
            KickConfig(far_reach_yaw=bad)


def test_the_toe_turned_out_reaches_the_swing_of_a_ball_outside_the_kicking_foot():
    """A ball 4 cm outside the left foot kicked 44° across (a kick of the nominal set that left 34°
    off): straight, the retraction stalls with the toe 5 cm beside the hit line (10 cm with session 19's
    weaker retraction pull, ``TaskWeights.foot_retraction`` 200) and the foot sweeps sideways into the
    ball; turned out, it starts the swing about 4 cm nearer the line."""
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    results = {}
    for yaw in (0.0, 0.5):
        setup = KickSetup(ball_xy=(0.214, 0.094), direction_deg=-43.7, foot="auto", vision="truth",
                          kick_model=None, config=KickConfig(far_reach_yaw=yaw))
        results[yaw] = KickSession(setup).run()
    for result in results.values():
        assert result["outcome"] == "kicked" and not result["fell"] and result["foot"] == "left"
    straight, turned = (abs(results[y]["swing_features"]["lateral_offset_m"]) for y in (0.0, 0.5))
    assert straight > 0.04 and turned < straight - 0.03, (straight, turned)  # seen: 4.9 cm, 1.4 cm
    # Seen (no kick model): 4.6° straight, 2.2° turned out; 10.4° and 0.1° before the QP's
    # step-change term (session 24).
    assert abs(results[0.5]["direction_error_deg"]) < abs(results[0.0]["direction_error_deg"]) - 1.0


def test_a_foot_target_in_a_turned_in_cell_takes_its_yaw():
    target, grid = FootYawTarget(max_foot_yaw=0.1), _grid(turned=True)
    assert target(grid, _swing((0.101, 0.061, 0.041), -30.0)) == pytest.approx(-0.4)
    # The nearest reachable cell decides: one cell over, the yaw is free again.
    assert target(grid, _swing((0.11, 0.06, 0.04), -30.0)) == pytest.approx(-0.1)
    # A grid without required yaws (an older file) keeps the yaw free.
    plain = ReachableGrid(grid.occupancy, grid.origin, grid.resolution, "physical", "left", "m", "3")
    assert target(plain, _swing((0.10, 0.06, 0.04), -30.0)) == pytest.approx(-0.1)


def test_a_ball_in_front_of_the_support_toe_is_kicked_with_the_foot_turned_in():
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    # (0.19, 0) in the stand frame, −15°: the left foot meets the ball in front of the right foot's toe,
    # where only a turned-in foot clears the support foot (unreachable before stage 1's turned-in pass).
    setup = KickSetup(ball_xy=(0.19, 0.0), direction_deg=-15.0, foot="auto", vision="truth",
                      config=KickConfig(turned_in_cells=True))
    session = KickSession(setup)
    result = session.run()
    controller = session.controller
    assert result["outcome"] == "kicked" and not result["fell"], result["abort_reason"]
    assert controller.foot == "left" and controller.swing is not None
    required = required_yaw(controller.grid, controller.swing.foot_target)
    assert required is not None and required < -0.15, "the swing's p_f is a turned-in cell (left: yaw < 0)"
    assert controller.foot_yaw(controller.grid, controller.swing) == required


def test_by_default_a_kick_plans_without_the_turned_in_cells():
    from wbc_kick.reach.planner import load_grids, plan_kick
    from wbc_kick.reach.request import KickRequest

    every, default = load_grids("physical"), load_grids("physical", turned_in=False)
    for foot in ("left", "right"):
        turned = np.isfinite(every[foot].required_yaw)
        assert turned.any() and not (default[foot].occupancy & turned).any()
        assert np.array_equal(default[foot].occupancy, every[foot].occupancy & ~turned)
        assert not default[foot].has_posture[turned].any(), "the toe does not pass them either"
        assert default[foot].required_yaw is None
    # The request of the closed-loop test above: reachable only with the turned-in cells.
    request = KickRequest.planar(0.19, 0.0, -15.0, 0.0325, foot="auto")
    assert plan_kick(request, every, 0.0325, toe_lift=0.005).reachable
    assert not plan_kick(request, default, 0.0325, toe_lift=0.005).reachable


def test_without_the_fallback_the_swing_may_pass_turned_in_cells_but_the_request_may_not_need_them():
    """``turned_in_swing`` without ``turned_in_fallback``: the controller plans in the grid with the
    turned-in cells, yet breaks off ``unreachable`` a request that only they reach (the left foot
    forced, so the foot choice, which never sees them, does not decide)."""
    from wbc_kick.control.config import KickConfig
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    setup = KickSetup(ball_xy=(0.19, 0.0), direction_deg=-15.0, foot="left", vision="truth",
                      config=KickConfig(turned_in_fallback=False))
    session = KickSession(setup)
    result = session.run()
    controller = session.controller
    assert controller.grid.required_yaw is not None and np.isfinite(controller.grid.required_yaw).any()
    assert controller.plan is None, "the gate broke off before the swing was planned"
    assert result["outcome"] == "aborted" and result["abort_reason"] == "unreachable"


@pytest.mark.parametrize("fallback", [True, False])
def test_by_default_a_request_only_the_turned_in_cells_reach_is_kicked_in_them(fallback):
    """``turned_in_fallback`` (on by default): no foot reaches the ball at (0.19, −0.025) (stand frame)
    kicked −30° without the turned-in cells, so the left foot kicks it in them: the execution starts, its swing
    across the body runs at ``turned_in_power`` of the speed, and the result says so. Without the
    fallback the same request breaks off ``unreachable``."""
    from wbc_kick.control.config import KickConfig
    from wbc_kick.control.phase import Phase
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    config = KickConfig(turned_in_fallback=fallback)
    session = KickSession(KickSetup(ball_xy=(0.19, -0.025), direction_deg=-30.0, foot="auto", vision="truth",
                                    config=config))
    controller = session.controller
    while controller.active and controller.phase is not Phase.EXECUTION:
        session.step()
    if not fallback:
        assert controller.abort_reason == "unreachable" and not controller.turned_in_needed
        return
    assert session.foot == "left" and controller.abort_reason is None
    assert controller.phase is Phase.EXECUTION and controller.turned_in_needed
    assert controller.route is not None
    assert controller.route.speed == pytest.approx(config.execution_speed * config.power * config.turned_in_power)
    assert session.result()["turned_in_needed"] is True


def test_the_fallback_leaves_a_request_reachable_without_the_turned_in_cells_bit_for_bit():
    """A ball kicked −30° across the body from in front of the kicking foot (reachable without the
    turned-in cells, its swing passing them) runs the same commands, tick for tick, with and without
    ``turned_in_fallback``, through the execution and into the wrap-up."""
    from wbc_kick.control.config import KickConfig
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    commands = []
    for fallback in (True, False):
        session = KickSession(KickSetup(ball_xy=(0.16, 0.10), direction_deg=-30.0, vision="truth",
                                        config=KickConfig(turned_in_fallback=fallback)))
        run = []
        for _ in range(320):
            session.step()
            if session.controller.u is not None:
                run.append(session.controller.u.copy())
        assert not session.controller.turned_in_needed and session.controller.phase.value in ("wrap-up", "done")
        commands.append(np.array(run))
    assert np.array_equal(commands[0], commands[1])
