"""Stage 2 redone under the current physics, cell by cell against the committed physical grids.

    python benchmarks/grid_recheck.py [--foot left|right|both] [--jobs 2] [--json FILE] [--save DIR]

The committed physical grids were verified in MuJoCo once, and extended later with the turned-in
cells (README, "Reachable space"). When the scene's physics changes (session 16: the elliptic
friction cone), this script verifies every stage-1 cell again the same way, first the cells that
are not turned in, then the turned-in ones as an extension, and counts the cells whose verdict
changed, with the reasons of the committed and the new verdicts. ``--save DIR`` writes the new
grids there (``physical_<foot>.npz``), to be committed if they are to replace the old ones.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

from wbc_kick.errors import ConfigError
from wbc_kick.experiments.physical_grid import generate_physical_grid
from wbc_kick.paths import check_output_path
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_file import CELL_REASONS
from wbc_kick.reach.planner import grid_file, without_turned_in


def recheck(foot: str, jobs: int) -> tuple[ReachableGrid, dict[str, object]]:
    """The new physical grid of ``foot`` and its comparison with the committed one."""
    kinematic = ReachableGrid.load(grid_file("kinematic", foot))
    committed = ReachableGrid.load(grid_file("physical", foot))
    started = time.perf_counter()
    first = generate_physical_grid(without_turned_in(kinematic), jobs=jobs)
    new = generate_physical_grid(kinematic, jobs=jobs, extend=first)
    seconds = time.perf_counter() - started
    visited = kinematic.occupancy
    assert committed.reason is not None and new.reason is not None
    changed = visited & (committed.occupancy != new.occupancy)
    transitions = Counter(f"{CELL_REASONS[a]} -> {CELL_REASONS[b]}"
                          for a, b in zip(committed.reason[changed], new.reason[changed], strict=True))
    summary = {"foot": foot, "stage1_cells": int(visited.sum()), "kept_committed": committed.reachable_count,
               "kept_new": new.reachable_count, "kept_both": int((committed.occupancy & new.occupancy).sum()),
               "verdicts_changed": int(changed.sum()),
               "agreement": round(1.0 - float(changed.sum()) / max(int(visited.sum()), 1), 4),
               "changed_by_reason": dict(transitions.most_common()),
               "reasons_new": dict(Counter(CELL_REASONS[r] for r in new.reason[visited]).most_common()),
               "seconds": round(seconds, 1)}
    return new, summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--foot", choices=("left", "right", "both"), default="both")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", type=Path, default=Path("benchmarks/results/grid_recheck.json"))
    parser.add_argument("--save", type=Path, default=None, help="write the new grids into this folder")
    args = parser.parse_args(argv)
    try:
        check_output_path(args.json, (".json",))
        if args.save is not None:
            args.save.mkdir(parents=True, exist_ok=True)
    except (ConfigError, OSError) as error:
        print(f"grid_recheck.py: error: {error}", file=sys.stderr)
        return 2
    feet = ("left", "right") if args.foot == "both" else (args.foot,)
    summaries = []
    for foot in feet:
        grid, summary = recheck(foot, args.jobs)
        summaries.append(summary)
        if args.save is not None:
            grid.save(args.save / f"physical_{foot}.npz")
    report = {"command": "python benchmarks/grid_recheck.py " + " ".join(argv or sys.argv[1:]), "feet": summaries}
    args.json.write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
