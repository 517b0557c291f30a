"""A ball that rolls during the kick: the default kick with the camera, the ball set rolling
0.05 s into the retraction at a seeded velocity up to 0.2 m/s in any direction.

    python benchmarks/moving_ball.py [--trials 12] [--jobs 2] [--seed 0] [--out benchmarks/experiments/moving_ball]
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import sys
from pathlib import Path

from wbc_kick.robustness import moving_ball_experiment
from wbc_kick.sweep import markdown_table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=12)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/experiments/moving_ball"))
    args = parser.parse_args()
    report = moving_ball_experiment(args.trials, jobs=args.jobs, seed=args.seed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps(report, indent=2))
    command = "python benchmarks/moving_ball.py " + " ".join(sys.argv[1:])
    text = ["# Moving ball", "", f"Command: `{command.strip()}`  ", f"Date: {datetime.date.today()}  ",
            f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}", "",
            "```json", json.dumps(report["summary"], indent=2), "```", "",
            markdown_table(report["rows"], tuple(report["rows"][0])), ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print("\n".join(text[6:]))


if __name__ == "__main__":
    main()
