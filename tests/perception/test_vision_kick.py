"""The kick with the camera in the loop: the default kick, a lost ball, a ball unseen for a while
in the retraction, a ball that rolls away, and the paper's adaptation experiments VI.A/VI.B."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from wbc_kick.cli.main import main
from wbc_kick.experiments.adaptation import adapt_direction, adapt_position
from wbc_kick.model.nao_data import FOOT_FRONT_RADIUS
from wbc_kick.session.kick_session import KickSession, run_kick
from wbc_kick.session.setup import KickSetup


def _until(session: KickSession, phase: str, ticks: int = 0) -> None:
    while session.phase != phase and not session.finished:
        session.step()
    for _ in range(ticks):
        session.step()


def test_default_kick_with_the_camera():
    result = run_kick(KickSetup(vision="camera"))
    assert result["outcome"] == "kicked", result
    assert result["frames_processed"] > 50
    assert 0 <= result["detections_missed"] < result["frames_processed"]
    error = result["ball_estimate_error_m"]
    assert error["median"] <= 0.01 and math.isfinite(error["max"])


def test_lost_ball_breaks_off_with_ball_lost():
    session = KickSession(KickSetup(vision="camera"))
    _until(session, "preparation", ticks=30)
    session.move_ball((-1.5, 0.0))  # behind the robot: out of view of both cameras
    result = session.run()
    assert result["abort_reason"] == "ball_lost", result["abort_reason"]
    assert not result["fell"]


def test_a_ball_unseen_for_0_4_s_in_the_retraction_is_kicked():
    # The retracting foot can hide a close ball from the bottom camera for up to ~0.6 s (session 5:
    # 8 of the camera sweep's 102 kicks aborted ball_lost there). Here every frame of 0.4 s of the
    # retraction is lost: the ball lies still where the filter predicts it, so it is not lost.
    session = KickSession(KickSetup(vision="camera", foot="auto", ball_xy=(0.15, 0.09), direction_deg=0.0))
    _until(session, "retraction")
    observer = session.camera
    assert observer is not None
    seeing = observer.config
    observer.config = dataclasses.replace(seeing, dropout_probability=1.0)
    dropped = observer.stats.frames_dropped
    for _ in range(40):
        session.step()
    assert observer.stats.frames_dropped - dropped >= 11  # 30 Hz over 0.4 s: nothing seen
    assert session.phase == "retraction"
    observer.config = seeing
    result = session.run()
    assert result["outcome"] == "kicked", result["abort_reason"]
    assert not result["fell"]


def test_slowly_rolling_ball_is_followed_and_kicked():
    session = KickSession(KickSetup(vision="camera"))
    _until(session, "retraction", ticks=5)
    start = (0.15, 0.10)
    session.move_ball(start, velocity_xy=(0.15, 0.0))  # 0.15 m/s forward during retraction
    _until(session, "execution")
    ball = session.ball_position()
    assert ball[0] - start[0] > 0.01  # it did roll
    # The foot target followed the camera's estimate of the moved ball (eq 2: p_f = p_b − (r_b + r_f) v).
    target = session.controller.plan.geometry.foot_target
    assert abs(target[0] - (ball[0] - session.ball.radius - FOOT_FRONT_RADIUS)) < 0.01
    result = session.run()
    assert result["outcome"] == "kicked", result
    assert abs(result["direction_error_deg"]) <= 10.0 and not result["fell"]


def test_ball_rolling_out_of_reach_aborts_unreachable():
    session = KickSession(KickSetup(vision="truth"))
    _until(session, "retraction", ticks=5)
    session.move_ball((0.16, 0.10), velocity_xy=(0.8, 0.0))  # it rolls ~0.8 m: out of reach
    result = session.run()
    assert result["outcome"] == "aborted" and result["abort_reason"] == "unreachable"
    assert not result["fell"]


def test_adaptation_experiments_record_the_changes():
    hold = 0.6
    direction = adapt_direction(KickSetup(vision="truth"), hold_s=hold)
    assert direction.changes == (0.0, -45.0, 0.0) and len(direction.change_times) == 3 and not direction.fell
    # Every change is adapted to (the toe settles) within the hold, and 0° ↔ −45° moves the toe.
    times = direction.adaptation_times()
    assert all(t is not None and 0.0 <= t < hold for t in times), times
    assert all(t > 0.0 for t in times[1:]), f"the toe did not move after a direction change: {times}"
    position = adapt_position(KickSetup(vision="truth"), positions=((0.16, 0.10), (0.17, 0.08)), hold_s=hold)
    summary = position.to_dict()
    assert summary["experiment"] == "adapt-position" and not summary["fell"]
    times = summary["adaptation_time_s"]
    assert len(times) == 2 and all(t is not None and 0.0 <= t < hold for t in times), times
    assert summary["ticks"] >= 2 * round(hold / 0.01) - 2, "the kick left retraction during the holds"
    # The ball moved 2 cm to the right: the retraction point and the settled real toe follow it
    # (by ~1 cm: in the physical grid p_r sits at the back corner and moves little).
    before = position.times < position.change_times[1]
    p_r, toe = position.retraction_point, position.toe_actual
    assert p_r[before][-1][1] - p_r[~before][-1][1] >= 0.005, (p_r[before][-1], p_r[~before][-1])
    assert toe[before][-1][1] - toe[~before][-1][1] >= 0.005, (toe[before][-1], toe[~before][-1])
    json.dumps(summary)  # JSON-ready


def test_experiment_cli_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "adapt-direction", "--help"])
    assert exc.value.code == 0 and "--plot" in capsys.readouterr().out
