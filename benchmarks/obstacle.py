"""The obstacle experiment: the default kick with an opponent's leg (a 30 mm cylinder) at seeded
places around the kicking foot, clear of both feet and of the ball.

    python benchmarks/obstacle.py [--trials 20] [--jobs 2] [--seed 0] [--out benchmarks/experiments/obstacle]

Prints and writes (``<out>.json``, ``<out>.md``) the outcomes and the least distance between the
kicking foot/shank and the obstacle during each kick (MuJoCo's geom distance; ≤ 0 is a touch).
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import sys
from pathlib import Path

from wbc_kick.robustness import obstacle_experiment
from wbc_kick.sweep import markdown_table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/experiments/obstacle"))
    args = parser.parse_args()
    report = obstacle_experiment(args.trials, jobs=args.jobs, seed=args.seed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps(report, indent=2))
    command = "python benchmarks/obstacle.py " + " ".join(sys.argv[1:])
    text = ["# Obstacle", "", f"Command: `{command.strip()}`  ", f"Date: {datetime.date.today()}  ",
            f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}", "",
            "```json", json.dumps(report["summary"], indent=2), "```", "",
            markdown_table(report["rows"], tuple(report["rows"][0])), ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print("\n".join(text[6:]))


if __name__ == "__main__":
    main()
