"""benchmarks/precision_breakoff.py: what the predicted-error break-off would do, counted from a set's rows."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _script():  # the script is not part of the package
    spec = importlib.util.spec_from_file_location("precision_breakoff", ROOT / "benchmarks" / "precision_breakoff.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _row(outcome: str, error: float | None, predicted: float | None, fell: bool = False) -> dict:
    return {"outcome": outcome, "direction_error_deg": error, "error_predicted_deg": predicted, "fell": fell}


def test_kicks_predicted_above_the_threshold_are_counted_as_broken_off():
    rows = [_row("kicked", 1.0, 0.5), _row("kicked", -2.0, 2.5), _row("kicked", 12.0, 9.0),
            _row("aborted", None, None), _row("fell", None, 6.0, fell=True)]
    as_run, three, eight = _script().breakoff_table(rows, [3.0, 8.0])
    assert as_run["threshold_deg"] is None and as_run["kicked"] == 3 and as_run["fell"] == 1
    assert as_run["direction_error_deg_median"] == 2.0
    assert three["kicked"] == 2 and three["broken_off"] == 2 and three["fell"] == 0
    assert three["direction_error_deg_median"] == 1.5 and three["broken_off_error_deg_median"] == 12.0
    assert eight["kicked"] == 2 and eight["broken_off"] == 1 and eight["fell"] == 1  # 6° < 8°: still fell
