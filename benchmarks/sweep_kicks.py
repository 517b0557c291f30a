"""Sweep of kicks over ball positions × directions with the ground-truth ball (issue: the kick).

    python benchmarks/sweep_kicks.py [--jobs 2] [--out benchmarks/sweep_truth]

Writes ``<out>.csv`` and ``<out>.md`` (the table, the summary and this command) and prints the
summary. The bar: ≥ 90 % kicked, the rest aborted with a reason, no fall.
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import sys
from pathlib import Path

from wbc_kick.session import KickSetup
from wbc_kick.sweep import grid_setups, markdown_table, run_sweep, summarise, write_csv

# Ball centres in Σ_sup of the right (support) foot: in front of the left foot, across the region
# where the foot target p_f is reachable for straight kicks.
BALLS = [(0.15, 0.08), (0.15, 0.12), (0.18, 0.06), (0.18, 0.10), (0.18, 0.14), (0.21, 0.08), (0.21, 0.12)]
DIRECTIONS = [-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/sweep_truth"))
    parser.add_argument("--formulation", default="osqp")
    args = parser.parse_args()
    rows = run_sweep(grid_setups(BALLS, DIRECTIONS, KickSetup(formulation=args.formulation)), jobs=args.jobs)
    summary = summarise(rows)
    write_csv(rows, args.out.with_suffix(".csv"))
    command = "python benchmarks/sweep_kicks.py " + " ".join(sys.argv[1:])
    text = [f"# Kick sweep ({args.formulation}, ground-truth ball)", "",
            f"Command: `{command.strip()}`  ", f"Date: {datetime.date.today()}  ",
            f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}", "",
            "## Summary", "", "```json", json.dumps(summary, indent=2), "```", "", "## Kicks", "",
            markdown_table(rows), ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
