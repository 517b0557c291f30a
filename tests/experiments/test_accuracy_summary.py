"""VI.C as in the paper: the lateral deviation over the first 2 m, and what a summary reports of it."""

from __future__ import annotations

import numpy as np
import pytest

from wbc_kick.experiments.accuracy import summarise_accuracy
from wbc_kick.session.metrics import ball_outcome


def _trace(direction_deg: float, length: float, drift_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A straight roll of ``length`` [m] at ``direction_deg + drift_deg`` from the origin, 1 cm steps."""
    theta = np.radians(direction_deg + drift_deg)
    s = np.arange(0.0, length + 1e-9, 0.01)
    positions = np.column_stack([s * np.cos(theta), s * np.sin(theta), np.zeros_like(s)])
    times = np.arange(len(s)) * 0.01
    speeds = np.full(len(s), 1.0)
    return times, positions, speeds


def test_lateral_deviation_counts_the_first_two_metres_only():
    # 3 m at 2° off a 10° request: at 2 m along the line the ball is 2·tan(2°) ≈ 7.0 cm off it.
    outcome = ball_outcome(*_trace(10.0, 3.0, 2.0), direction_requested_deg=10.0)
    assert outcome.rolled_horizon
    assert outcome.lateral_deviation_max_m == pytest.approx(2.0 * np.tan(np.radians(2.0)), abs=2e-3)
    assert outcome.direction_error_deg == pytest.approx(2.0, abs=1e-6)


def test_a_short_roll_counts_over_its_whole_path_and_is_flagged():
    outcome = ball_outcome(*_trace(0.0, 1.0, 2.0), direction_requested_deg=0.0)
    assert not outcome.rolled_horizon
    assert outcome.lateral_deviation_max_m == pytest.approx(np.sin(np.radians(2.0)), abs=2e-3)


def test_summary_reports_the_roll_and_the_p90s():
    rows = [{"outcome": "kicked", "fell": False, "lateral_deviation_max_m": lat, "direction_error_deg": err,
             "ball_distance_m": dist, "rolled_2m": rolled}
            for lat, err, dist, rolled in ((0.01, 0.5, 3.0, True), (0.03, -1.0, 2.5, True), (0.05, 2.0, 1.5, False),
                                           (0.02, 1.5, 2.2, "True"))]  # "True": a row resumed from a CSV
    rows.append({"outcome": "aborted", "fell": False, "lateral_deviation_max_m": None, "direction_error_deg": None,
                 "ball_distance_m": 0.0, "rolled_2m": False})
    summary = summarise_accuracy(rows)
    assert summary["kicks"] == 5 and summary["kicked"] == 4
    assert summary["rolled_2m_fraction"] == pytest.approx(0.75)
    assert summary["ball_distance_m_median"] == pytest.approx(2.35)
    assert summary["lateral_deviation_m_median"] == pytest.approx(0.025)
    assert summary["direction_error_deg_p90"] == pytest.approx(float(np.percentile([0.5, 1.0, 2.0, 1.5], 90)))
    assert summary["lateral_deviation_m_p90"] == pytest.approx(float(np.percentile([0.01, 0.03, 0.05, 0.02], 90)))
