"""OSQP settings on recorded ticks: solve time and iterations against the accuracy they cost.

Records the first ``--kicks`` kicks of the benchmark's standard set with the default formulation
(``osqp``), then solves each kick's ticks in order (warm-started, as the controller does) once per
settings variant, and once with daqp, whose active-set solution is exact to rounding. Prints, per
variant: solve p50 / p99 [µs] and their ratio to the default measured in the same run, iterations
p50 / mean, the relative difference ‖x − x_daqp‖ / ‖x_daqp‖ (p50, p90, max), and on how many ticks
the polish gave the solution, at once or after ADMM was refined to 1e-5, and on how many the last
tick's active set did (``reused``: no ADMM). The variants are
interleaved kick by kick, so that the machine's drifting speed affects them alike.

Usage::

    python benchmarks/osqp_settings.py                          # 4 kicks, up to 400 ticks each
    python benchmarks/osqp_settings.py --kicks 2 --json out/osqp_settings.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import formulations
from formulations.osqp_qp import OsqpFormulation
from wbc_kick.bench.replay import record_kick
from wbc_kick.bench.setup import SCENARIO_SETS, machine_info, rotated

#: The variants compared with the formulation's default (``formulations.osqp_qp``: the last tick's
#: active set, corrected up to ACTIVE_SET_CHANGES times, and ADMM to 1e-3 then the polish where it is
#: not optimal). The ADMM variants run ADMM on every tick (``reuse_active_set: False``, the
#: ``osqp-admm`` row): ``polish: False`` is ADMM alone (to 1e-5 unless the variant sets eps); ADMM
#: alone with check_termination 10 was the default before session 13, ADMM and the polish every tick
#: before session 20.
_EVERY_TICK = {"reuse_active_set": False}
VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "ADMM + polish every tick (osqp-admm)": _EVERY_TICK,
    "last active set, no corrections": {"active_set_changes": 0},
    "every tick: check_termination 10": {**_EVERY_TICK, "check_termination": 10},
    "every tick: polish after ADMM to 1e-4": {**_EVERY_TICK, "eps_abs": 1e-4, "eps_rel": 1e-4},
    "every tick: polish after ADMM to 1e-2": {**_EVERY_TICK, "eps_abs": 1e-2, "eps_rel": 1e-2},
    "ADMM alone (eps 1e-5, check_termination 10)": {"polish": False, "check_termination": 10},
    "ADMM alone, check_termination 5": {"polish": False, "check_termination": 5},
    "ADMM alone, eps 1e-4, check_termination 10": {"polish": False, "eps_abs": 1e-4, "eps_rel": 1e-4,
                                                   "check_termination": 10},
}


def compare(kicks: int, ticks: int, progress: bool = True) -> dict[str, Any]:
    """The comparison's rows (one per variant) over ``kicks`` recorded kicks of ≤ ``ticks`` ticks."""
    scenarios = SCENARIO_SETS["standard"][:kicks]
    recorded = [record_kick(s, ticks) for s in tqdm(scenarios, desc="recording", disable=not progress)]
    samples: dict[str, dict[str, list[float]]] = {name: {"us": [], "iterations": [], "relative": []}
                                                  for name in VARIANTS}
    polish_counts = {name: [0, 0, 0] for name in VARIANTS}  # polished at once, after refining, reused
    for k, kick in enumerate(tqdm(recorded, desc="solving", disable=not progress)):
        daqp = formulations.create("daqp")
        exact = [daqp.solve(t.problem).x for t in kick]
        for name in rotated(list(VARIANTS), k):
            osqp = OsqpFormulation(**VARIANTS[name])
            for tick, x_exact in zip(kick, exact, strict=True):
                start = time.perf_counter()
                solution = osqp.solve(tick.problem)
                samples[name]["us"].append((time.perf_counter() - start) * 1e6)
                samples[name]["iterations"].append(float(solution.iterations or 0))
                scale = max(float(np.linalg.norm(x_exact)), 1e-12)
                samples[name]["relative"].append(float(np.linalg.norm(solution.x - x_exact)) / scale)
            polish_counts[name][0] += osqp.polished
            polish_counts[name][1] += osqp.refined
            polish_counts[name][2] += osqp.reused
    default_p50 = float(np.median(samples["default"]["us"]))
    rows = []
    for name, s in samples.items():
        us, iterations, relative = (np.asarray(s[key]) for key in ("us", "iterations", "relative"))
        rows.append({"variant": name, "settings": VARIANTS[name], "ticks": len(us),
                     "solve_us_p50": round(float(np.median(us)), 1),
                     "solve_us_p99": round(float(np.percentile(us, 99)), 1),
                     "p50_over_default": round(float(np.median(us)) / default_p50, 3),
                     "iterations_p50": float(np.median(iterations)),
                     "iterations_mean": round(float(iterations.mean()), 1),
                     "relative_difference_p50": float(np.median(relative)),
                     "relative_difference_p90": float(np.percentile(relative, 90)),
                     "relative_difference_max": float(relative.max()),
                     "polished": polish_counts[name][0], "polished_after_refining": polish_counts[name][1],
                     "reused": polish_counts[name][2]})
    return {"kicks": [s.label for s in scenarios], "ticks_per_kick": [len(k) for k in recorded], "rows": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kicks", type=int, default=4, help="kicks of the standard set (1–8, default 4)")
    parser.add_argument("--ticks", type=int, default=400, help="at most this many ticks per kick (default 400)")
    parser.add_argument("--json", type=Path, help="write the rows here")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()
    if not 1 <= args.kicks <= len(SCENARIO_SETS["standard"]):
        parser.error(f"--kicks must be 1–{len(SCENARIO_SETS['standard'])}, got {args.kicks}")
    if args.ticks < 1:
        parser.error(f"--ticks must be ≥ 1, got {args.ticks}")
    if args.json is not None:  # checked before the long work
        existing = next(p for p in (args.json.absolute(), *args.json.absolute().parents) if p.exists())
        if existing == args.json.absolute() and existing.is_dir():
            parser.error(f"--json: {args.json} is a folder; give a file name")
        if existing != args.json.absolute() and not existing.is_dir():
            parser.error(f"--json: {existing} is a file, so {args.json} cannot be written")
    report = {"command": f"python benchmarks/osqp_settings.py --kicks {args.kicks} --ticks {args.ticks}"
                         + (f" --json {args.json}" if args.json is not None else ""),
              "machine": machine_info(), **compare(args.kicks, args.ticks, progress=not args.no_progress)}
    print(f"{'variant':46s} {'solve p50':>10s} {'p99':>8s} {'/default':>9s} {'it p50':>7s} {'it mean':>8s} "
          f"{'rel p50':>9s} {'rel p90':>9s} {'rel max':>9s} {'polished':>9s} {'refined':>8s} {'reused':>7s}")
    for r in report["rows"]:
        print(f"{r['variant']:46s} {r['solve_us_p50']:10.1f} {r['solve_us_p99']:8.1f} {r['p50_over_default']:9.3f} "
              f"{r['iterations_p50']:7.0f} {r['iterations_mean']:8.1f} {r['relative_difference_p50']:9.1e} "
              f"{r['relative_difference_p90']:9.1e} {r['relative_difference_max']:9.1e} {r['polished']:9d} "
              f"{r['polished_after_refining']:8d} {r['reused']:7d}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2, allow_nan=False) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
