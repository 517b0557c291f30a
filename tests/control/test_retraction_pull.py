"""How hard the retraction pulls the toe towards p_r: the toe's weight while it retracts
(TaskWeights.foot_retraction, --foot-retraction) and the sole's tilt weight (TaskWeights.foot_tilt_retraction,
--foot-tilt-retraction). With session 19's pull (200) a kick across the body stops short of p_r with the
kicking ankle's roll at its limit; the default pull (1000) gets the toe nearer, as a sole free to roll
out does; and the execution of such a kick leans the CoM target towards the kicking foot
(KickConfig.across_lean, --across-lean)."""

from __future__ import annotations

import argparse
import dataclasses
import math

import numpy as np
import pytest

from wbc_kick.cli.args import add_kick_options, kick_config, kick_flags
from wbc_kick.control.config import KickConfig, TaskWeights
from wbc_kick.control.phase import Phase
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

#: Nominal seed 0's request 120: a ball outside the left foot kicked 29° across the body.
ACROSS = {"ball_xy": (0.21303792848055025, 0.06456142661891776), "direction_deg": -28.884358117530606}


def _swing_start(foot_tilt_retraction: float, foot_retraction: float) -> tuple[float, float, KickSession]:
    """(|toe − p_r| in the ground plane [m], the kicking sole's tilt [rad], the session) when the swing starts."""
    weights = dataclasses.replace(TaskWeights(), foot_tilt_retraction=foot_tilt_retraction,
                                  foot_retraction=foot_retraction)
    session = KickSession(KickSetup(**ACROSS, foot="auto", vision="truth", kick_model=None,
                                    config=KickConfig(weights=weights), seed=120))
    controller = session.controller
    while not session.finished and controller.phase is not Phase.EXECUTION:
        session.step()
    assert controller.phase is Phase.EXECUTION and controller.plan is not None
    assert controller.execution_start_toe is not None and controller._tk is not None
    shortfall = float(np.linalg.norm((controller.execution_start_toe - controller.plan.retraction.point)[:2]))
    tilt = float(np.arccos(np.clip(controller._tk.kick_rotation[2, 2], -1.0, 1.0)))
    return shortfall, tilt, session


def test_a_stronger_pull_or_a_sole_free_to_roll_retracts_nearer_p_r():
    old_short, old_tilt, _ = _swing_start(20.0, 200.0)
    free_short, free_tilt, _ = _swing_start(0.5, 200.0)
    pull_short, pull_tilt, _ = _swing_start(TaskWeights().foot_tilt_retraction, TaskWeights().foot_retraction)
    assert old_short > 0.08 and old_tilt < 0.02, (old_short, old_tilt)  # seen: 9.7 cm, 0.009 rad
    assert free_short < old_short - 0.03 and free_tilt > 0.15, (free_short, free_tilt)  # seen: 5.7 cm, 0.28 rad
    assert pull_short < old_short - 0.03 and pull_tilt < 0.1, (pull_short, pull_tilt)  # seen: 5.3 cm, 0.039 rad


def test_an_across_swing_leans_the_com_target_towards_the_kicking_foot():
    """The left foot kicks 29° across (towards −y): the execution's CoM target lies ``across_lean`` ·
    sin 29° / sin 45° further towards +y than the one-leg stance's, and not at all with ``across_lean`` 0."""
    _, _, session = _swing_start(TaskWeights().foot_tilt_retraction, TaskWeights().foot_retraction)
    controller = session.controller
    assert controller.foot == "left" and controller.swing is not None
    across = -float(controller.swing.hit_direction[1])
    assert 0.3 < across < 0.6
    session.step()
    targets = controller._execution(0.0, 0.0, controller._tk)
    lean = controller.config.across_lean * across / math.sin(math.pi / 4)
    np.testing.assert_allclose(targets.com_xy - controller.com_support, [0.0, lean], atol=1e-12)
    controller.config = dataclasses.replace(controller.config, across_lean=0.0)
    np.testing.assert_allclose(controller._execution(0.0, 0.0, controller._tk).com_xy, controller.com_support)


def test_the_flags_set_the_weights_and_refuse_bad_ones():
    parser = argparse.ArgumentParser()
    add_kick_options(parser)
    args = parser.parse_args(["--foot-tilt-retraction", "0.5", "--foot-retraction", "200", "--across-lean", "0"])
    config = kick_config(args)
    assert (config.weights.foot_tilt_retraction, config.weights.foot_retraction, config.across_lean) == (0.5, 200, 0)
    assert kick_flags(args) == " --foot-tilt-retraction 0.5 --foot-retraction 200 --across-lean 0"
    assert config.variant()["foot_retraction_weight"] == 200 and config.variant()["across_lean_m"] == 0
    default = kick_config(parser.parse_args([]))
    assert default.weights.foot_tilt_retraction == TaskWeights().foot_tilt == 20.0
    assert (default.weights.foot_retraction, default.across_lean) == (1000.0, 0.02)
    for flag, bad in (("--foot-tilt-retraction", "0"), ("--foot-tilt-retraction", "nan"), ("--foot-retraction", "-1"),
                      ("--foot-retraction", "0"), ("--across-lean", "0.1"), ("--across-lean", "-0.01")):
        with pytest.raises(SystemExit) as exit_info:
            parser.parse_args([flag, bad])
        assert exit_info.value.code == 2
