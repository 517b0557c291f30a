"""The closed-loop kick in MuJoCo: the default kick, break-off, bad input, stabiliser on/off."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from wbc_kick.cli.main import main
from wbc_kick.control.config import KickConfig, StabilizerConfig
from wbc_kick.errors import InvalidRequestError, UnknownNameError, WbcKickError
from wbc_kick.session.kick_session import KickSession, run_kick
from wbc_kick.session.setup import KickSetup
from wbc_kick.sim.mismatch import mismatch_preset

RESULT_KEYS = {"outcome", "abort_reason", "fell", "foot", "formulation", "seed", "phases", "g_hat",
               "retraction_point_m", "ball_initial_m", "direction_requested_deg", "direction_actual_deg",
               "ball_distance_m", "lateral_deviation_max_m", "ball_speed_mps", "com_margin_min_m", "qp_failures",
               "tick_us", "realtime_factor", "kick_model", "direction_commanded_deg", "direction_predicted_deg",
               "precision_predicted_deg", "swing_features"}


@pytest.fixture(scope="module")
def default_result():
    return run_kick(KickSetup())


def test_default_kick(default_result):
    r = default_result
    assert RESULT_KEYS <= set(r)
    assert r["outcome"] == "kicked", r
    assert not r["fell"]
    assert abs(r["direction_error_deg"]) <= 5.0, r["direction_error_deg"]
    assert r["ball_distance_m"] > 0.3 and r["ball_speed_mps"] > 0.3
    assert [p["name"] for p in r["phases"]] == ["preparation", "retraction", "execution", "wrap-up", "done"]
    assert r["qp_failures"] == 0
    assert set(r["tick_us"]) == {"p50", "p90", "p99", "max"}


def _step_until(session: KickSession, phase: str, extra_ticks: int = 0) -> None:
    while session.phase != phase and not session.finished:
        session.step()
    for _ in range(extra_ticks):
        session.step()


def test_withdrawing_mid_retraction_wraps_up_and_stands():
    session = KickSession(KickSetup())
    _step_until(session, "retraction", extra_ticks=10)
    session.withdraw()
    result = session.run()
    assert result["outcome"] == "aborted" and result["abort_reason"] == "withdrawn"
    assert not result["fell"]
    assert [p["name"] for p in result["phases"]][-2:] == ["wrap-up", "done"]
    assert sorted(session.sim.soles_on_ground()) == ["left", "right"]  # back on both feet


def test_ball_moved_out_of_reach_mid_retraction_aborts_unreachable():
    session = KickSession(KickSetup())
    _step_until(session, "retraction", extra_ticks=10)
    session.move_ball((0.9, 0.3))
    result = session.run()
    assert result["outcome"] == "aborted" and result["abort_reason"] == "unreachable"
    assert not result["fell"]


def test_unreachable_ball_is_aborted_not_an_exception():
    result = run_kick(KickSetup(ball_xy=(0.7, 0.1)))
    assert result["outcome"] == "aborted" and result["abort_reason"] == "unreachable"
    assert not result["fell"]


@pytest.mark.parametrize("kwargs", [
    {"ball_xy": (float("nan"), 0.1)}, {"ball_xy": (0.1, float("inf"))}, {"direction_deg": float("nan")},
    {"foot": "middle"},
])
def test_bad_setups_are_rejected_at_the_edge(kwargs):
    with pytest.raises(InvalidRequestError):
        KickSetup(**kwargs)


def test_unknown_names_are_rejected():
    with pytest.raises(UnknownNameError, match=r"unknown formulation 'fastest'.*osqp"):
        KickSetup(formulation="fastest")
    with pytest.raises(UnknownNameError, match="unknown mismatch preset"):
        KickSetup(mismatch="huge")
    with pytest.raises(WbcKickError):
        KickSession(KickSetup()).set_direction(math.inf)


@pytest.mark.parametrize(("argv", "message"), [
    (["kick", "--ball", "nan,0.1"], "finite"),
    (["kick", "--direction", "inf"], "finite"),
    (["kick", "--ball", "0.1"], "X,Y"),
    (["kick", "--formulation", "nope"], "invalid choice"),
    (["kick", "--power", "0"], "in (0, 1]"),
])
def test_kick_cli_bad_input(argv, message):
    proc = subprocess.run([sys.executable, "-m", "wbc_kick.cli", *argv], capture_output=True, text=True)
    assert proc.returncode == 2, proc.stdout[-500:] + proc.stderr[-500:]
    assert message in proc.stderr


def test_kick_cli_writes_json_and_plot(tmp_path, capsys):
    out, plot = tmp_path / "kick.json", tmp_path / "kick.png"
    assert main(["kick", "--json", str(out), "--plot", str(plot)]) == 0
    result = json.loads(out.read_text())
    assert result["outcome"] == "kicked"
    assert plot.stat().st_size > 20_000


def _kick_with_margin_before_swing(setup: KickSetup) -> tuple[dict, float]:
    """The result, and the smallest single-support CoM margin [m] before execution starts."""
    session = KickSession(setup)
    before = math.inf
    while not session.finished:
        if session.phase == "execution" and before == math.inf:
            before = session.com_margin_min
        session.step()
    return session.result(), before


def test_stabilizer_matters_under_model_mismatch():
    """An unmodelled 0.5 kg payload on the torso (7 cm to the left) on top of the default mismatch:
    the stabiliser keeps the CoM farther inside over the whole kick. Seen (seed 0, arms held out):
    the smallest margin of the kick 37.4 mm on, 33.4 mm off; before the swing 37.4 / 36.7 mm. (With
    the hands hanging, session 8, it was the other way round after the swing: 30.5 on, 33.5 off.)"""
    mismatch = replace(mismatch_preset("default"), payload=0.5, payload_offset=(0.0, 0.07, 0.0))
    on, before_on = _kick_with_margin_before_swing(KickSetup(mismatch=mismatch, seed=0))
    off, before_off = _kick_with_margin_before_swing(KickSetup(mismatch=mismatch, seed=0, config=KickConfig(
        stabilizer=StabilizerConfig(enabled=False))))
    assert on["outcome"] == "kicked" and not on["fell"] and not off["fell"]
    assert on["com_margin_min_m"] > off["com_margin_min_m"] + 0.002, (on["com_margin_min_m"], off["com_margin_min_m"])
    assert before_on >= before_off, (before_on, before_off)


@pytest.fixture(scope="module")
def strong_session():
    # The swing along the request (no kick model): issue #12's bars are the kick's own.
    session = KickSession(KickSetup(vision="truth", kick_model=None))
    session.run()
    return session


def test_default_kick_is_strong_and_ends_in_the_stand_pose(strong_session):
    """The default kick's swing without a kick model: ball ≥ 1.8 m/s, a roll ≥ 2 m (issue #12's
    bars), |direction error| ≤ 3.5° (seen: 2.98° since the route runs straight, session 21; 2.33°
    before; #12's 2° bar holds with the committed model, the
    next test); the swing starts from p_r; the wrap-up brings the joints back to the posture the
    kick began in."""
    r = strong_session.result()
    assert r["outcome"] == "kicked" and not r["fell"]
    assert r["ball_speed_mps"] >= 1.8 and r["ball_distance_m"] >= 2.0, r
    assert abs(r["direction_error_deg"]) <= 3.5, r["direction_error_deg"]
    assert r["retraction_point_error_m"] <= 0.03, r["retraction_point_error_m"]
    assert r["foot_speed_at_contact_mps"] >= 1.5, r["foot_speed_at_contact_mps"]
    assert r["capture_point_margin_min_m"] > 0.0
    c = strong_session.controller
    assert np.max(np.abs(c.u - c.wrapup.stand_posture)) < 0.1


def test_the_default_kick_with_the_kick_model_stays_strong_and_straight():
    """With the committed kick model the default kick keeps #12's bars and is re-aimed by a few
    degrees at most (a degree-2 ridge model re-aimed it by 3° and sent it +3.9° off; since the route
    runs straight, session 21, the swing alone leaves +3.0° off, to the left; M42 turns it by 3.0° and
    it leaves +0.2° off)."""
    r = KickSession(KickSetup(vision="truth")).run()
    assert r["kick_model"] is not None and r["precision_predicted_deg"] > 0.0
    assert abs(r["direction_commanded_deg"]) <= 3.5, r["direction_commanded_deg"]
    assert r["outcome"] == "kicked" and r["ball_speed_mps"] >= 1.8 and r["ball_distance_m"] >= 2.0, r
    assert abs(r["direction_error_deg"]) <= 2.0, r["direction_error_deg"]
