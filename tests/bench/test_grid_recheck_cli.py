"""benchmarks/grid_recheck.py refuses bad settings before any cell is verified."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("argv", [["--dwell-ticks", "0"], ["--yaw-momentum", "-1"], ["--layers", "x"]])
def test_bad_settings_exit_2_and_write_nothing(argv, tmp_path, capsys, benchmark_script):
    script = benchmark_script("grid_recheck")
    out = tmp_path / "recheck.json"
    assert script.main([*argv, "--json", str(out)]) == 2
    assert "grid_recheck.py: error:" in capsys.readouterr().err
    assert not out.exists()
