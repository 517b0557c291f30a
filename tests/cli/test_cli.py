"""The ``wbc-kick`` command line: help, the stand job, errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from wbc_kick.cli.main import main


def _subcommands():
    from wbc_kick.cli.main import build_parser

    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return sorted(action.choices)


def test_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "stand" in out and "model" in out


@pytest.mark.parametrize("command", _subcommands())
def test_every_subcommand_has_help(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    assert "usage: wbc-kick" in capsys.readouterr().out


def test_stand_writes_json_video_and_trajectory(tmp_path, capsys):
    out = tmp_path / "stand.json"
    video = tmp_path / "stand.mp4"
    traj = tmp_path / "stand.npz"
    assert main(["stand", "--duration", "0.5", "--json", str(out), "--video", str(video),
                 "--trajectory", str(traj)]) == 0
    summary = json.loads(out.read_text())
    assert {"fell", "duration_s", "realtime_factor", "com_margin_min_m"} <= set(summary)
    assert summary["fell"] is False and summary["com_margin_min_m"] > 0
    assert video.stat().st_size > 1000
    import numpy as np

    data = np.load(traj)
    assert data["qpos"].shape == (50, 26) and data["command"].shape == (50, 25)


def test_trajectory_csv_reads_back(tmp_path):
    import csv

    traj = tmp_path / "stand.csv"
    assert main(["stand", "--duration", "0.1", "--trajectory", str(traj)]) == 0
    rows = list(csv.DictReader(traj.open()))
    assert len(rows) == 10 and "qpos.LKneePitch" in rows[0] and "com.z" in rows[0]


@pytest.mark.parametrize(("argv", "message"), [
    (["stand", "--duration", "-1"], "expected a number ≥ 0"),
    (["stand", "--duration", "nan"], "finite"),
    (["stand", "--ball", "tennis"], "invalid choice"),
    (["stand", "--duration", "0.1", "--video", "x.avi"], "unknown extension '.avi'; allowed: .mp4, .gif"),
    (["stand", "--duration", "0.1", "--trajectory", "x.txt"], "unknown extension '.txt'; allowed: .npz, .csv"),
])
def test_bad_arguments_exit_2_with_a_message(argv, message, tmp_path):
    argv = [a if not a.startswith("x.") else str(tmp_path / a) for a in argv]
    proc = subprocess.run([sys.executable, "-m", "wbc_kick.cli", *argv], capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr


def test_model_check_passes():
    assert main(["model", "check"]) == 0
