"""benchmarks/retraction_reach.py: bad settings refused, the swing groups, and one kick measured."""

from __future__ import annotations

import json

import pytest


@pytest.mark.parametrize("argv", [["--kicks", "0"], ["--json", "out.txt"]])
def test_bad_settings_exit_2_and_write_nothing(argv, tmp_path, capsys, monkeypatch, benchmark_script):
    monkeypatch.chdir(tmp_path)
    script = benchmark_script("retraction_reach")
    assert script.main([*argv] if "--json" in argv else [*argv, "--json", "reach.json"]) == 2
    assert "retraction_reach.py: error:" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_swing_groups_mirror_the_right_foot(benchmark_script):
    group = benchmark_script("retraction_reach").swing_group
    assert group("left", 30.0, False) == group("right", -30.0, False) == "outward"
    assert group("left", -30.0, False) == group("right", 30.0, False) == "across"
    assert group("left", 10.0, False) == "straight"
    assert group("right", 30.0, True) == "turned_in"


def test_one_kick_records_where_its_retraction_ended(tmp_path, benchmark_script):
    """The nominal draw's first request: its swing starts, so its shortfall and joints are recorded."""
    out = tmp_path / "reach.json"
    script = benchmark_script("retraction_reach")
    assert script.main(["--kicks", "1", "--jobs", "1", "--json", str(out), "--no-progress"]) == 0
    report = json.loads(out.read_text())
    (row,) = report["rows"]
    assert row["outcome"] == "kicked" and row["group"] == "turned_in"
    assert 0.0 <= row["retraction_shortfall_m"] < 0.3
    assert row["kick_ankle_roll_at_limit"] == ("LAnkleRoll" in row["joints_at_limit"])
    assert report["summary"]["turned_in"]["swung"] == 1
