"""The obstacle (an opponent's leg): grid mask, avoidance, break-off with reason ``obstacle``,
validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbc_kick.errors import InvalidRequestError
from wbc_kick.reach.obstacle import OBSTACLE_MARGIN, Obstacle, mask_obstacle
from wbc_kick.reach.planner import load_grids
from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup


def test_mask_removes_exactly_the_cells_whose_foot_comes_near():
    grid = load_grids("physical")["left"]
    obstacle = Obstacle(-0.13, 0.11, 0.03)
    masked = mask_obstacle(grid, obstacle)
    removed = grid.occupancy & ~masked.occupancy
    assert removed.any() and not (masked.occupancy & ~grid.occupancy).any()
    # A removed cell's toe is close to the obstacle; a kept one near it is on the far side of the margin.
    toes = grid.origin + grid.resolution * np.argwhere(removed)
    assert np.min(np.hypot(toes[:, 0] - obstacle.x, toes[:, 1] - obstacle.y)) < obstacle.radius + OBSTACLE_MARGIN
    kept = grid.origin + grid.resolution * np.argwhere(masked.occupancy)
    far = np.hypot(kept[:, 0] - obstacle.x, kept[:, 1] - obstacle.y)
    assert far.min() > obstacle.radius  # no kept toe inside the leg itself
    assert masked.meta["obstacle"] == [obstacle.x, obstacle.y, obstacle.radius]


def test_the_mask_turns_the_foot_of_a_turned_in_cell():
    from dataclasses import replace

    from wbc_kick.model import nao_data as nd
    from wbc_kick.reach.grid import ReachableGrid

    occupancy = np.zeros((3, 3, 1), dtype=bool)
    occupancy[1, 1, 0] = True
    grid = ReachableGrid(occupancy, np.array([0.09, 0.05, 0.04]), 0.01, "physical", "left", "m", "4")
    # An obstacle beside the straight foot's heel (the toe is at (0.10, 0.06); the heel 0.11 m behind it).
    heel = np.array([0.10 - (nd.TOE_CENTER_X - nd.SOLE_BACK_X), 0.06])
    obstacle = Obstacle(float(heel[0]), float(heel[1] + 0.10), 0.01)
    assert mask_obstacle(grid, obstacle).occupancy[1, 1, 0], "the straight foot's heel is 10 cm from it"
    yaws = np.full(occupancy.shape, np.nan, dtype=np.float32)
    yaws[1, 1, 0] = -0.6  # turned in: the heel swings out (+y) towards the obstacle
    turned = replace(grid, required_yaw=yaws)
    assert not mask_obstacle(turned, obstacle).occupancy[1, 1, 0]


def test_the_kick_goes_around_an_obstacle_behind_the_foot():
    result = run_kick(KickSetup(obstacle=Obstacle(-0.13, 0.11, 0.03)))
    assert result["outcome"] == "kicked" and not result["fell"]
    assert result["obstacle_clearance_m"] > 0.01  # [m] (seen 33 mm)


def test_an_obstacle_over_the_foot_target_breaks_the_kick_off():
    result = run_kick(KickSetup(ball_xy=(0.22, 0.10), obstacle=Obstacle(0.19, 0.155, 0.02)))
    assert result["outcome"] == "aborted" and result["abort_reason"] == "obstacle"
    assert result["obstacle_clearance_m"] > 0.0 and not result["fell"]


def test_obstacle_is_validated():
    for bad in ((math.nan, 0.1, 0.03), (0.1, 0.1, 0.0), (0.1, math.inf, 0.03), (0.1, 0.1, 0.5)):
        with pytest.raises(InvalidRequestError, match="obstacle"):
            Obstacle(*bad)
    with pytest.raises(InvalidRequestError, match="overlaps the left foot"):
        run_kick(KickSetup(obstacle=Obstacle(0.05, 0.10, 0.03)))
    with pytest.raises(InvalidRequestError, match="Obstacle or None"):
        KickSetup(obstacle=(0.1, 0.2, 0.03))  # type: ignore[arg-type]
    assert run_kick(KickSetup())["obstacle_clearance_m"] is None
