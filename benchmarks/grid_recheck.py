"""Stage 2 redone under the current physics, cell by cell against the committed physical grids.

    python benchmarks/grid_recheck.py [--foot left|right|both] [--yaw-momentum W] [--dwell-ticks N]
                                      [--kick-posture] [--layers K,K,...] [--jobs 2] [--json FILE] [--save DIR]

The committed physical grids were verified in MuJoCo once, and extended later with the turned-in
cells (README, "Reachable space"). When the scene's physics changes (session 16: the elliptic
friction cone), this script verifies every stage-1 cell again the same way, first the cells that
are not turned in, then the turned-in ones as an extension, and counts the cells whose verdict
changed, with the reasons of the committed and the new verdicts. ``--save DIR`` writes the new
grids there (``physical_<foot>.npz``), to be committed if they are to replace the old ones.
``--yaw-momentum W`` verifies at that weight of the vertical angular momentum task
(:attr:`~wbc_kick.experiments.physical_grid.PhysicalGridSpec.yaw_momentum`; the committed grids
were verified at 2), ``--dwell-ticks N`` gives each cell N control ticks instead of 8, ``--kick-posture``
holds the kick's own posture instead of each cell's stage-1 one (the kicks run so), ``--layers``
only those z-layers (the others are not compared).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

from wbc_kick.errors import ConfigError
from wbc_kick.experiments.physical_grid import PhysicalGridSpec, generate_physical_grid
from wbc_kick.paths import check_output_path
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_file import CELL_REASONS
from wbc_kick.reach.planner import grid_file, without_turned_in


def recheck(foot: str, spec: PhysicalGridSpec, jobs: int,
            layers: list[int] | None = None) -> tuple[ReachableGrid, dict[str, object]]:
    """The new physical grid of ``foot`` and its comparison with the committed one."""
    kinematic = ReachableGrid.load(grid_file("kinematic", foot))
    committed = ReachableGrid.load(grid_file("physical", foot))
    started = time.perf_counter()
    first = generate_physical_grid(without_turned_in(kinematic), spec, jobs=jobs, layers=layers)
    new = generate_physical_grid(kinematic, spec, jobs=jobs, layers=layers, extend=first)
    seconds = time.perf_counter() - started
    visited = kinematic.occupancy.copy()
    if layers is not None:
        visited[:, :, [k for k in range(visited.shape[2]) if k not in layers]] = False
    assert committed.reason is not None and new.reason is not None
    changed = visited & (committed.occupancy != new.occupancy)
    transitions = Counter(f"{CELL_REASONS[a]} -> {CELL_REASONS[b]}"
                          for a, b in zip(committed.reason[changed], new.reason[changed], strict=True))
    kept_old, kept_new = committed.occupancy & visited, new.occupancy & visited
    summary = {"foot": foot, "yaw_momentum_weight": new.meta["yaw_momentum_weight"], "dwell_ticks": spec.dwell_ticks,
               "cell_posture": spec.cell_posture,
               "stage1_cells": int(visited.sum()), "kept_committed": int(kept_old.sum()),
               "kept_new": int(kept_new.sum()), "kept_both": int((kept_old & kept_new).sum()),
               "verdicts_changed": int(changed.sum()),
               "agreement": round(1.0 - float(changed.sum()) / max(int(visited.sum()), 1), 4),
               "changed_by_reason": dict(transitions.most_common()),
               "reasons_new": dict(Counter(CELL_REASONS[r] for r in new.reason[visited]).most_common()),
               "seconds": round(seconds, 1)}
    return new, summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--foot", choices=("left", "right", "both"), default="both")
    parser.add_argument("--yaw-momentum", type=float, default=None, help="weight while verifying (default: the kick's)")
    parser.add_argument("--dwell-ticks", type=int, default=PhysicalGridSpec.dwell_ticks,
                        help="control ticks at each cell (default: the committed grids' 8)")
    parser.add_argument("--kick-posture", action="store_true",
                        help="verify with the kick's own posture (cell_posture off) instead of each cell's stage-1 one")
    parser.add_argument("--layers", type=str, default=None, help="comma-separated z-layer indices (default: all)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", type=Path, default=Path("benchmarks/results/grid_recheck.json"))
    parser.add_argument("--save", type=Path, default=None, help="write the new grids into this folder")
    args = parser.parse_args(argv)
    try:
        spec = PhysicalGridSpec(dwell_ticks=args.dwell_ticks, yaw_momentum=args.yaw_momentum,
                                cell_posture=not args.kick_posture)
        layers = None if args.layers is None else [int(k) for k in args.layers.split(",")]
        check_output_path(args.json, (".json",))
        if args.save is not None:
            args.save.mkdir(parents=True, exist_ok=True)
    except (ConfigError, OSError, ValueError) as error:
        print(f"grid_recheck.py: error: {error}", file=sys.stderr)
        return 2
    feet = ("left", "right") if args.foot == "both" else (args.foot,)
    summaries = []
    for foot in feet:
        grid, summary = recheck(foot, spec, args.jobs, layers)
        summaries.append(summary)
        if args.save is not None:
            grid.save(args.save / f"physical_{foot}.npz")
    report = {"command": "python benchmarks/grid_recheck.py " + " ".join(argv or sys.argv[1:]), "feet": summaries}
    args.json.write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
