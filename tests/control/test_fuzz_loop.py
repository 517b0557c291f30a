"""Fuzzed kick requests through the closed loop: nothing raises inside the loop, every command is
finite and inside the joint limits (hypothesis)."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wbc_kick.errors import InvalidRequestError
from wbc_kick.model import nao_data as nd
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

LOWER = np.array([next(j.lower for j in nd.JOINTS if j.name == n) for n in nd.ACTUATED_JOINT_NAMES])
UPPER = np.array([next(j.upper for j in nd.JOINTS if j.name == n) for n in nd.ACTUATED_JOINT_NAMES])
TICKS = 260  # preparation, retraction and usually execution


@settings(max_examples=20, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(x=st.floats(-0.3, 1.0), y=st.floats(-0.5, 0.5), direction=st.floats(-180.0, 180.0),
       foot=st.sampled_from(["left", "right", "auto"]), seed=st.integers(0, 3))
def test_fuzzed_requests_never_break_the_loop(x, y, direction, foot, seed):
    try:
        setup = KickSetup(ball_xy=(x, y), direction_deg=direction, foot=foot, seed=seed, vision="truth")
    except InvalidRequestError as exc:  # a ball under the feet is refused at the edge
        assert "inside the robot" in str(exc)
        return
    session = KickSession(setup)
    for _ in range(TICKS):
        if session.finished:
            break
        session.step()
        command = session.controller.u
        assert np.all(np.isfinite(command)), "NaN or inf command"
        assert np.all(command >= LOWER - 1e-6) and np.all(command <= UPPER + 1e-6), "command outside joint limits"
    result = session.result()
    assert result["outcome"] in ("kicked", "aborted", "fell")
