"""How far the support sole turns and slides during a kick (the support-foot twist of issue #12).

    python benchmarks/support_twist.py [--ball X,Y] [--direction DEG] [--json PATH]

Runs one kick with the true ball and records, after every control tick, the support sole's yaw
[deg] and its horizontal place [mm] in the world, relative to where it stood when the kick began.
Prints the largest turn and slide, and their values at the end of each phase.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from wbc_kick.model.stance import SOLE_FRAME, other_foot
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import DEFAULT_BALL_XY, KickSetup


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ball", default=",".join(f"{v:g}" for v in DEFAULT_BALL_XY), help="x,y [m] in Σ_sup")
    parser.add_argument("--direction", type=float, default=0.0, help="[deg]")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    x, y = (float(v) for v in args.ball.split(","))
    session = KickSession(KickSetup(ball_xy=(x, y), direction_deg=args.direction, vision="truth"))
    site = session.sim.data.site(SOLE_FRAME[other_foot(session.controller.foot)])

    def pose() -> tuple[float, np.ndarray]:
        R = site.xmat.reshape(3, 3)
        return math.degrees(math.atan2(R[1, 0], R[0, 0])), site.xpos[:2].copy()

    yaw0, xy0 = pose()
    rows: list[dict[str, object]] = []
    while not session.finished:
        session.step()
        yaw, xy = pose()
        rows.append({"t_s": round(float(session.sim.data.time), 3), "phase": session.phase,
                     "yaw_deg": round(yaw - yaw0, 3), "slide_mm": round(1000 * float(np.linalg.norm(xy - xy0)), 2)})
    session.close()
    result = session.result()
    ends = {}
    for row in rows:
        ends[row["phase"]] = row
    summary = {"outcome": result["outcome"], "yaw_deg_max_abs": max(abs(float(r["yaw_deg"])) for r in rows),
               "slide_mm_max": max(float(r["slide_mm"]) for r in rows), "at_phase_end": ends}
    print(json.dumps(summary, indent=2))
    if args.json:
        args.json.write_text(json.dumps({**summary, "ticks": rows}, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
