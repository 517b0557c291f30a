"""How far short of p_r the retraction ends, and what stops it, over the nominal draw.

    python benchmarks/retraction_reach.py [--kicks 200] [--seed 0] [--jobs 2] [--json FILE]
                                          [--kick-model default|none|FILE] [kick variant flags]

Each kick of the nominal draw (``nominal_set.py``'s set-ups: same seed, same requests) is run with
the default kick (or the variant the flags set), and at the start of its execution it records how
far the toe is from p_r, the argmax of f_δ it retracted to (horizontal distance [m]), and which leg
joints sit within ``LIMIT_MARGIN`` of a joint limit in the controller's joint targets. The summary groups the kicks
by the swing they make, with the kicking foot mirrored to the left:

- ``turned_in``: the request needed the grid's turned-in cells (``turned_in_needed``);
- ``across``: kicked more than 15° across the body (towards the support foot);
- ``outward``: kicked more than 15° outward;
- ``straight``: the rest.

Per group: the shortfall's median and p90, the share of kicks that stop more than 3 cm short, the
share whose kicking ankle's roll is at its limit, the median roll of the ball and the median
|direction error|, and Spearman's ρ of shortfall against roll distance over every kicked ball.

Why: the physical grids were verified with the controller following each cell's stage-1 posture
(``KickConfig.cell_posture`` on, a deep crouch on the support leg far out); the kicks run with it
off, so the far cells f_δ prefers are in the grid but out of the kick's reach.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.cli.args import add_kick_options, kick_config, kick_model_choice
from wbc_kick.errors import WbcKickError
from wbc_kick.experiments.sweep import Row, random_reachable_setups, result_row, run_sweep
from wbc_kick.paths import check_output_path
from wbc_kick.session.setup import KickSetup

#: A joint target this close to a limit [rad] counts as sitting on it.
LIMIT_MARGIN = 0.01
#: A request kicked this far across the body or outward [deg] is an across or outward swing.
SIDEWAYS_DEG = 15.0
#: A retraction ending farther than this from p_r [m] counts as stopped short.
SHORT_M = 0.03
GROUPS = ("straight", "outward", "across", "turned_in")


def swing_group(foot: str, direction_deg: float, turned_in_needed: bool) -> str:
    """The group of a swing of ``foot`` along ``direction_deg`` (module doc)."""
    if turned_in_needed:
        return "turned_in"
    outward = direction_deg if foot == "left" else -direction_deg
    return "outward" if outward > SIDEWAYS_DEG else "across" if outward < -SIDEWAYS_DEG else "straight"


def retraction_row(setup: KickSetup) -> Row:
    """Run one kick; its sweep row plus the retraction's end (module doc)."""
    from wbc_kick.control.phase import Phase
    from wbc_kick.model import nao_data as nd
    from wbc_kick.session.kick_session import KickSession

    session = KickSession(setup)
    controller = session.controller
    while not session.finished and controller.phase is not Phase.EXECUTION:
        session.step()
    shortfall, at_limit = None, []
    plan, toe = controller.plan, controller.execution_start_toe
    if controller.phase is Phase.EXECUTION and plan is not None and toe is not None and controller.u is not None:
        shortfall = float(np.linalg.norm((toe - plan.retraction.point)[:2]))
        u, lower, upper = controller.u, controller.lower, controller.upper
        at_limit = [joint.name for k, joint in enumerate(nd.ACTUATED_JOINTS)
                    if joint.name[1:].startswith(("Hip", "Knee", "Ankle"))
                    and (u[k] - lower[k] < LIMIT_MARGIN or upper[k] - u[k] < LIMIT_MARGIN)]
    row = result_row(setup, session.run())
    kick_ankle = ("L" if row["foot"] == "left" else "R") + "AnkleRoll"
    row.update({"group": swing_group(str(row["foot"]), setup.direction_deg, bool(row.get("turned_in_needed"))),
                "retraction_shortfall_m": None if shortfall is None else round(shortfall, 4),
                "joints_at_limit": at_limit, "kick_ankle_roll_at_limit": kick_ankle in at_limit})
    return row


def _round(value: Any) -> float:
    return round(float(value), 3)


def group_summary(rows: Sequence[Row]) -> dict[str, Any]:
    """The figures of one group (module doc)."""
    swung = [r for r in rows if r["retraction_shortfall_m"] is not None]
    kicked = [r for r in rows if r["outcome"] == "kicked"]
    shortfall = np.array([r["retraction_shortfall_m"] for r in swung])
    summary: dict[str, Any] = {"kicks": len(rows), "swung": len(swung), "kicked": len(kicked)}
    if swung:
        summary.update({
            "shortfall_m_median": _round(np.median(shortfall)), "shortfall_m_p90": _round(np.percentile(shortfall, 90)),
            f"stopped_short_{int(SHORT_M * 100)}cm_fraction": _round(np.mean(shortfall > SHORT_M)),
            "kick_ankle_roll_at_limit_fraction": _round(np.mean([r["kick_ankle_roll_at_limit"] for r in swung]))})
    if kicked:
        summary.update({
            "ball_distance_m_median": _round(np.median([r["ball_distance_m"] for r in kicked])),
            "direction_error_deg_median": _round(np.median(np.abs([r["direction_error_deg"] for r in kicked])))})
    return summary


def summarise_reach(rows: Sequence[Row]) -> dict[str, Any]:
    """Per-group figures and ρ(shortfall, roll distance) over every kicked ball."""
    from scipy.stats import spearmanr

    kicked = [r for r in rows if r["outcome"] == "kicked" and r["retraction_shortfall_m"] is not None]
    rho = spearmanr([r["retraction_shortfall_m"] for r in kicked],
                    [r["ball_distance_m"] for r in kicked]) if len(kicked) > 2 else None
    return {"all": group_summary(rows),
            **{group: group_summary([r for r in rows if r["group"] == group]) for group in GROUPS},
            "shortfall_distance_spearman": None if rho is None else _round(rho.statistic)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kicks", type=int, default=200, help="requests of the nominal draw (default 200)")
    parser.add_argument("--seed", type=int, default=0, help="the nominal draw's seed (default 0)")
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--json", type=Path, default=Path("benchmarks/results/retraction_reach.json"))
    parser.add_argument("--kick-model", type=kick_model_choice, default="default", metavar="default|none|FILE")
    parser.add_argument("--no-progress", action="store_true")
    add_kick_options(parser)
    args = parser.parse_args(argv)
    try:
        if args.kicks < 1:
            raise WbcKickError(f"--kicks must be ≥ 1, got {args.kicks}")
        out = check_output_path(args.json, (".json",), "--json file")
    except WbcKickError as exc:
        print(f"retraction_reach.py: error: {exc}", file=sys.stderr)
        return 2
    base = KickSetup(foot="auto", kick_model=args.kick_model, config=kick_config(args))
    setups, _ = random_reachable_setups(args.kicks, args.seed, base)
    rows = run_sweep(setups, jobs=args.jobs, progress=not args.no_progress, row=retraction_row)
    command = " ".join(["python benchmarks/retraction_reach.py", *(argv if argv is not None else sys.argv[1:])])
    report = {"command": command,
              "kicks": args.kicks, "seed": args.seed, "limit_margin_rad": LIMIT_MARGIN,
              "kick_model": str(args.kick_model) if args.kick_model is not None else None, **base.config.variant(),
              "summary": summarise_reach(rows), "rows": rows}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1, default=str))
    print(json.dumps(report["summary"], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
