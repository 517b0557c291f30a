"""benchmarks/tick_spikes.py: a slow tick is put down to the stage that exceeds its median most, or
to the time outside the stages; bad settings are refused before any kick runs."""

from __future__ import annotations

import sys

import pytest

from wbc_kick.control.phase import TICK_STAGES


def _tick(phase: str, extra_stage: int | None = None, extra_outside: float = 0.0) -> tuple[str, float, list[float]]:
    stages = [10e-6] * len(TICK_STAGES)
    if extra_stage is not None:
        stages[extra_stage] += 500e-6
    return phase, sum(stages) + extra_outside, stages


def test_slow_ticks_are_put_down_to_their_cause(benchmark_script) -> None:
    solve, targets = TICK_STAGES.index("solve"), TICK_STAGES.index("targets")
    ticks = [_tick("wrap-up") for _ in range(300)]
    ticks += [_tick("execution", solve), _tick("execution", solve), _tick("retraction", targets),
              _tick("wrap-up", None, 900e-6), _tick("wrap-up", solve, 100e-6)]
    summary = benchmark_script("tick_spikes").classify(ticks, 3.0)
    assert summary["tick_us_p50"] == pytest.approx(70.0)
    assert summary["over_factor"] == 5 and summary["allowed_by_p99"] == 3
    assert summary["by_cause"] == {"execution / solve": 2, "retraction / targets": 1, "wrap-up / outside": 1,
                                   "wrap-up / solve": 1}
    assert summary["slowest"][0]["phase"] == "wrap-up" and summary["slowest"][0]["tick_us"] == pytest.approx(970.0)


@pytest.mark.parametrize("argv", [["--factor", "1"], ["--json", "out.txt"], ["--kicks", "0"]])
def test_bad_settings_exit_2_before_any_kick(argv, tmp_path, capsys, monkeypatch, benchmark_script) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["tick_spikes.py", *argv])
    with pytest.raises(SystemExit) as exit_info:
        benchmark_script("tick_spikes").main()
    assert exit_info.value.code == 2 and "tick_spikes.py: error:" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
