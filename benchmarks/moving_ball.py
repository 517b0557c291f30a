"""A ball that rolls during the kick: the default kick with the camera, the ball set rolling
0.05 s into the retraction at a seeded velocity up to 0.2 m/s in any direction.

    python benchmarks/moving_ball.py [--trials 12] [--jobs 2] [--seed 0] [--out benchmarks/results/moving_ball]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from wbc_kick.experiments.robustness import moving_ball_experiment
from wbc_kick.experiments.sweep import write_experiment_report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=12)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/moving_ball"))
    args = parser.parse_args()
    report = moving_ball_experiment(args.trials, jobs=args.jobs, seed=args.seed)
    print(write_experiment_report(args.out, "Moving ball", report, "benchmarks/moving_ball.py"))

if __name__ == "__main__":
    main()
