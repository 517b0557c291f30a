"""Why the accuracy map's requests that are not kicked are not: how close p_f comes to the support sole.

    python benchmarks/map_clearance.py [--csv benchmarks/results/map.csv] [--json PATH]

For every request of a map result (``wbc-kick experiment map --csv``) it computes, for each kicking
foot, the distance [m] of eq 2's foot target p_f (the toe centre at contact) from the support sole's
outline in plan view, and keeps the larger of the two feet: the room the better foot has. The toe
itself is a half circle of radius r_f = 44.4 mm around p_f, so below about r_f the kicking toe
overlaps the support foot's outline from above. Prints each outcome's clearance range and the
requests not kicked, nearest first. Reads the CSV only; runs no kick.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

from wbc_kick.model.balls import BALLS, DEFAULT_BALL
from wbc_kick.model.frames import STAND_HALF_WIDTH
from wbc_kick.model.nao_data import FOOT_FRONT_RADIUS
from wbc_kick.model.support import sole_footprint
from wbc_kick.reach.aim import support_clearance
from wbc_kick.reach.request import KickRequest, kick_geometry


def clearance(x: float, y: float, direction_deg: float, ball_radius: float) -> dict[str, float]:
    """p_f's distance [m] from the support sole per kicking foot, a stand-frame request (x, y) [m]."""
    out = {}
    for foot, support, shift in (("left", "right", STAND_HALF_WIDTH), ("right", "left", -STAND_HALF_WIDTH)):
        geometry = kick_geometry(KickRequest.planar(x, y + shift, direction_deg, ball_radius), ball_radius)
        out[foot] = round(support_clearance(geometry.foot_target, sole_footprint(support)), 4)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", type=Path, default=Path("benchmarks/results/map.csv"))
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    radius = BALLS[DEFAULT_BALL].radius
    rows = []
    with args.csv.open() as stream:
        for row in csv.DictReader(stream):
            x, y, d = float(row["ball_x"]), float(row["ball_y"]), float(row["direction_deg"])
            per_foot = clearance(x, y, d, radius)
            rows.append({"ball_xy": [x, y], "direction_deg": d, "outcome": row["outcome"],
                         "abort_reason": row["abort_reason"] or None, "foot": row["foot"],
                         "clearance_m": max(per_foot.values()), "clearance_per_foot_m": per_foot})
    rows.sort(key=lambda r: r["clearance_m"])
    outcomes = sorted({(r["outcome"], r["abort_reason"]) for r in rows}, key=str)
    summary = {}
    for outcome, reason in outcomes:
        values = [r["clearance_m"] for r in rows if (r["outcome"], r["abort_reason"]) == (outcome, reason)]
        label = outcome if reason is None else f"{outcome} ({reason})"
        summary[label] = {"requests": len(values), "clearance_min_m": min(values), "clearance_max_m": max(values)}
        print(f"{label:28s} {len(values):4d} requests, p_f {min(values) * 1e3:5.1f}–{max(values) * 1e3:5.1f} mm "
              "from the support sole")
    print(f"toe radius r_f = {FOOT_FRONT_RADIUS * 1e3:.1f} mm; not kicked, nearest first:")
    for r in rows:
        if r["outcome"] != "kicked":
            print(f"  ball {r['ball_xy']} {r['direction_deg']:+5.0f}°  {r['outcome']:8s} {r['abort_reason'] or '':14s}"
                  f" {r['clearance_m'] * 1e3:5.1f} mm")
    if args.json is not None:
        command = f"python benchmarks/map_clearance.py --csv {args.csv} --json {args.json}"
        args.json.write_text(json.dumps({"command": command, "summary": summary, "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
