"""The retraction's sole-tilt weight (TaskWeights.foot_tilt_retraction, --foot-tilt-retraction): by default
the sole stays flat and a kick across the body stops short of p_r with the kicking ankle's roll at its
limit; the variant lets the sole roll out and the toe gets nearer p_r."""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
import pytest

from wbc_kick.cli.args import add_kick_options, kick_config, kick_flags
from wbc_kick.control.config import KickConfig, TaskWeights
from wbc_kick.control.phase import Phase
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

#: Nominal seed 0's request 120: a ball outside the left foot kicked 29° across the body.
ACROSS = {"ball_xy": (0.21303792848055025, 0.06456142661891776), "direction_deg": -28.884358117530606}


def _swing_start(foot_tilt_retraction: float) -> tuple[float, float]:
    """(|toe − p_r| in the ground plane [m], the kicking sole's tilt [rad]) when the swing starts."""
    config = KickConfig(weights=dataclasses.replace(TaskWeights(), foot_tilt_retraction=foot_tilt_retraction))
    session = KickSession(KickSetup(**ACROSS, foot="auto", vision="truth", kick_model=None, config=config, seed=120))
    controller = session.controller
    while not session.finished and controller.phase is not Phase.EXECUTION:
        session.step()
    assert controller.phase is Phase.EXECUTION and controller.plan is not None
    assert controller.execution_start_toe is not None and controller._tk is not None
    shortfall = float(np.linalg.norm((controller.execution_start_toe - controller.plan.retraction.point)[:2]))
    tilt = float(np.arccos(np.clip(controller._tk.kick_rotation[2, 2], -1.0, 1.0)))
    return shortfall, tilt


def test_a_sole_free_to_roll_retracts_nearer_p_r():
    flat_short, flat_tilt = _swing_start(TaskWeights().foot_tilt_retraction)
    free_short, free_tilt = _swing_start(0.5)
    assert flat_short > 0.08 and flat_tilt < 0.02, (flat_short, flat_tilt)  # seen: 9.7 cm, 0.009 rad
    assert free_short < flat_short - 0.03 and free_tilt > 0.15, (free_short, free_tilt)  # seen: 5.7 cm, 0.28 rad


def test_the_flag_sets_the_weight_and_refuses_a_bad_one():
    parser = argparse.ArgumentParser()
    add_kick_options(parser)
    args = parser.parse_args(["--foot-tilt-retraction", "0.5"])
    assert kick_config(args).weights.foot_tilt_retraction == 0.5
    assert kick_flags(args) == " --foot-tilt-retraction 0.5"
    assert kick_config(parser.parse_args([])).weights.foot_tilt_retraction == TaskWeights().foot_tilt == 20.0
    for bad in ("0", "-1", "nan"):
        with pytest.raises(SystemExit) as exit_info:
            parser.parse_args(["--foot-tilt-retraction", bad])
        assert exit_info.value.code == 2
