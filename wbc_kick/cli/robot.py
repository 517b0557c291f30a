"""``wbc-kick stand`` and ``wbc-kick model``: the robot standing, and its model files."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from wbc_kick.cli.args import (
    emit_json,
    non_negative_float,
    output_file,
    seed_int,
)
from wbc_kick.errors import ConfigError
from wbc_kick.paths import TRAJECTORY_SUFFIXES, VIDEO_SUFFIXES


def _cmd_stand(args: argparse.Namespace) -> int:
    from wbc_kick.sim.stand import run_stand
    from wbc_kick.sim.world import NoiseConfig, SimConfig

    noise = NoiseConfig.realistic() if args.noise else NoiseConfig()
    config = SimConfig(ball=args.ball, seed=args.seed, noise=noise)
    if args.viewer:
        return _viewer(config, args.duration)
    result = run_stand(args.duration, config, video=args.video, trajectory=args.trajectory)
    emit_json(result, args.json)
    return 0


def _viewer(config: Any, duration: float) -> int:
    if not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise ConfigError("--viewer needs a display (DISPLAY is not set); use --video PATH for headless video")
    import time

    import mujoco.viewer

    from wbc_kick.sim.video import look_options
    from wbc_kick.sim.world import Simulation

    sim = Simulation(config)
    with mujoco.viewer.launch_passive(sim.model, sim.data) as viewer:
        look_options(viewer.opt)  # the NAO look, as in the video
        end = time.time() + duration
        while viewer.is_running() and time.time() < end:
            sim.step(sim.target)
            viewer.sync()
            time.sleep(sim.config.control_dt)
    return 0



def _cmd_model_generate(args: argparse.Namespace) -> int:
    from wbc_kick.model.files import models_dir
    from wbc_kick.model.generate import write_model_files

    out = args.out if args.out is not None else models_dir() / "nao"
    for path in write_model_files(Path(out)):
        print(path)
    return 0


def _cmd_model_check(args: argparse.Namespace) -> int:
    from wbc_kick.model.files import models_dir
    from wbc_kick.model.generate import stale_files

    stale = stale_files(models_dir() / "nao")
    if stale:
        print(f"stale model files: {', '.join(stale)}; run `wbc-kick model generate`", file=sys.stderr)
        return 1
    print("model files are up to date")
    return 0


def register(sub: Any) -> None:
    """Add ``stand`` and ``model`` to the ``wbc-kick`` parser."""
    from wbc_kick.model.balls import BALLS

    stand = sub.add_parser("stand", help="hold the stand pose in simulation",
                           description="Hold the stand keyframe; print a JSON summary.")
    stand.add_argument("--duration", type=non_negative_float, default=10.0, help="simulated seconds [s] (default 10)")
    stand.add_argument("--seed", type=seed_int, default=0, help="seed of the sensor noise")
    stand.add_argument("--ball", choices=sorted(BALLS), default="orange", help="ball model")
    stand.add_argument("--noise", action="store_true", help="add realistic sensor noise")
    stand.add_argument("--video", type=output_file(*VIDEO_SUFFIXES),
                       help="write an mp4/gif video (headless, MUJOCO_GL=egl)")
    stand.add_argument("--trajectory", type=output_file(*TRAJECTORY_SUFFIXES),
                       help="write the trajectory (.npz or .csv)")
    stand.add_argument("--json", type=output_file(".json"), help="also write the JSON summary to this file")
    stand.add_argument("--viewer", action="store_true", help="open the interactive MuJoCo viewer (needs a display)")
    stand.set_defaults(handler=_cmd_stand)

    model = sub.add_parser("model", help="generate or check the NAO model files")
    msub = model.add_subparsers(dest="model_command", required=True, metavar="ACTION")
    gen = msub.add_parser("generate", help="write nao.urdf, nao.xml and the scenes from nao_data.py")
    gen.add_argument("--out", type=Path, help="output folder (default: the models/nao folder in use)")
    gen.set_defaults(handler=_cmd_model_generate)
    chk = msub.add_parser("check", help="exit 1 when the committed model files are stale")
    chk.set_defaults(handler=_cmd_model_check)
