"""The nominal randomized set: many seeded kicks inside the reachable region, nominal robot.

    python benchmarks/nominal_set.py [--kicks 200] [--jobs 2] [--seed 0] [--out benchmarks/results/nominal]

Ball positions (stand frame, in front of both feet) and directions (−45°…45°) are drawn
uniformly; a draw is kept when the reference planner reaches it with some foot (the reachable
region, as in ``sweep_kicks.py``) until ``--kicks`` are kept. Ground-truth ball, no sensor noise,
no model mismatch, the default formulation. Writes ``<out>.csv`` (resumable with ``--resume``: rerun to finish an
interrupted set) and ``<out>.md`` and prints the summary. The bar: 0 falls.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from wbc_kick.experiments.sweep import (
    json_block,
    markdown_table,
    provenance,
    random_reachable_setups,
    run_sweep,
    summarise,
)
from wbc_kick.session.setup import KickSetup


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kicks", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/nominal"))
    parser.add_argument("--resume", action="store_true",
                        help="keep the rows of <out>.csv made by this code for these set-ups, run the rest")
    args = parser.parse_args()
    setups, draws = random_reachable_setups(args.kicks, args.seed, KickSetup(foot="auto"))
    rows = run_sweep(setups, jobs=args.jobs, csv_path=args.out.with_suffix(".csv"), resume=args.resume)
    kicked = [r for r in rows if r["outcome"] == "kicked"]
    errors = np.abs([r["direction_error_deg"] for r in kicked])
    lateral = np.array([r["lateral_deviation_max_m"] for r in kicked])
    summary = {**summarise(rows), "draws": draws,
               "direction_error_deg_median": round(float(np.median(errors)), 3) if errors.size else None,
               "direction_error_deg_p90": round(float(np.percentile(errors, 90)), 3) if errors.size else None,
               "lateral_deviation_m_median": round(float(np.median(lateral)), 4) if lateral.size else None,
               "bar_zero_falls": "met" if not any(r["fell"] for r in rows) else "MISSED"}
    text = [f"# Nominal randomized set ({len(rows)} kicks)", "",
            f"{len(rows)} kicks drawn uniformly (balls x 0.14–0.22 m, y −0.10–0.10 m in the stand frame, "
            f"directions −45°…45°) inside the reachable region ({draws} draws); true ball, nominal robot.", "",
            *provenance("benchmarks/nominal_set.py"), "## Summary", "", *json_block(summary), "## Kicks", "",
            markdown_table(rows), ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
