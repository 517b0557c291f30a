"""How much a kick's outcome moves when the ball moves by a fraction of a millimetre.

    python benchmarks/ball_shift.py [--ball X,Y] [--direction DEG] [--step MM] [--jobs 2] [--json PATH]

Kicks the same request (true ball, foot auto, stand frame, the committed kick model) with the ball
shifted on a 3 × 3 lattice of ``--step`` [mm] and prints each kick's direction error, commanded
direction and ball speed, and the spread. A spread far above the shift's geometric effect
(≈ step / distance to the ball) means the kick is sensitive to its initial state: no model of the
swing can then aim it better than that spread.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
from joblib import Parallel, delayed

from wbc_kick.session.setup import KickSetup


def _kick(x: float, y: float, direction: float) -> dict[str, Any]:
    from wbc_kick.session.kick_session import run_kick

    r = run_kick(KickSetup(ball_xy=(x, y), direction_deg=direction, vision="truth", foot="auto"))
    keep = ("outcome", "direction_error_deg", "direction_commanded_deg", "ball_speed_mps")
    return {"ball_xy": [round(x, 5), round(y, 5)], **{k: r[k] for k in keep}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ball", default="0.16,0.05", help="x,y [m] in the stand frame")
    parser.add_argument("--direction", type=float, default=0.0, help="[deg]")
    parser.add_argument("--step", type=float, default=0.3, help="lattice step [mm]")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    x0, y0 = (float(v) for v in args.ball.split(","))
    step = args.step / 1000.0
    places = [(x0 + i * step, y0 + j * step) for i in (-1, 0, 1) for j in (-1, 0, 1)]
    rows = Parallel(n_jobs=args.jobs)(delayed(_kick)(x, y, args.direction) for x, y in places)
    errors = np.array([r["direction_error_deg"] for r in rows if r["outcome"] == "kicked"])
    summary = {"command": f"python benchmarks/ball_shift.py --ball {args.ball} --direction {args.direction:g} "
                          f"--step {args.step:g}", "kicked": int(errors.size), "kicks": len(rows),
               "direction_error_deg_mean": round(float(errors.mean()), 3) if errors.size else None,
               "direction_error_deg_std": round(float(errors.std()), 3) if errors.size else None,
               "direction_error_deg_range": [round(float(errors.min()), 3), round(float(errors.max()), 3)]
               if errors.size else None}
    for r in rows:
        print(r)
    print(json.dumps(summary, indent=2))
    if args.json:
        args.json.write_text(json.dumps({**summary, "kicks_detail": rows}, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
