"""A free ball on the carpet, far from the robot: does it keep its direction, and how far does it roll?

    python benchmarks/ball_roll.py [--speed 2.0] [--json benchmarks/results/ball_roll.json]

For each start direction (0°–45° off the floor's x axis) the ball is set going at ``--speed``, once
rolling without slip and once sliding without spin (as a kicked ball leaves the toe), and simulated
for 12 s. Reported per start: the direction of its whole displacement against the start direction
[deg], the largest distance from its start line over the first 2 m along it [m] (the paper's VI.C
measure), and the distance rolled [m]. Both friction cones run: the scenes' elliptic one and
MuJoCo's default pyramidal one (the scenes' until session 16), under which the friction is
anisotropic and the ball drifts towards the pyramid's diagonals.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import mujoco
import numpy as np

from wbc_kick.errors import ConfigError
from wbc_kick.paths import check_output_path
from wbc_kick.session.metrics import ACCURACY_HORIZON
from wbc_kick.sim.world import SimConfig, Simulation

DIRECTIONS_DEG = (0.0, 10.0, 20.0, 30.0, 45.0)
CONES = {"elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC, "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL}
SECONDS = 12.0


def roll(cone: int, direction_deg: float, speed: float, rolling: bool) -> dict[str, float]:
    """One free ball (module doc)."""
    sim = Simulation(SimConfig())
    sim.model.opt.cone = cone
    radius = float(sim.ball_position()[2])
    start = np.array([0.5, 1.0, radius])  # beside the robot, clear of it
    heading = np.radians(direction_deg)
    line = np.array([np.cos(heading), np.sin(heading)])
    sim.set_ball(start, speed * np.array([*line, 0.0]), rolling=rolling)
    path = []
    for _ in range(round(SECONDS / sim.config.control_dt)):
        sim.step(sim.target)
        path.append(sim.ball_position()[:2] - start[:2])
    rel = np.array(path)
    along = rel @ line
    lateral = np.abs(rel[:, 0] * line[1] - rel[:, 1] * line[0])
    final = rel[-1]
    error = float(np.degrees(np.arctan2(final[1], final[0]))) - direction_deg
    return {"direction_deg": direction_deg, "rolling": rolling, "direction_error_deg": round(error, 3),
            "lateral_deviation_max_m": round(float(lateral[along <= ACCURACY_HORIZON].max()), 4),
            "distance_m": round(float(np.linalg.norm(final)), 3)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed", type=float, default=2.0, help="start speed [m/s] (0.5–4)")
    parser.add_argument("--json", type=Path, default=Path("benchmarks/results/ball_roll.json"))
    args = parser.parse_args(argv)
    try:
        if not 0.5 <= args.speed <= 4.0:
            raise ConfigError(f"--speed must be 0.5–4 m/s, got {args.speed}")
        check_output_path(args.json, (".json",))
    except ConfigError as error:
        print(f"ball_roll.py: error: {error}", file=sys.stderr)
        return 2
    rows = {name: [roll(cone, d, args.speed, rolling) for rolling in (False, True) for d in DIRECTIONS_DEG]
            for name, cone in CONES.items()}
    for name, runs in rows.items():
        for r in runs:
            print(f"{name:9s} {'rolling' if r['rolling'] else 'sliding'} {r['direction_deg']:4.0f}°: "
                  f"direction {r['direction_error_deg']:+6.2f}°, lateral (2 m) {r['lateral_deviation_max_m']:.3f} m, "
                  f"rolled {r['distance_m']:.2f} m")
    report = {"command": "python benchmarks/ball_roll.py " + " ".join(argv or sys.argv[1:]), "speed_mps": args.speed,
              "cones": rows}
    args.json.write_text(json.dumps(report, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
