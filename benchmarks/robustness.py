"""Robustness: the largest push survived (bisection, stabiliser on and off) and sweeps of camera
pixel noise, camera latency and model-mismatch magnitude.

    python benchmarks/robustness.py [--jobs 2] [--kicks 10] [--out benchmarks/results/robustness]

Pushes: the default kick under the default mismatch, pushed on the torso 0.3 s into the
retraction for 50 ms, towards 0° (forward), 90° (left), 180°, 270°; the largest impulse [N·s]
that does not make the robot fall, by bisection on [0, 4] N·s (7 halvings). Sweeps: the same
``--kicks`` requests drawn inside the reachable region at each level. Writes ``<out>.json`` and
``<out>.md`` and prints the tables.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from wbc_kick.experiments.robustness import push_experiment, sensitivity_sweeps
from wbc_kick.experiments.sweep import json_block, markdown_table, provenance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--kicks", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/robustness"))
    args = parser.parse_args()
    pushes = push_experiment(jobs=args.jobs, seed=args.seed)
    sweeps = sensitivity_sweeps(kicks=args.kicks, jobs=args.jobs, seed=args.seed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps({"pushes": pushes, "sweeps": sweeps}, indent=2))
    push_columns = ("direction_deg", "stabilizer", "largest_push_ns", "resolution_ns")
    sweep_columns = ("parameter", "value", "kicks", "kicked", "aborted", "fell", "direction_error_deg_median")
    text = ["# Robustness", "", *provenance("benchmarks/robustness.py"),
            "## Largest push survived [N·s]", "", *json_block(pushes["summary"]),
            markdown_table(pushes["rows"], push_columns), "",
            f"## Sensitivity ({args.kicks} kicks per level, drawn inside the reachable region)", "",
            markdown_table(sweeps, sweep_columns), ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print("\n".join(text[6:]))


if __name__ == "__main__":
    main()
