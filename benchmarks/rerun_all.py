"""Rerun every committed result under ``benchmarks/results/`` (and the README's pictures), then write
the tables: the behaviour runs first, the timing runs last, so that the timings are taken with the
machine to themselves.

    MUJOCO_GL=egl python benchmarks/rerun_all.py            # everything, in order (~45 min on 2 cores)
    python benchmarks/rerun_all.py --list                   # the commands, numbered
    MUJOCO_GL=egl python benchmarks/rerun_all.py --from 31  # resume at command 31

Each command is the one the README's and the experiments table's rows name (a test checks that the
tables name no command missing here). The kick models and their training rounds are not rerun:
they are inputs, fitted by ``wbc-kick kickmodel fit`` as the README describes. The run stops at the
first command that fails, naming it and how to resume.
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
R = "benchmarks/results"
_SESSION19 = "--foot-retraction 200 --across-lean 0"
_TILTED = f"{_SESSION19} --foot-tilt-retraction 0.5 --kick-model {R}/kick_model_tilted_retraction.json"
_M26 = f"{_SESSION19} --kick-model {R}/kick_model_m26.json"
_HANDS_HANGING = ("--arm-abduction 0 --yaw-momentum 2 --max-foot-yaw-in 0.1 --far-reach-yaw 0 --no-turned-in-swing "
                  f"--kick-model {R}/kick_model_hands_hanging.json")
_TURNED_MODEL = f"--turned-in --kick-model {R}/kick_model_turned_in.json"

_TUNE = f"wbc-kick tune --trials 16 --kicks 6 --heldout 12 --storage sqlite:///out/tune.db --json {R}/tuning.json"
#: Files removed before a command runs (a study that must start afresh).
FRESH = {_TUNE: "out/tune.db"}
#: The commands, in order.
COMMANDS: tuple[str, ...] = (
    f"python benchmarks/ball_roll.py --json {R}/ball_roll.json",
    "python benchmarks/nominal_set.py --kicks 200 --jobs 2",
    f"python benchmarks/nominal_set.py --kicks 200 --jobs 2 --kick-model none --out {R}/nominal_no_model",
    f"python benchmarks/nominal_set.py --kicks 200 --jobs 2 --turned-in --out {R}/nominal_turned_in",
    f"python benchmarks/nominal_set.py --kicks 200 --jobs 2 {_TURNED_MODEL} --out {R}/nominal_turned_in_model",
    f"python benchmarks/nominal_set.py --kicks 200 --jobs 2 {_HANDS_HANGING} --out {R}/nominal_hands_hanging",
    f"python benchmarks/nominal_set.py --kicks 200 --jobs 2 {_M26} --out {R}/nominal_session19",
    f"python benchmarks/nominal_set.py --kicks 300 --jobs 2 --seed 1 --out {R}/nominal_seed1",
    f"python benchmarks/nominal_set.py --kicks 300 --jobs 2 --seed 2 --out {R}/nominal_seed2",
    f"wbc-kick experiment accuracy --kicks 50 --jobs 2 --csv {R}/accuracy.csv --plot {R}/accuracy.png "
    f"--json {R}/accuracy.json",
    f"wbc-kick experiment accuracy --kicks 50 --jobs 2 --kick-model none --csv {R}/accuracy_no_model.csv "
    f"--json {R}/accuracy_no_model.json",
    f"wbc-kick experiment accuracy --kicks 50 --jobs 2 {_HANDS_HANGING} --csv {R}/accuracy_hands_hanging.csv "
    f"--json {R}/accuracy_hands_hanging.json",
    f"wbc-kick experiment accuracy --kicks 50 --jobs 2 {_M26} --csv {R}/accuracy_session19.csv "
    f"--json {R}/accuracy_session19.json",
    f"wbc-kick experiment map --jobs 2 --csv {R}/map.csv --plot {R}/map.png --json {R}/map.json",
    f"wbc-kick experiment map --jobs 2 --kick-model none --csv {R}/map_no_model.csv --json {R}/map_no_model.json",
    f"wbc-kick experiment map --jobs 2 --turned-in --csv {R}/map_turned_in.csv --json {R}/map_turned_in.json",
    f"wbc-kick experiment map --jobs 2 {_TURNED_MODEL} --csv {R}/map_turned_in_model.csv "
    f"--json {R}/map_turned_in_model.json",
    f"wbc-kick experiment map --jobs 2 {_HANDS_HANGING} --csv {R}/map_hands_hanging.csv "
    f"--json {R}/map_hands_hanging.json",
    f"wbc-kick experiment map --jobs 2 {_M26} --csv {R}/map_session19.csv --json {R}/map_session19.json",
    f"python benchmarks/precision_breakoff.py --csv {R}/nominal.csv {R}/map.csv --thresholds 3,5,8 "
    f"--json {R}/precision_breakoff.json",
    f"python benchmarks/map_clearance.py --csv {R}/map_turned_in.csv --json {R}/map_clearance.json",
    f"python benchmarks/aim_blocks.py --kicks 100 --seed 8 --json {R}/aim_blocks.json",
    "python benchmarks/retraction_reach.py --kicks 200 --jobs 2",
    f"python benchmarks/nominal_set.py --kicks 200 --jobs 2 {_TILTED} --out {R}/nominal_tilted_retraction",
    f"wbc-kick experiment accuracy --kicks 50 --jobs 2 {_TILTED} --csv {R}/accuracy_tilted_retraction.csv "
    f"--json {R}/accuracy_tilted_retraction.json",
    f"wbc-kick experiment map --jobs 2 {_TILTED} --csv {R}/map_tilted_retraction.csv "
    f"--json {R}/map_tilted_retraction.json",
    f"python benchmarks/retraction_reach.py --kicks 200 --jobs 2 {_TILTED} "
    f"--json {R}/retraction_reach_tilted_retraction.json",
    "python benchmarks/moving_ball.py --trials 12 --jobs 2",
    "python benchmarks/obstacle.py --trials 20 --jobs 2",
    f"wbc-kick experiment stabilizer --seeds 5 --plot {R}/stabilizer.png --json {R}/stabilizer.json",
    "python benchmarks/robustness.py --jobs 2 --kicks 10",
    "python benchmarks/sweep_kicks.py --jobs 2",
    f"python benchmarks/sweep_kicks.py --vision camera --out {R}/sweep_camera --jobs 2",
    f"wbc-kick experiment adapt-position --plot {R}/adapt_position.png --json {R}/adapt_position.json",
    f"wbc-kick experiment adapt-direction --plot {R}/adapt_direction.png --json {R}/adapt_direction.json",
    f"python benchmarks/ball_shift.py --ball 0.16,0.05 --direction 0 --step 0.3 --json {R}/ball_shift_default.json",
    f"python benchmarks/ball_shift.py --ball 0.18,0.07 --direction -30 --step 0.3 --json {R}/ball_shift_turned.json",
    f"python benchmarks/support_twist.py --json {R}/support_twist.json",
    _TUNE,
    "python benchmarks/make_pictures.py",
    # The timing runs, last.
    f"python benchmarks/bench_physics.py --json {R}/physics.json",
    f"python benchmarks/bench_vision.py --frames 100 --repeats 2 --seconds 2 --json {R}/vision.json",
    f"python benchmarks/osqp_settings.py --kicks 8 --json {R}/osqp_settings.json --no-progress",
    f"python benchmarks/bench_formulations.py --kicks 4 --ticks 150 --json {R}/results.json "
    f"--markdown {R}/RESULTS.md --plot {R}/latency.png --no-progress",
    f"python benchmarks/tick_spikes.py --json {R}/tick_spikes.json --no-progress",  # the slow ticks, by cause
    "python benchmarks/regenerate.py",  # the default kicks, the power sweep, then both tables
)

#: The rows ``regenerate.py`` (the last command) reruns itself: the default kicks and the power sweep.
REGENERATED = ("wbc-kick kick", "wbc-kick kick --vision truth",
               f"python benchmarks/power_sweep.py --powers 0.25,0.5,0.75,1 --json {R}/power_sweep.json")


def argv(command: str) -> list[str]:
    """The command's argument list, run with this interpreter (``wbc-kick`` as its module)."""
    words = shlex.split(command)
    if words[0] == "wbc-kick":
        return [sys.executable, "-m", "wbc_kick.cli", *words[1:]]
    if words[0] == "python":
        return [sys.executable, *words[1:]]
    raise ValueError(f"a command starts with python or wbc-kick, got {command!r}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--list", action="store_true", help="print the commands, numbered, and stop")
    parser.add_argument("--from", dest="start", type=int, default=1, help="start at this command (1-based)")
    args = parser.parse_args()
    if not 1 <= args.start <= len(COMMANDS):
        parser.error(f"--from must be 1–{len(COMMANDS)}, got {args.start}")
    if args.list:
        for k, command in enumerate(COMMANDS, start=1):
            print(f"{k:2d}  {command}")
        return 0
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    todo = list(enumerate(COMMANDS, start=1))[args.start - 1:]
    for k, command in tqdm(todo, desc="results", unit="command"):
        fresh = FRESH.get(command)
        if fresh is not None:
            (ROOT / fresh).unlink(missing_ok=True)
            (ROOT / fresh).parent.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        done = subprocess.run(argv(command), cwd=ROOT, env=env, capture_output=True, text=True)
        tqdm.write(f"{k:2d} {time.perf_counter() - start:6.0f} s  {command}")
        if done.returncode != 0:
            tail = "\n".join((done.stdout + done.stderr).splitlines()[-15:])
            print(f"command {k} failed (exit {done.returncode}): {command}\n{tail}\n"
                  f"resume with: python benchmarks/rerun_all.py --from {k}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
