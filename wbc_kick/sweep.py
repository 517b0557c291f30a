"""Many seeded kicks in parallel (joblib processes), one result row each, as CSV/Markdown."""

from __future__ import annotations

import csv
import itertools
from collections.abc import Iterable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from wbc_kick.session import KickSetup, run_kick

#: Columns of a sweep row (the rest of the result dictionary is dropped).
COLUMNS = ("ball_x", "ball_y", "direction_deg", "foot", "formulation", "seed", "outcome", "abort_reason", "fell",
           "g_hat", "direction_error_deg", "lateral_deviation_max_m", "ball_distance_m", "ball_speed_mps",
           "com_margin_min_m", "qp_failures", "tick_us_p50", "tick_us_p99")


def grid_setups(balls: Sequence[tuple[float, float]], directions: Sequence[float], base: KickSetup | None = None,
                seeds: Iterable[int] = (0,)) -> list[KickSetup]:
    """The cross product balls × directions × seeds on top of ``base``."""
    base = base or KickSetup()
    return [replace(base, ball_xy=ball, direction_deg=direction, seed=seed)
            for ball, direction, seed in itertools.product(balls, directions, seeds)]


def _row(setup: KickSetup) -> dict[str, Any]:
    result = run_kick(setup)
    row = {"ball_x": setup.ball_xy[0], "ball_y": setup.ball_xy[1], "direction_deg": setup.direction_deg,
           "tick_us_p50": result["tick_us"]["p50"], "tick_us_p99": result["tick_us"]["p99"]}
    row.update({k: result.get(k) for k in COLUMNS if k not in row})
    return row


def run_sweep(setups: Sequence[KickSetup], jobs: int = -1, progress: bool = True) -> list[dict[str, Any]]:
    """Run every set-up (in parallel processes); rows in the order of ``setups``."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    results = Parallel(n_jobs=jobs, return_as="generator")(delayed(_row)(s) for s in setups)
    return list(tqdm(results, total=len(setups), desc="kicks", disable=not progress))


def summarise(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Counts of outcomes, falls and abort reasons."""
    n = len(rows)
    kicked = sum(r["outcome"] == "kicked" for r in rows)
    reasons: dict[str, int] = {}
    for r in rows:
        if r["outcome"] == "aborted":
            reasons[str(r["abort_reason"])] = reasons.get(str(r["abort_reason"]), 0) + 1
    return {"kicks": n, "kicked": kicked, "kicked_fraction": kicked / n if n else 0.0,
            "aborted": sum(r["outcome"] == "aborted" for r in rows), "fell": sum(bool(r["fell"]) for r in rows),
            "abort_reasons": reasons}


def write_csv(rows: Sequence[dict[str, Any]], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def markdown_table(rows: Sequence[dict[str, Any]], columns: Sequence[str] = COLUMNS) -> str:
    def fmt(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(fmt(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(lines)
