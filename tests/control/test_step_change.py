"""The QP's step-change term w ‖Δu − Δu_last‖² (TaskWeights.step_change) against the two-tick zig-zag."""

from __future__ import annotations

import dataclasses

import numpy as np

from wbc_kick.bench.setup import SCENARIO_SETS
from wbc_kick.control.config import KickConfig, TaskWeights
from wbc_kick.control.tasks import step_change_objective
from wbc_kick.session.kick_session import KickSession


def _retraction_reversals(step_change: float) -> tuple[int, int]:
    """(retraction ticks, joint steps over 0.02 rad that reverse one over 0.02 rad of the tick before)
    of the benchmark's kick of (0.16, 0.1) at −30° with the left foot."""
    scenario = SCENARIO_SETS["standard"][1]
    assert (scenario.ball_xy, scenario.direction_deg, scenario.foot) == ((0.16, 0.1), -30.0, "left")
    setup = scenario.setup("osqp")
    weights = dataclasses.replace(TaskWeights(), step_change=step_change)
    session = KickSession(dataclasses.replace(setup, config=dataclasses.replace(KickConfig(), weights=weights)))
    steps = []
    while session.controller.phase.value in ("preparation", "retraction") and not session.finished:
        session.step()
        if session.controller.phase.value == "retraction":
            steps.append(session.controller.last_step.copy())
    d = np.array(steps)
    reversed_ = (np.sign(d[1:]) * np.sign(d[:-1]) < 0) & (np.abs(d[1:]) > 0.02) & (np.abs(d[:-1]) > 0.02)
    return len(d), int(reversed_.sum())


def test_the_kicking_leg_does_not_zig_zag_through_the_retraction() -> None:
    """With the term's default weight no joint reverses a large step from tick to tick; with a
    negligible one the kicking leg's hip pitch, knee and ankle pitch swing ±0.05 rad every tick
    (seen: 145 reversals over the retraction's 94 ticks)."""
    ticks, reversals = _retraction_reversals(TaskWeights().step_change)
    assert ticks > 30 and reversals == 0
    ticks, reversals = _retraction_reversals(1e-9)
    assert ticks > 30 and reversals > 50


def test_the_objective_is_the_distance_to_the_last_step() -> None:
    rng = np.random.default_rng(2)
    last, x = rng.normal(size=25), rng.normal(size=25)
    objective = step_change_objective(last, 0.03)
    value = 0.5 * x @ objective.H @ x + objective.c @ x
    assert np.isclose(value, 0.03 * np.sum((x - last) ** 2) - 0.03 * np.sum(last**2), rtol=1e-12)
