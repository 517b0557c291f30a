"""A kick aimed by a (tiny, synthetic) kick model, and one without: what the result JSON says."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from wbc_kick.cli.main import main
from wbc_kick.errors import KickModelError
from wbc_kick.reach.kick_model import KICK_MODEL_VERSION, fit_kick_model
from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup


@pytest.fixture(scope="module")
def turning_model(tmp_path_factory):
    """A model saying the ball always leaves 10° left of v_h, valid over the whole kick zone."""
    rng = np.random.default_rng(0)
    n = 60
    x = np.column_stack([rng.uniform(-0.9, 0.9, n), rng.uniform(-0.12, 0.12, n), rng.uniform(0.0, 0.2, n),
                         rng.uniform(0.0, 0.2, n), rng.uniform(-0.05, 0.25, n)])
    path = tmp_path_factory.mktemp("kick_model") / "turning.json"
    fit_kick_model(x, np.full(n, 10.0), training={"seed": 1}).save(path)
    return path


def test_an_aimed_kick_commands_the_corrected_direction(turning_model):
    from wbc_kick.control.config import KickConfig

    # By default the retraction is planned for the aimed line, so the swing turns the full 10°.
    planned = run_kick(KickSetup(vision="truth", kick_model=turning_model))
    assert planned["outcome"] == "kicked"
    assert planned["direction_commanded_deg"] == pytest.approx(-10.0, abs=1.0)
    assert abs(planned["direction_predicted_deg"]) <= 1.0
    # Aimed only at the execution's start, the toe waits on the request's line.
    result = run_kick(KickSetup(vision="truth", kick_model=turning_model, config=KickConfig(aim_in_planning=False)))
    assert result["outcome"] == "kicked"  # it reached the execution and swung
    assert result["kick_model"]["id"] and result["kick_model"]["version"] == KICK_MODEL_VERSION
    # Turned against the predicted 10°, as far as a swing no more crooked than the request's allows
    # (the toe starts ≈ 14 cm behind p_f on the line: ≈ 6° for 15 mm more offset, reach/aim.py).
    assert -7.0 <= result["direction_commanded_deg"] < -1.0
    assert result["direction_predicted_deg"] == pytest.approx(result["direction_commanded_deg"] + 10.0, abs=0.3)
    assert result["precision_predicted_deg"] > 0.0
    # The predicted |error|: the miss the correction leaves (≈ 6°, the swing may not turn further) and σ̂.
    miss = result["direction_predicted_deg"] - 0.0
    assert result["error_predicted_deg"] == pytest.approx(math.hypot(miss, result["precision_predicted_deg"]),
                                                          abs=1e-5)
    assert result["error_predicted_deg"] > 1.0
    assert set(result["swing_features"]) == {"direction_rad", "lateral_offset_m", "along_m", "target_x_m",
                                             "target_y_m"}


def test_without_a_model_the_swing_follows_the_request_and_says_so():
    result = run_kick(KickSetup(vision="truth", kick_model=None, ball_xy=(0.17, 0.09), direction_deg=10.0))
    assert result["outcome"] == "kicked"
    assert result["kick_model"] is None and result["precision_predicted_deg"] is None
    assert result["error_predicted_deg"] is None
    assert result["direction_commanded_deg"] == pytest.approx(10.0, abs=1e-6)


def test_a_missing_or_foreign_model_file_is_refused_at_the_edge(tmp_path, turning_model, capsys):
    with pytest.raises(KickModelError, match="does not exist"):
        KickSetup(kick_model=tmp_path / "none.json")
    foreign = tmp_path / "foreign.json"
    foreign.write_text(json.dumps({**json.loads(turning_model.read_text()), "model_hash": "another"}))
    assert main(["kickmodel", "info", str(foreign)]) == 2
    assert "fitted on model" in capsys.readouterr().err
    assert main(["kick", "--vision", "truth", "--kick-model", str(foreign)]) == 2
    assert main(["kickmodel", "info", str(turning_model)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["training"]["seed"] == 1 and info["version"] == KICK_MODEL_VERSION
    with pytest.raises(SystemExit) as exc:
        main(["kick", "--kick-model", str(tmp_path / "none.json")])
    assert exc.value.code == 2


def test_a_swing_predicted_imprecise_breaks_off_before_it_starts(turning_model):
    from wbc_kick.control.config import KickConfig

    strict = KickConfig(precision_max_deg=0.05)  # below the model's smallest σ̂ (0.1°)
    result = run_kick(KickSetup(vision="truth", kick_model=turning_model, config=strict))
    assert result["outcome"] == "aborted" and result["abort_reason"] == "low_precision"
    assert [p["name"] for p in result["phases"]][:3] == ["preparation", "retraction", "wrap-up"]
    assert result["ball_distance_m"] < 0.01


def test_the_break_off_reads_the_predicted_error_not_the_spread_alone(turning_model):
    """σ̂ of the turning model is ≈ 0.1°, but a swing aimed only at the execution's start cannot turn
    the full 10° (predicted error ≈ 6°): a 1° limit breaks the kick off."""
    from wbc_kick.control.config import KickConfig

    config = KickConfig(precision_max_deg=1.0, aim_in_planning=False)
    result = run_kick(KickSetup(vision="truth", kick_model=turning_model, config=config))
    assert result["outcome"] == "aborted" and result["abort_reason"] == "low_precision"
