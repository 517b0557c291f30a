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
