"""The formulation benchmark end to end, small: two formulations, ten replayed ticks, no kicks."""

from __future__ import annotations

import json
import math

from wbc_kick.bench.benchmark import run_benchmark
from wbc_kick.bench.report import to_markdown
from wbc_kick.bench.setup import BenchConfig
from wbc_kick.control.phase import TICK_STAGES


def test_benchmark_rows_for_both_formulations():
    report = run_benchmark(BenchConfig(formulations=("osqp", "daqp"), kicks=0, ticks=10, scaling=False,
                                       progress=False))
    assert [r["formulation"] for r in report.rows] == ["osqp", "daqp", "placo-native"]
    native = report.row("placo-native")
    assert native is not None and native["available"] and math.isfinite(native["tick_us_p50"]), native
    # placo-native is timed in each formulation's whole-tick pass, once per tick that controller built
    # (and the default formulation's tick again with Pinocchio's kinematics instead of the compiled)
    pinocchio = "osqp · uncompiled"
    assert [r["formulation"] for r in report.whole_tick] == ["osqp", "daqp", pinocchio, "placo-native"]
    assert all(r["ticks"] > 0 and r["ratio_to_placo_native"] > 0 for r in report.whole_tick), report.whole_tick
    whole = {r["formulation"]: r for r in report.whole_tick}
    assert whole["placo-native"]["ratio_to_placo_native"] == 1.0
    assert 0 < whole["placo-native"]["ticks"] <= sum(whole[n]["ticks"] for n in ("osqp", "daqp", pinocchio))
    assert whole[pinocchio]["ticks"] == whole["osqp"]["ticks"]  # the same replayed kicks
    for name in ("osqp", "daqp", pinocchio):  # each ratio against the peer of its own pass
        row = whole[name]
        assert row["placo_native_us_p50"] > 0
        assert math.isclose(row["ratio_to_placo_native"], row["tick_us_p50"] / row["placo_native_us_p50"])
    # The controllers' ticks by stage; placo-native has no stages.
    for name in ("osqp", "daqp"):
        stages = whole[name]["stages_us_p50"]
        assert list(stages) == list(TICK_STAGES) and all(v > 0 for v in stages.values()), stages
        assert stages["solve"] < whole[name]["tick_us_p50"]
    assert whole["placo-native"]["stages_us_p50"] is None
    for row in report.rows[:2]:
        name = row["formulation"]
        assert row["available"] and row["ticks"] == sum(report.config["recorded_ticks"]) >= 10, row
        for key in ("tick_us_p50", "tick_us_p99", "tick_us_max", "solve_us_p50"):
            assert math.isfinite(row[key]) and row[key] > 0, (name, key, row[key])
        assert row["failures"] == 0 and row["inaccurate"] >= 0, (name, row["failure_statuses"])
        # Both report iterations; per phase of the recorded ticks.
        phases = set(report.config["recorded_phases"])
        assert set(row["iterations_p50_by_phase"]) == phases, row["iterations_p50_by_phase"]
        assert all(v is not None and v >= 0 for v in row["iterations_p50_by_phase"].values())
        assert len(report.tick_samples_us[name]) == row["ticks"]
    json.dumps(report.to_dict(), allow_nan=False)
    text = to_markdown(report)
    assert "Iterations p50 per phase" in text and "| daqp |" in text and "Whole tick by stage" in text
