"""Experiments at scale: accuracy and stabiliser runs end to end, resume, Dask backend, Optuna."""

from __future__ import annotations

import json

import pytest

from wbc_kick.cli.main import main
from wbc_kick.errors import ConfigError
from wbc_kick.experiments.accuracy import run_accuracy, save_accuracy_figure
from wbc_kick.experiments.accuracy_map import OUTCOME_CODE, map_grids, run_accuracy_map, save_accuracy_map
from wbc_kick.experiments.accuracy_map import public as map_public
from wbc_kick.experiments.stabilizer import public, run_stabilizer_experiment, save_stabilizer_figure
from wbc_kick.experiments.sweep import grid_setups, read_rows, run_sweep, trial_id
from wbc_kick.session.setup import KickSetup


def fake_row(setup: KickSetup) -> dict:
    """A stand-in for a kick: instant and deterministic (module level, so Dask can ship it)."""
    return {"trial": trial_id(setup), "ball_x": setup.ball_xy[0], "ball_y": setup.ball_xy[1],
            "direction_deg": setup.direction_deg, "outcome": "kicked", "fell": False, "seed": setup.seed}


SETUPS = grid_setups([(0.16, 0.10)], [0.0, -15.0, 15.0])


def test_accuracy_runs_end_to_end(tmp_path):
    report = run_accuracy(2, jobs=1, base=KickSetup(foot="auto", vision="truth"), progress=False)
    summary = report["summary"]
    assert {"kicks", "kicked", "fell", "lateral_deviation_m_median", "lateral_deviation_m_p90",
            "direction_error_deg_median"} <= set(summary)
    assert summary["kicks"] == 2 and len(report["kicks"]) == 2
    assert all("ball_trace_m" in row for row in report["kicks"])
    out = tmp_path / "accuracy.png"
    save_accuracy_figure(report, out)
    assert out.stat().st_size > 10_000
    json.dumps(report)


def test_accuracy_map_end_to_end(tmp_path):
    # One ball in front of the left foot, a reachable and an unreachable direction.
    report = run_accuracy_map([(0.16, 0.05)], [0.0, 45.0], jobs=1, progress=False)
    grids = map_grids(report)
    assert grids["outcome"].shape == (1, 2)
    assert grids["outcome"][0, 0] == OUTCOME_CODE["kicked"] and 0.9 <= grids["g_hat"][0, 0] <= 1.0
    assert grids["outcome"][0, 1] == OUTCOME_CODE["aborted"] and report["rows"][1]["abort_reason"] == "unreachable"
    assert report["summary"]["requests"] == 2 and report["summary"]["fell"] == 0
    out = save_accuracy_map(report, tmp_path / "map.png")
    assert out.stat().st_size > 10_000
    json.dumps(map_public(report))


def test_stabilizer_experiment_end_to_end(tmp_path):
    report = run_stabilizer_experiment("default", (0,), payloads=(0.0, 0.5))
    assert [level["payload_kg"] for level in report["levels"]] == [0.0, 0.5]
    level = report["levels"][1]
    assert set(level["runs"]) == {"on", "off"}
    assert {"com_tracking_error_rms_m", "com_margin_min_m", "com_margin_settled_m", "time_outside_polygon_s",
            "fell"} <= set(level["runs"]["on"][0])
    # The unmodelled payload pulls the CoM towards the polygon's edge; the measured-CoM feedback
    # brings it back, so only the run without the stabiliser loses margin.
    settled = level["median_com_margin_settled_m"]
    assert settled["on"] - settled["off"] > 0.003
    out = save_stabilizer_figure(report, tmp_path / "stabilizer.png")
    assert out.stat().st_size > 10_000
    json.dumps(public(report))


def test_an_interrupted_sweep_resumes(tmp_path):
    csv_path = tmp_path / "trials.csv"
    calls: list[str] = []

    def counting_row(setup):
        calls.append(trial_id(setup))
        return fake_row(setup)

    first = run_sweep(SETUPS[:2], jobs=1, progress=False, csv_path=csv_path, row=counting_row)
    assert len(first) == 2 and len(read_rows(csv_path)) == 2
    rows = run_sweep(SETUPS, jobs=1, progress=False, csv_path=csv_path, row=counting_row, resume=True)
    assert len(calls) == 3  # only the missing trial ran again
    assert [r["trial"] for r in rows] == [trial_id(s) for s in SETUPS]
    assert len(read_rows(csv_path)) == 3
    fresh = run_sweep(SETUPS[:1], jobs=1, progress=False, csv_path=csv_path, row=counting_row)
    assert len(calls) == 4 and len(fresh) == 1 and len(read_rows(csv_path)) == 1  # not resumed: a new file


def test_a_row_made_by_other_code_is_not_resumed(tmp_path, monkeypatch):
    from wbc_kick.experiments import sweep

    csv_path = tmp_path / "trials.csv"
    run_sweep(SETUPS[:1], jobs=1, progress=False, csv_path=csv_path, row=fake_row)
    monkeypatch.setattr(sweep, "code_version", lambda: "another-code")
    calls: list[str] = []

    def counting_row(setup):
        calls.append(trial_id(setup))
        return fake_row(setup)

    run_sweep(SETUPS[:1], jobs=1, progress=False, csv_path=csv_path, row=counting_row, resume=True)
    assert len(calls) == 1  # the old row does not match the new code: the kick ran again


def test_dask_backend_against_a_local_cluster():
    import distributed  # a hard dependency: missing, the test fails (no skip)

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as c:
        rows = run_sweep(SETUPS, jobs=-1, progress=False, backend="dask", scheduler=c.scheduler_address,
                         row=fake_row)
    assert [r["trial"] for r in rows] == [trial_id(s) for s in SETUPS]


def test_bad_backend():
    with pytest.raises(ConfigError, match="valid backends"):
        run_sweep(SETUPS, backend="spark", row=fake_row)
    with pytest.raises(ConfigError, match="scheduler"):
        run_sweep(SETUPS, backend="dask", row=fake_row)


def test_optuna_study_persists_to_sqlite_and_resumes(tmp_path):
    from wbc_kick.experiments.tuning import tune  # needs optuna, a hard dependency

    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    first = tune(trials=1, storage=storage, study="t", kicks=1, heldout=1)
    second = tune(trials=1, storage=storage, study="t", kicks=1, heldout=1)
    assert first["trials"] == 1 and second["trials"] == 2
    assert set(second["best_params"]) >= {"delta", "execution_speed", "com_margin"}


def test_experiment_clis_have_help(capsys):
    for argv in (["experiment", "accuracy", "--help"], ["experiment", "map", "--help"],
                 ["experiment", "stabilizer", "--help"], ["tune", "--help"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 0


def test_push_bisection_and_sensitivity_sweeps_end_to_end():
    from wbc_kick.experiments.robustness import PushTrial, largest_push, sensitivity_sweeps

    row = largest_push(PushTrial(KickSetup(), direction_deg=90.0, max_impulse=1.5, iterations=1))
    # One halving of [0, 1.5] N·s: the stabilised kick survives a 0.75 N·s push to the left (it
    # falls at 1.5 N·s today; surviving that too is allowed, not surviving 0.75 N·s is not).
    assert row["largest_push_ns"] >= 0.75, row
    assert row["resolution_ns"] == (0.75 if row["largest_push_ns"] < 1.5 else None), row
    table = sensitivity_sweeps(kicks=1, pixel_noise=(0.5,), latency=(1,), mismatch_scale=(1.0,))
    assert [r["parameter"] for r in table] == ["pixel_noise_px", "latency_frames", "mismatch_scale"]
    assert all(r["kicks"] == 1 and r["fell"] == 0 for r in table)
    with pytest.raises(ConfigError):
        PushTrial(KickSetup(), 0.0, max_impulse=0.0)


def test_moving_ball_and_obstacle_experiments_end_to_end():
    from wbc_kick.experiments.robustness import moving_ball_experiment, obstacle_experiment

    rolling = moving_ball_experiment(trials=1, vision="truth")
    assert rolling["summary"]["trials"] == 1 and rolling["rows"][0]["speed_mps"] <= 0.2
    blocked = obstacle_experiment(trials=1)
    assert blocked["summary"]["trials"] == 1 and blocked["summary"]["touched"] == 0
    json.dumps([rolling, blocked])


def test_the_kick_model_training_set_is_disjoint_from_the_evaluation_sets():
    from wbc_kick.errors import ConfigError
    from wbc_kick.experiments.kick_model_fit import assert_disjoint, fit_from_rows, training_setups

    with pytest.raises(ConfigError, match="evaluation sets"):
        training_setups(5, seed=0)
    evaluation = [KickSetup(ball_xy=(0.17, 0.05), direction_deg=10.0)]
    with pytest.raises(ConfigError, match="repeats an evaluation request"):
        assert_disjoint([KickSetup(ball_xy=(0.1702, 0.05), direction_deg=10.2)], evaluation)
    assert_disjoint([KickSetup(ball_xy=(0.18, 0.05), direction_deg=10.0)], evaluation)
    # Rows that did not kick are left out of the fit.
    rows = [{"outcome": "kicked", "error_mirrored_deg": 1.0 + k % 3, "direction_rad": 0.01 * k,
             "lateral_offset_m": 0.001 * (k % 7), "along_m": 0.1 + 0.001 * k, "target_x_m": 0.1 + 0.0005 * (k % 5),
             "target_y_m": 0.1 - 0.0003 * (k % 11)} for k in range(30)]
    rows.append({**rows[0], "outcome": "missed", "error_mirrored_deg": None})
    model = fit_from_rows(rows, {"seed": 3})
    assert model.training["kicks"] == 30 and model.training["trials"] == 31


def test_a_refit_reads_an_earlier_rounds_training_csv(tmp_path):
    import csv

    from wbc_kick.experiments.kick_model_fit import TRAINING_COLUMNS, fit_from_rows, read_training_rows

    path = tmp_path / "round1.csv"
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=TRAINING_COLUMNS)
        writer.writeheader()
        for k in range(30):
            writer.writerow({"trial": f"t{k}", "ball_x": 0.17, "ball_y": 0.05, "direction_deg": k, "foot": "left",
                             "outcome": "kicked", "direction_commanded_deg": k, "direction_actual_deg": k + 1.0,
                             "error_mirrored_deg": 1.0 + k % 3, "direction_rad": 0.01 * k,
                             "lateral_offset_m": 0.001 * (k % 7), "along_m": 0.1 + 0.001 * k,
                             "target_x_m": 0.1 + 0.0005 * (k % 5), "target_y_m": 0.1 - 0.0003 * (k % 11)})
        writer.writerow({**{c: "" for c in TRAINING_COLUMNS}, "trial": "miss", "foot": "left", "outcome": "missed"})
    rows = read_training_rows(path)
    assert len(rows) == 31 and rows[-1]["error_mirrored_deg"] is None and rows[0]["along_m"] == 0.1
    assert fit_from_rows(rows).training["kicks"] == 30
    foreign = tmp_path / "foreign.csv"
    foreign.write_text("a,b\n1,2\n")
    with pytest.raises(ConfigError, match="not a kick model training CSV"):
        read_training_rows(foreign)
    path.write_text(path.read_text().replace("0.17", "abc", 1))
    with pytest.raises(ConfigError, match="non-numeric"):
        read_training_rows(path)
