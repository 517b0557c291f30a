"""Sweep of kicks over ball positions × directions (ground-truth ball or the robot's camera).

    python benchmarks/sweep_kicks.py [--jobs 2] [--vision truth|camera] [--out benchmarks/results/sweep_truth]

The requests are ball positions × directions, kept where the reference planner can reach
them (some foot's grid holds the foot target and a retraction point with ĝ ≥ g_hat_min): that is
the reachable region. The others are listed apart (no foot reaches them without walking) and are
also run with ``--all``. Writes ``<out>.csv`` and ``<out>.md`` (the table, the summary and this
command) and prints the summary. The bar: ≥ 90 % kicked, the rest aborted with a reason, no fall.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from wbc_kick.experiments.sweep import (
    json_block,
    markdown_table,
    provenance,
    reachable_setups,
    run_sweep,
    summarise,
    write_csv,
)
from wbc_kick.session.setup import KickSetup

# Ball centres in the stand frame (midway between the soles; --foot auto picks the kicking foot):
# in front of each foot, from its inner to its outer edge, at three distances.
BALLS = [(x, y) for x in (0.15, 0.18, 0.21) for y in (-0.09, -0.07, -0.05, 0.05, 0.07, 0.09)]
DIRECTIONS = [-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/sweep_truth"))
    parser.add_argument("--formulation", default="osqp")
    parser.add_argument("--foot", default="auto", choices=("left", "right", "auto"))
    parser.add_argument("--vision", default="truth", choices=("truth", "camera"))
    parser.add_argument("--all", action="store_true", help="also run the requests outside the reachable region")
    args = parser.parse_args()
    base = KickSetup(formulation=args.formulation, foot=args.foot, vision=args.vision)
    inside, outside = reachable_setups(BALLS, DIRECTIONS, base)
    rows = run_sweep(inside + outside if args.all else inside, jobs=args.jobs)
    summary = {**summarise(rows), "outside_reachable_region": len(outside),
               "balls": len(BALLS), "directions": DIRECTIONS}
    write_csv(rows, args.out.with_suffix(".csv"))
    text = [f"# Kick sweep ({args.formulation}, foot {args.foot}, vision {args.vision})", "",
            "Ball positions in the stand frame (midway between the soles), directions in degrees.",
            f"{len(inside)} of {len(inside) + len(outside)} ball × direction requests lie in the reachable region "
            "(the reference planner reaches them with some foot); "
            + ("all are run." if args.all else "those are run, the rest are listed below."), "",
            *provenance("benchmarks/sweep_kicks.py"), "## Summary", "", *json_block(summary), "## Kicks", "",
            markdown_table(rows), "",
            "## Outside the reachable region (no foot reaches them without walking)", "",
            ", ".join(f"({x:g}, {y:g}) {d:+g}°" for (x, y), d in ((o.ball_xy, o.direction_deg) for o in outside))
            or "none", ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
