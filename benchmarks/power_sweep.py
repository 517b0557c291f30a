"""Kick power: ball speed, roll distance, real foot speed at contact and direction error against
``--power`` (execution speed scale), default kick.

    python benchmarks/power_sweep.py [--powers 0.25,0.5,0.75,1.0] [--vision truth] \
        [--json benchmarks/results/power_sweep.json]

Prints a Markdown table (one row per power) from real closed-loop kicks and writes the rows as JSON.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

from wbc_kick.control.config import KickConfig
from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup

KEYS = ("outcome", "ball_speed_mps", "ball_distance_m", "foot_speed_at_contact_mps", "direction_error_deg",
        "capture_point_margin_min_m")


def power_sweep(powers: list[float], vision: str = "truth") -> list[dict[str, Any]]:
    """One default kick per power; the figures of each."""
    rows = []
    for power in powers:
        config = replace(KickConfig(), power=power)
        result = run_kick(KickSetup(config=config, vision=vision))
        rows.append({"power": power, "execution_speed_mps": round(config.execution_speed * power, 3),
                     **{k: result[k] for k in KEYS}})
    return rows


def markdown(rows: list[dict[str, Any]]) -> str:
    lines = ["| power | execution speed [m/s] | outcome | ball speed [m/s] | roll distance [m] "
             "| foot speed at contact [m/s] | direction error [°] | capture-point margin min [m] |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['power']:.2f} | {r['execution_speed_mps']:.2f} | " + " | ".join(str(r[k]) for k in KEYS) + " |"
              for r in rows]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--powers", default="0.25,0.5,0.75,1.0")
    parser.add_argument("--vision", default="truth", choices=("truth", "camera"))
    parser.add_argument("--json", type=Path, help="write the rows here")
    args = parser.parse_args()
    rows = power_sweep([float(p) for p in args.powers.split(",")], args.vision)
    print(markdown(rows))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"command": "python benchmarks/power_sweep.py --json " + str(args.json),
                                         "vision": args.vision, "rows": rows}, indent=2, allow_nan=False) + "\n")


if __name__ == "__main__":
    main()
