"""What the ``low_precision`` break-off on the kick model's predicted error would do to a kick set.

    python benchmarks/precision_breakoff.py [--csv benchmarks/results/nominal.csv ...] [--thresholds 3,5,8]
                                            [--json benchmarks/results/precision_breakoff.json]

``KickConfig.precision_max_deg`` breaks a kick off at the start of its execution, before the ball
is touched, when the swing's predicted |direction error| (``error_predicted_deg`` of its row: the
predicted miss and σ̂, :attr:`wbc_kick.reach.aim.AimedKick.error_deg`) is above the threshold. A
kick below it runs exactly as without the rule, so a set's rows already hold the answer: for each
threshold this counts the kicks that would be kicked and their |direction error| median and p90,
and the kicks that would be broken off with the error they had. Reads sweep CSVs (the nominal set's,
the map's) only; runs no kick.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.errors import WbcKickError
from wbc_kick.experiments.sweep import read_rows


def breakoff_table(rows: list[dict[str, Any]], thresholds: list[float]) -> list[dict[str, Any]]:
    """One entry per threshold [deg] (inf: the set as run): kicked, falls, |error| median / p90 of the
    kicked, and the broken-off kicks' count and |error| median."""
    table = []
    for threshold in [np.inf, *thresholds]:
        stopped = [r["error_predicted_deg"] is not None and float(r["error_predicted_deg"]) > threshold for r in rows]
        kept = [r for r, stop in zip(rows, stopped, strict=True) if not stop]
        kicked = np.abs([float(r["direction_error_deg"]) for r in kept if r["outcome"] == "kicked"])
        dropped = np.abs([float(r["direction_error_deg"]) for r, stop in zip(rows, stopped, strict=True)
                          if stop and r["outcome"] == "kicked"])
        table.append({
            "threshold_deg": None if np.isinf(threshold) else threshold, "requests": len(rows),
            "kicked": int(kicked.size), "fell": sum(bool(r["fell"]) for r in kept),
            "broken_off": len(rows) - len(kept),
            "direction_error_deg_median": round(float(np.median(kicked)), 2) if kicked.size else None,
            "direction_error_deg_p90": round(float(np.percentile(kicked, 90)), 2) if kicked.size else None,
            "broken_off_error_deg_median": round(float(np.median(dropped)), 2) if dropped.size else None,
        })
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", type=Path, nargs="+",
                        default=[Path("benchmarks/results/nominal.csv"), Path("benchmarks/results/map.csv")])
    parser.add_argument("--thresholds", default="3,5,8", help="predicted-error thresholds [deg], comma-separated")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    try:
        thresholds = [float(v) for v in args.thresholds.split(",")]
    except ValueError:
        parser.error(f"--thresholds: expected comma-separated numbers [deg], got {args.thresholds!r}")
    if any(not np.isfinite(t) or t <= 0 for t in thresholds):
        parser.error(f"--thresholds: every threshold must be a finite number > 0 deg, got {args.thresholds!r}")
    missing = [str(p) for p in args.csv if not p.is_file()]
    if missing:
        parser.error(f"--csv: no such file: {', '.join(missing)}")
    csvs = " ".join(str(p) for p in args.csv)
    command = f"python benchmarks/precision_breakoff.py --csv {csvs} --thresholds {args.thresholds}"
    try:
        sets = {p.stem: breakoff_table(read_rows(p), thresholds) for p in args.csv}
    except WbcKickError as exc:  # not a sweep CSV of this version
        parser.error(f"--csv: {exc}")
    report = {"command": command + (f" --json {args.json}" if args.json else ""), "sets": sets}
    print(json.dumps(report, indent=2))
    if args.json:
        args.json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
