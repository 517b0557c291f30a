"""Which ticks make the whole tick's p99: the slow ticks of the benchmark's replayed kicks, by cause.

Records the first ``--kicks`` kicks of the benchmark's standard set (as ``bench_formulations.py``'s
whole-tick rows do), replays each through a fresh controller of the default formulation ``--repeats``
times, and times every ``KickController.tick`` with its stage times (``TickRecord.stage_times_s``).
A tick slower than ``--factor`` × the p50 is put down to the stage that exceeds its own median by the
most, or to "outside" where the time outside the stages (the machine: preemption, the collector)
exceeds every stage's excess. Prints, per replay, the p50, the p99, their ratio, how many ticks are
over the factor against the 1 % a p99 allows, and those ticks by (phase, cause); with ``--json`` it
writes that and the slowest ticks' stage times.

Usage::

    python benchmarks/tick_spikes.py --json benchmarks/results/tick_spikes.json
    python benchmarks/tick_spikes.py --kicks 2 --repeats 1
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from typing import Any

import numpy as np
from tqdm import tqdm

from wbc_kick.bench.native import RecordedInputs, record_inputs
from wbc_kick.bench.setup import SCENARIO_SETS, machine_info
from wbc_kick.cli.args import output_file
from wbc_kick.control.phase import TICK_STAGES

#: How many of the slowest ticks the JSON lists with their stage times.
SLOWEST = 30


def replay(kicks: list[RecordedInputs]) -> list[tuple[str, float, list[float]]]:
    """(phase, wall time [s], stage times [s]) of every tick of ``kicks``, each replayed through a
    fresh default controller as the benchmark's whole-tick rows replay them."""
    ticks = []
    for kick in kicks:
        controller = kick.make_controller("osqp")
        for reading, ball in kick.inputs:
            if not controller.active and controller.u is not None:
                continue
            phase = controller.phase.value
            start = time.perf_counter()
            controller.tick(reading, ball)
            ticks.append((phase, time.perf_counter() - start, list(controller.records[-1].stage_times_s)))
    return ticks


def classify(ticks: list[tuple[str, float, list[float]]], factor: float) -> dict[str, Any]:
    """The summary of one replay (module doc)."""
    wall = np.array([t[1] for t in ticks]) * 1e6
    stages = np.array([t[2] for t in ticks]) * 1e6
    p50, p99 = float(np.median(wall)), float(np.percentile(wall, 99))
    typical = np.median(stages, axis=0)
    causes: Counter[str] = Counter()
    for i in np.flatnonzero(wall > factor * p50):
        excess = stages[i] - typical
        outside = wall[i] - float(stages[i].sum())
        cause = TICK_STAGES[int(np.argmax(excess))] if float(excess.max()) >= outside else "outside"
        causes[f"{ticks[i][0]} / {cause}"] += 1
    slowest = np.argsort(-wall)[:SLOWEST]
    return {"ticks": len(ticks), "tick_us_p50": round(p50, 1), "tick_us_p99": round(p99, 1),
            "p99_over_p50": round(p99 / p50, 3), "over_factor": int((wall > factor * p50).sum()),
            "allowed_by_p99": len(ticks) // 100, "by_cause": dict(causes.most_common()),
            "slowest": [{"phase": ticks[i][0], "tick_us": round(float(wall[i]), 1),
                         "stages_us": {s: round(float(v), 1) for s, v in zip(TICK_STAGES, stages[i], strict=True)}}
                        for i in slowest]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kicks", type=int, default=4, choices=range(1, 9), metavar="1..8",
                        help="kicks of the standard set (default 4, as the benchmark)")
    parser.add_argument("--repeats", type=int, default=2, choices=range(1, 11), metavar="1..10",
                        help="replays of the kicks (default 2)")
    parser.add_argument("--factor", type=float, default=3.0, help="a slow tick is over this × the p50 (default 3)")
    parser.add_argument("--json", type=output_file(".json"), help="write the summary here")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()
    if not (args.factor > 1.0):
        parser.error(f"--factor must be > 1, got {args.factor}")
    scenarios = SCENARIO_SETS["standard"][: args.kicks]
    kicks = [record_inputs(s) for s in tqdm(scenarios, desc="recording", unit="kick", disable=args.no_progress)]
    replays = [classify(replay(kicks), args.factor)
               for _ in tqdm(range(args.repeats), desc="replays", unit="replay", disable=args.no_progress)]
    for r in replays:
        print(f"p50 {r['tick_us_p50']:.0f} µs, p99 {r['tick_us_p99']:.0f} µs, p99 / p50 {r['p99_over_p50']:.2f}; "
              f"{r['over_factor']} ticks over {args.factor:g}× p50 (a p99 allows {r['allowed_by_p99']}): "
              + ", ".join(f"{k} {v}" for k, v in r["by_cause"].items()))
    if args.json is not None:
        report = {"command": f"python benchmarks/tick_spikes.py --kicks {args.kicks} --repeats {args.repeats} "
                             f"--factor {args.factor:g} --json {args.json}",
                  "machine": machine_info(), "factor": args.factor, "replays": replays}
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2, allow_nan=False) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
