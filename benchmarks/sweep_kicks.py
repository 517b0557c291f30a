"""Sweep of kicks over ball positions × directions (ground-truth ball or the robot's camera).

    python benchmarks/sweep_kicks.py [--jobs 2] [--vision truth|camera] [--out benchmarks/sweep_truth]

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

# Ball centres in the stand frame (midway between the soles; --foot auto picks the kicking foot),
# in front of both feet, across the region where the foot targets are reachable.
BALLS = [(x, y) for x in (0.15, 0.18, 0.21) for y in (-0.08, -0.04, 0.0, 0.04, 0.08)]
DIRECTIONS = [-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/sweep_truth"))
    parser.add_argument("--formulation", default="osqp")
    parser.add_argument("--foot", default="auto", choices=("left", "right", "auto"))
    parser.add_argument("--vision", default="truth", choices=("truth", "camera"))
    args = parser.parse_args()
    base = KickSetup(formulation=args.formulation, foot=args.foot, vision=args.vision)
    rows = run_sweep(grid_setups(BALLS, DIRECTIONS, base), jobs=args.jobs)
    summary = summarise(rows)
    write_csv(rows, args.out.with_suffix(".csv"))
    command = "python benchmarks/sweep_kicks.py " + " ".join(sys.argv[1:])
    text = [f"# Kick sweep ({args.formulation}, foot {args.foot}, vision {args.vision})", "",
            "Ball positions in the stand frame (midway between the soles), directions in degrees.", "",
            f"Command: `{command.strip()}`  ", f"Date: {datetime.date.today()}  ",
            f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}", "",
            "## Summary", "", "```json", json.dumps(summary, indent=2), "```", "", "## Kicks", "",
            markdown_table(rows), ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
