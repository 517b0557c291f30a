"""benchmarks/grid_recheck.py refuses bad settings before any cell is verified."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("argv", [["--dwell-ticks", "0"], ["--yaw-momentum", "-1"], ["--layers", "x"]])
def test_bad_settings_exit_2_and_write_nothing(argv, tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("grid_recheck", ROOT / "benchmarks" / "grid_recheck.py")
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    out = tmp_path / "recheck.json"
    assert script.main([*argv, "--json", str(out)]) == 2
    assert "grid_recheck.py: error:" in capsys.readouterr().err
    assert not out.exists()
