"""A swing across the body to a turned-in p_f: slower, and its follow-through ends near turned-in cells."""

from __future__ import annotations

import numpy as np
import pytest

from wbc_kick.control.config import KickConfig
from wbc_kick.control.execution import execution_route, turned_in_across
from wbc_kick.reach.planner import load_grids, turned_in_only
from wbc_kick.reach.request import KickGeometry


@pytest.fixture(scope="module")
def grid():
    return load_grids("physical", turned_in=True)["left"].prepare()


def geometry(p_f, degrees):
    v_h = np.array([np.cos(np.radians(degrees)), np.sin(np.radians(degrees)), 0.0])
    return KickGeometry(hitting_spot=np.asarray(p_f) + 0.03 * v_h, foot_target=np.asarray(p_f), hit_direction=v_h)


def test_turned_in_swing_across_the_body_is_slower_and_stops_short(grid):
    swing = geometry([0.142, 0.038, 0.038], -30.0)  # a turned-in cell in front of the support toe
    toe = np.array([0.018, 0.108, 0.035])
    config = KickConfig(turned_in_cells=True)
    assert turned_in_across(grid, swing, "left")
    full = execution_route(grid, toe, swing, config, foot="left")
    slow = execution_route(grid, toe, swing, config, foot="left", turned_in_cells=turned_in_only(grid))
    assert slow.speed == pytest.approx(config.turned_in_power * full.speed)
    reach = np.linalg.norm(slow.points[-1] - swing.foot_target)
    assert reach < np.linalg.norm(full.points[-1] - swing.foot_target) and reach < config.follow_through
    keep = KickConfig(turned_in_cells=True, turned_in_power=1.0, turned_in_follow_through=False)
    same = execution_route(grid, toe, swing, keep, foot="left", turned_in_cells=turned_in_only(grid))
    assert same.speed == full.speed and np.allclose(same.points, full.points)


def test_outward_or_straight_foot_swings_are_unchanged(grid):
    outward = geometry([0.142, 0.038, 0.038], 20.0)
    straight = geometry([0.16, 0.12, 0.038], -30.0)  # across the body, but a straight foot's cell
    assert not turned_in_across(grid, outward, "left") and not turned_in_across(grid, straight, "left")
