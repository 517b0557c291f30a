"""Fuzzed kick requests through the closed loop.

Most requests are drawn inside the reachable region (``random_reachable_setups``, both feet), so
the kick reaches retraction and execution; a share is drawn outside it (hypothesis), where the
kick must break off with a stated reason. Per run: nothing raises inside the loop, every command
is finite and inside the joint limits, the phases reached are the expected ones, and the result
record is valid JSON (no NaN). A run is stopped soon after execution begins (the swing is fast,
the wrap-up adds nothing here), so the fuzz stays cheap.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from wbc_kick.errors import InvalidRequestError
from wbc_kick.experiments.sweep import random_reachable_setups, split_reachable
from wbc_kick.model import nao_data as nd
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

LOWER = np.array([next(j.lower for j in nd.JOINTS if j.name == n) for n in nd.ACTUATED_JOINT_NAMES])
UPPER = np.array([next(j.upper for j in nd.JOINTS if j.name == n) for n in nd.ACTUATED_JOINT_NAMES])
#: Joint-limit slack [rad]: OSQP (the default formulation) meets its rows to its tolerance; the
#: contract test allows it 5e-5 rad (seen here: up to 6e-6 rad on the ankle/hip roll limits).
LIMIT_SLACK = 5e-5
#: Ticks at most per run: preparation (1.7 s) + retraction (~0.5 s) + the start of execution.
MAX_TICKS = 320
#: Ticks stepped after execution (or a break-off into wrap-up) began.
AFTER_EXECUTION = 25
#: Requests drawn inside the reachable region, per kicking foot.
INSIDE_PER_FOOT = 4


def _inside_setups() -> list[KickSetup]:
    setups: list[KickSetup] = []
    for k, foot in enumerate(("left", "right")):
        drawn, _ = random_reachable_setups(INSIDE_PER_FOOT, seed=170 + k, base=KickSetup(foot=foot, vision="truth"))
        setups += [replace(s, seed=i % 4) for i, s in enumerate(drawn)]
    return setups


def _run(setup: KickSetup) -> tuple[list[str], dict]:
    """Step ``setup`` until shortly after execution (or a break-off) begins; per tick check the
    command. Returns the phases entered and the result record."""
    session = KickSession(setup)
    since_execution = 0
    for _ in range(MAX_TICKS):
        if session.finished or since_execution >= AFTER_EXECUTION:
            break
        session.step()
        command = session.controller.u
        assert command is not None and np.all(np.isfinite(command)), f"{setup}: NaN or inf command"
        assert np.all(command >= LOWER - LIMIT_SLACK) and np.all(command <= UPPER + LIMIT_SLACK), \
            f"{setup}: command outside the joint limits"
        since_execution += session.controller.phase.value in ("execution", "wrap-up", "done")
    result = session.result()
    text = json.dumps(result, allow_nan=False)  # raises on NaN/inf and on non-JSON types
    assert json.loads(text)["outcome"] == result["outcome"]
    return [p["name"] for p in result["phases"]], result


def test_requests_inside_the_region_reach_execution() -> None:
    setups = _inside_setups()
    assert len(setups) == 2 * INSIDE_PER_FOOT
    executed = 0
    for setup in setups:
        phases, result = _run(setup)
        where = f"ball {setup.ball_xy}, {setup.direction_deg:.1f}°, {setup.foot} foot"
        assert phases[:2] == ["preparation", "retraction"], f"{where}: phases {phases}"
        assert not result["fell"], f"{where}: fell"
        if "execution" in phases:
            executed += 1
            assert phases.index("execution") == 2, f"{where}: phases {phases}"
        else:  # a break-off is only allowed with a stated reason
            assert result["outcome"] == "aborted" and result["abort_reason"] is not None, f"{where}: {result}"
    assert executed >= len(setups) - 1, f"only {executed}/{len(setups)} requests inside the region reached execution"


@settings(max_examples=8, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(x=st.floats(-0.3, 1.0), y=st.floats(-0.5, 0.5), direction=st.floats(-180.0, 180.0),
       foot=st.sampled_from(["left", "right", "auto"]), seed=st.integers(0, 3))
def test_requests_outside_the_region_break_off_with_a_reason(x, y, direction, foot, seed) -> None:
    try:
        setup = KickSetup(ball_xy=(x, y), direction_deg=direction, foot=foot, seed=seed, vision="truth")
    except InvalidRequestError as exc:  # a ball under the feet is refused at the edge, before any tick
        assert "inside the robot" in str(exc)
        return
    assume(not split_reachable([setup])[0])
    phases, result = _run(setup)
    assert "execution" not in phases, f"{setup}: an unreachable request swung ({phases})"
    assert result["outcome"] == "aborted", f"{setup}: outcome {result['outcome']!r}"
    assert result["abort_reason"] in ("unreachable", "low_precision"), f"{setup}: reason {result['abort_reason']!r}"


@pytest.mark.parametrize("foot", ["left", "right"])
def test_inside_draws_are_inside(foot: str) -> None:
    drawn, draws = random_reachable_setups(3, seed=1, base=KickSetup(foot=foot))
    assert len(drawn) == 3 and draws >= 3
    inside, outside = split_reachable(drawn)
    assert len(inside) == 3 and not outside
