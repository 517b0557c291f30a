"""Kick power: ball speed, roll distance, real foot speed at contact and direction error against
``--power`` (execution speed scale), default kick.

    python benchmarks/power_sweep.py [--powers 0.25,0.5,0.75,1.0] [--vision truth]

Prints a Markdown table (one row per power) from real closed-loop kicks.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from wbc_kick.control.config import KickConfig
from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--powers", default="0.25,0.5,0.75,1.0")
    parser.add_argument("--vision", default="truth", choices=("truth", "camera"))
    args = parser.parse_args()
    print("| power | execution speed [m/s] | outcome | ball speed [m/s] | roll distance [m] "
          "| foot speed at contact [m/s] | direction error [°] | capture-point margin min [m] |")
    print("|---|---|---|---|---|---|---|---|")
    for power in (float(p) for p in args.powers.split(",")):
        config = replace(KickConfig(), power=power)
        r = run_kick(KickSetup(config=config, vision=args.vision))
        print(f"| {power:.2f} | {config.execution_speed * power:.2f} | {r['outcome']} | {r['ball_speed_mps']} | "
              f"{r['ball_distance_m']} | {r['foot_speed_at_contact_mps']} | {r['direction_error_deg']} | "
              f"{r['capture_point_margin_min_m']} |")


if __name__ == "__main__":
    main()
