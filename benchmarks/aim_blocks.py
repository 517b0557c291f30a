"""Which of the aim's conditions keeps a kick from a command that reaches its request.

    python benchmarks/aim_blocks.py [--kicks 100] [--seed 8] [--within 0.5] [--json FILE] [kick options]

Runs a nominal-set draw (true ball, foot auto; ``--seed`` as in ``nominal_set.py``, so use a
development seed, not 0–2) and watches the aim at each execution's start
(:func:`wbc_kick.reach.aim.aim_kick`; kicks run one after another in this process so the aim can be
observed). For every kick whose commanded direction is predicted more than 1° off the request, it
counts the candidates predicted within ``--within`` degrees of the request and which condition
rejected them: outside the training range (``domain``), a more crooked swing (``straight``), p_f
too near the support sole (``clear``), an unreachable swing (``reach``); ``fixes`` counts the kicks
that lifting that one condition alone would let reach the request.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import wbc_kick.reach.aim as aim
from wbc_kick.cli.args import add_kick_options, kick_config, kick_flags
from wbc_kick.errors import ConfigError
from wbc_kick.experiments.sweep import random_reachable_setups
from wbc_kick.paths import check_output_path
from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup

CONDITIONS = ("domain", "straight", "clear", "reach")


def _watch(last: list[dict[str, np.ndarray]]) -> None:
    """Wrap the aim so that each call leaves its candidates' condition masks in ``last``."""
    original = aim.aim_kick

    def watched(model: Any, request: Any, toe: Any, foot: str, ball_radius: float, reachable: Any,
                toe_lift: float = 0.0, **limits: Any) -> aim.AimedKick:
        scan = aim.scan_aim(model, request, toe, foot, ball_radius, toe_lift, **limits)
        last[:] = [{"near": scan.miss_deg, "domain": scan.in_domain, "straight": scan.straight, "clear": scan.clear,
                    "reach": np.array([reachable(g) for g in scan.geometries])}]
        return original(model, request, toe, foot, ball_radius, reachable, toe_lift=toe_lift, **limits)

    aim.aim_kick = watched  # type: ignore[assignment]  # aim_in_grid looks it up in the module at each call


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kicks", type=int, default=100)
    parser.add_argument("--seed", type=int, default=8)
    parser.add_argument("--within", type=float, default=0.5, help="a candidate 'reaches' within this [deg]")
    parser.add_argument("--json", type=Path, default=None)
    add_kick_options(parser)
    args = parser.parse_args(argv)
    if args.kicks < 1 or args.within <= 0.0:
        parser.error("--kicks must be ≥ 1 and --within > 0")
    if args.json is not None:
        try:
            check_output_path(args.json, (".json",), "--json")
        except ConfigError as exc:
            parser.error(str(exc))
    last: list[dict[str, np.ndarray]] = []
    _watch(last)
    base = KickSetup(foot="auto", config=kick_config(args))
    setups, _ = random_reachable_setups(args.kicks, args.seed, base)
    rows, counts = [], Counter[str]()
    for setup in tqdm(setups, desc="kicks", unit="kick"):
        last.clear()
        result = run_kick(setup)
        if not last or result["direction_predicted_deg"] is None:
            continue
        masks = last[0]
        missed = abs(result["direction_predicted_deg"] - setup.direction_deg) > 1.0
        row = {"ball_xy": list(setup.ball_xy), "direction_deg": setup.direction_deg, "outcome": result["outcome"],
               "direction_error_deg": result["direction_error_deg"], "best_missed": missed}
        if missed:
            good = masks["near"] <= args.within
            passes = {c: masks[c] for c in CONDITIONS}
            row["fixes"] = [c for c in CONDITIONS
                            if (good & np.all([passes[o] for o in CONDITIONS if o != c], axis=0)).any()]
            counts["best_missed"] += 1
            counts["no_candidate_within"] += int(not good.any())
            counts.update(f"fixes_{c}" for c in row["fixes"])
        rows.append(row)
    errors = [abs(r["direction_error_deg"]) for r in rows if r["best_missed"] and r["direction_error_deg"] is not None]
    median = float(np.median(errors)) if errors else None
    summary = {"kicks": len(rows), **counts, "best_missed_error_deg_median": median,
               "command": f"python benchmarks/aim_blocks.py --kicks {args.kicks} --seed {args.seed} "
                          f"--within {args.within:g}{kick_flags(args)}"}
    print(json.dumps(summary, indent=1))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
