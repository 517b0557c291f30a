"""Benchmark of the per-tick formulations (thin wrapper of :mod:`wbc_kick.bench.benchmark`).

Prints the Markdown report and the ratio of each formulation's tick p50 to osqp's and to
placo's (measured in the same run, on the same recorded ticks), so figures from different
machines compare by their ratios.

Usage::

    python benchmarks/bench_formulations.py                               # all formulations, 4 kicks
    python benchmarks/bench_formulations.py --formulations osqp,daqp,grid --kicks 2 --ticks 100 \\
        --json out/bench.json --markdown out/bench.md --plot out/bench.png
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

from wbc_kick.bench.benchmark import run_benchmark
from wbc_kick.bench.report import save_report, tick_ratios, to_markdown
from wbc_kick.cli.bench import add_bench_arguments, config_from_args
from wbc_kick.errors import WbcKickError


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_bench_arguments(parser)
    args = parser.parse_args()
    try:
        report = run_benchmark(config_from_args(args))
    except WbcKickError as exc:  # a bad option: one line naming what is allowed, exit status 2
        parser.error(str(exc))
    for path in save_report(report, args.json, args.markdown, args.plot):
        print(f"wrote {path}")
    print(to_markdown(report))
    ratios = tick_ratios(report)
    print("Tick p50 ratios (same run, same ticks):")
    for name, peers in ratios.items():
        text = ", ".join(f"{ratio:.2f}× {peer}" for peer, ratio in peers.items()) or "no peer measured"
        print(f"  {name:<20} {text}")


if __name__ == "__main__":
    main()
