"""benchmarks/retraction_reach.py: bad settings refused, the swing groups, and one kick measured."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("retraction_reach", ROOT / "benchmarks" / "retraction_reach.py")
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    return script


@pytest.mark.parametrize("argv", [["--kicks", "0"], ["--json", "out.txt"]])
def test_bad_settings_exit_2_and_write_nothing(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert _script().main([*argv] if "--json" in argv else [*argv, "--json", "reach.json"]) == 2
    assert "retraction_reach.py: error:" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_swing_groups_mirror_the_right_foot():
    group = _script().swing_group
    assert group("left", 30.0, False) == group("right", -30.0, False) == "outward"
    assert group("left", -30.0, False) == group("right", 30.0, False) == "across"
    assert group("left", 10.0, False) == "straight"
    assert group("right", 30.0, True) == "turned_in"


def test_one_kick_records_where_its_retraction_ended(tmp_path):
    """The nominal draw's first request: its swing starts, so its shortfall and joints are recorded."""
    out = tmp_path / "reach.json"
    assert _script().main(["--kicks", "1", "--jobs", "1", "--json", str(out), "--no-progress"]) == 0
    report = json.loads(out.read_text())
    (row,) = report["rows"]
    assert row["outcome"] == "kicked" and row["group"] == "turned_in"
    assert 0.0 <= row["retraction_shortfall_m"] < 0.3
    assert row["kick_ankle_roll_at_limit"] == ("LAnkleRoll" in row["joints_at_limit"])
    assert report["summary"]["turned_in"]["swung"] == 1
