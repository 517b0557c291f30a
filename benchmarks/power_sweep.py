"""Kick power: ball speed and distance against ``--power`` (execution speed scale), default kick.

    python benchmarks/power_sweep.py [--powers 0.4,0.6,0.8,1.0] [--vision truth]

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
    parser.add_argument("--powers", default="0.4,0.6,0.8,1.0")
    parser.add_argument("--vision", default="truth", choices=("truth", "camera"))
    args = parser.parse_args()
    print("| power | execution speed [m/s] | outcome | ball speed [m/s] | distance [m] | direction error [°] |")
    print("|---|---|---|---|---|---|")
    for power in (float(p) for p in args.powers.split(",")):
        config = replace(KickConfig(), power=power)
        r = run_kick(KickSetup(config=config, vision=args.vision))
        print(f"| {power:.1f} | {config.execution_speed * power:.2f} | {r['outcome']} | {r['ball_speed_mps']} | "
              f"{r['ball_distance_m']} | {r['direction_error_deg']} |")


if __name__ == "__main__":
    main()
