"""The README's Results table is written from the result files (benchmarks/regenerate.py), not typed."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _regenerate():  # the script is not part of the package
    spec = importlib.util.spec_from_file_location("regenerate", ROOT / "benchmarks" / "regenerate.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_table_is_the_one_the_result_files_give():
    regenerate = _regenerate()
    table = regenerate.table()
    readme = (ROOT / "README.md").read_text()
    assert f"{regenerate.BEGIN}\n{table}\n{regenerate.END}" in readme, "README's table is stale: run regenerate.py"
    amap = json.loads((ROOT / "benchmarks" / "results" / "map.json").read_text())["summary"]
    assert f"{amap['kicked']}/{amap['requests']} kicked, {amap['fell']} fell" in table


def test_quick_regeneration_simulates_and_rewrites_the_quick_rows(tmp_path, monkeypatch):
    """``regenerate.py --quick`` in a scratch folder: it kicks again (true-ball default kick and a
    two-point power sweep), writes the result files and the table from them."""
    regenerate = _regenerate()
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


def test_the_experiments_table_is_the_one_the_result_files_give():
    """benchmarks/results/README.md's figures are generated too (#17.9): no hand-typed table."""
    regenerate = _regenerate()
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
