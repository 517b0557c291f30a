"""The obstacle experiment: the default kick with an opponent's leg (a 30 mm cylinder) at seeded
places around the kicking foot, clear of both feet and of the ball.

    python benchmarks/obstacle.py [--trials 20] [--jobs 2] [--seed 0] [--out benchmarks/results/obstacle]

Prints and writes (``<out>.json``, ``<out>.md``) the outcomes and the least distance between the
kicking foot/shank and the obstacle during each kick (MuJoCo's geom distance; ≤ 0 is a touch).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from wbc_kick.experiments.robustness import obstacle_experiment
from wbc_kick.experiments.sweep import write_experiment_report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/obstacle"))
    args = parser.parse_args()
    report = obstacle_experiment(args.trials, jobs=args.jobs, seed=args.seed)
    print(write_experiment_report(args.out, "Obstacle", report, "benchmarks/obstacle.py"))

if __name__ == "__main__":
    main()
