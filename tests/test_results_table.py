"""The README's Results table is written from the result files (benchmarks/regenerate.py), not typed;
and benchmarks/precision_breakoff.py, which feeds one of its rows."""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_table_is_the_one_the_result_files_give(benchmark_script):
    regenerate = benchmark_script("regenerate")
    table = regenerate.table()
    readme = (ROOT / "README.md").read_text()
    assert f"{regenerate.BEGIN}\n{table}\n{regenerate.END}" in readme, "README's table is stale: run regenerate.py"
    amap = json.loads((ROOT / "benchmarks" / "results" / "map.json").read_text())["summary"]
    assert f"{amap['kicked']}/{amap['requests']} kicked, {amap['fell']} fell" in table


def test_quick_regeneration_simulates_and_rewrites_the_quick_rows(tmp_path, monkeypatch, benchmark_script):
    """``regenerate.py --quick`` in a scratch folder: it kicks again (true-ball default kick and a
    two-point power sweep), writes the result files and the table from them."""
    regenerate = benchmark_script("regenerate")
    monkeypatch.setattr(regenerate, "RESULTS", tmp_path)
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{regenerate.BEGIN}\nold\n{regenerate.END}\nrest\n")
    regenerate._run_default_kicks(("truth",))
    regenerate._run_power_sweep([0.5, 1.0])
    regenerate.write_readme(readme)
    kick = json.loads((tmp_path / "default_kick_truth.json").read_text())["result"]
    sweep = json.loads((tmp_path / "power_sweep.json").read_text())["rows"]
    text = readme.read_text()
    assert "old" not in text and text.startswith("intro\n") and text.endswith("rest\n")
    assert f"ball {kick['ball_speed_mps']:.2f} m/s" in text
    assert [r["power"] for r in sweep] == [0.5, 1.0] and sweep[0]["ball_speed_mps"] < sweep[1]["ball_speed_mps"]


def test_the_experiments_table_is_the_one_the_result_files_give(benchmark_script):
    """benchmarks/results/README.md's figures are generated too (#17.9): no hand-typed table."""
    regenerate = benchmark_script("regenerate")
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from experiments_table import STALE, experiments_table

    results = ROOT / "benchmarks" / "results"
    table = experiments_table(results)
    readme = (results / "README.md").read_text()
    assert f"{regenerate.BEGIN}\n{table}\n{regenerate.END}" in readme, "experiments table stale: run regenerate.py"
    outside = readme.split(regenerate.BEGIN)[0] + readme.split(regenerate.END)[1]
    assert "|" not in outside, "a hand-typed table outside the generated part"
    accuracy = json.loads((results / "accuracy.json").read_text())["summary"]
    assert f"median **{100 * accuracy['lateral_deviation_m_median']:.1f} cm**" in table
    assert all((results / name).is_file() for name in STALE), "STALE names a file that is gone"


# ------------------------------------------------------------------ benchmarks/precision_breakoff.py

def _row(outcome: str, error: float | None, predicted: float | None, fell: bool = False) -> dict:
    return {"outcome": outcome, "direction_error_deg": error, "error_predicted_deg": predicted, "fell": fell}


def test_kicks_predicted_above_the_threshold_are_counted_as_broken_off(benchmark_script):
    rows = [_row("kicked", 1.0, 0.5), _row("kicked", -2.0, 2.5), _row("kicked", 12.0, 9.0),
            _row("aborted", None, None), _row("fell", None, 6.0, fell=True)]
    as_run, three, eight = benchmark_script("precision_breakoff").breakoff_table(rows, [3.0, 8.0])
    assert as_run["threshold_deg"] is None and as_run["kicked"] == 3 and as_run["fell"] == 1
    assert as_run["direction_error_deg_median"] == 2.0
    assert three["kicked"] == 2 and three["broken_off"] == 2 and three["fell"] == 0
    assert three["direction_error_deg_median"] == 1.5 and three["broken_off_error_deg_median"] == 12.0
    assert eight["kicked"] == 2 and eight["broken_off"] == 1 and eight["fell"] == 1  # 6° < 8°: still fell


def test_rerun_all_runs_every_command_the_tables_name(benchmark_script):
    """``rerun_all.py`` holds every command of the README's and the experiments table's rows (so a
    full rerun leaves no row stale), each one a benchmark script that exists or a wbc-kick command."""
    rerun = benchmark_script("rerun_all")
    listed = set(rerun.COMMANDS) | set(rerun.REGENERATED)
    named: set[str] = set()
    for path in (ROOT / "README.md", ROOT / "benchmarks" / "results" / "README.md"):
        text = path.read_text()
        block = text[text.index("<!-- results:begin -->"):text.index("<!-- results:end -->")]
        named |= {c for c in re.findall(r"`((?:python benchmarks/|wbc-kick )[^`]*)`", block)}
    assert named and named <= listed, f"not in rerun_all.COMMANDS: {sorted(named - listed)}"
    for command in rerun.COMMANDS:
        words = rerun.argv(command)
        if words[1] != "-m":
            assert (ROOT / words[1]).is_file(), command
    assert rerun.argv("wbc-kick kick")[1:] == ["-m", "wbc_kick.cli", "kick"]
