"""``wbc-kick kick``: one simulated kick, the README's main job."""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from wbc_kick.cli.args import (
    add_kick_options,
    emit_json,
    finite_float,
    float_list,
    float_within,
    kick_config,
    kick_model_choice,
    output_file,
    seed_int,
)
from wbc_kick.control.config import KINEMATICS_BACKENDS
from wbc_kick.paths import FIGURE_SUFFIXES, TRAJECTORY_SUFFIXES, VIDEO_SUFFIXES


def _cmd_kick(args: argparse.Namespace) -> int:
    from wbc_kick.control.config import StabilizerConfig
    from wbc_kick.errors import ConfigError
    from wbc_kick.reach.obstacle import Obstacle
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    if len(args.ball) != 2:
        raise ConfigError(f"--ball takes X,Y [m], got {len(args.ball)} numbers")
    if args.obstacle is not None and len(args.obstacle) != 3:
        raise ConfigError(f"--obstacle takes X,Y,RADIUS [m], got {len(args.obstacle)} numbers")
    config = kick_config(args, power=args.power, retraction_mode=args.retraction_mode, kinematics=args.kinematics,
                         stabilizer=StabilizerConfig(enabled=not args.no_stabilizer))
    setup = KickSetup(ball_xy=(args.ball[0], args.ball[1]), direction_deg=args.direction, foot=args.foot,
                      formulation=args.formulation, config=config, mismatch=args.mismatch, seed=args.seed,
                      ball=args.ball_model, vision=args.vision, grid_stage=args.grid,
                      obstacle=None if args.obstacle is None else Obstacle(*args.obstacle), kick_model=args.kick_model)
    if args.viewer and not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise ConfigError("--viewer needs a display (DISPLAY is not set); use --video PATH for headless video")
    session = KickSession(setup, video=args.video, trajectory=args.trajectory, camera_video=args.camera_video)
    if args.viewer:
        from wbc_kick.session.viewer import run_in_viewer

        result = run_in_viewer(session)
    else:
        result = session.run()
    if args.plot is not None:
        from wbc_kick.plots.kick import save_kick_figure

        save_kick_figure(session, args.plot)
    emit_json(result, args.json)
    return 0


def register(sub: Any) -> None:
    """Add ``kick`` to the ``wbc-kick`` parser."""
    import formulations
    from wbc_kick.model.balls import BALLS
    from wbc_kick.session.setup import DEFAULT_BALL_XY
    from wbc_kick.sim.mismatch import MISMATCH_PRESETS

    kick = sub.add_parser(
        "kick", help="one simulated kick (ball, direction, foot, formulation); JSON result",
        description="Kick the ball in the requested direction. Coordinates in metres in the support-foot frame "
                    "(with --foot auto: the stand frame midway between the soles); direction in degrees, 0 ahead, "
                    "positive to the left. With no arguments: a ball in front of the left foot, straight ahead.")
    kick.add_argument("--ball", type=float_list, default=DEFAULT_BALL_XY, help="ball X,Y [m] (default 0.16,0.10)")
    kick.add_argument("--direction", type=finite_float, default=0.0, help="kick direction [deg] (default 0)")
    kick.add_argument("--foot", choices=("left", "right", "auto"), default="left", help="kicking foot")
    kick.add_argument("--formulation", choices=formulations.names(), default=formulations.DEFAULT,
                      help="per-tick solver")
    kick.add_argument("--no-stabilizer", action="store_true", help="switch the body-inclination control off")
    kick.add_argument("--mismatch", choices=sorted(MISMATCH_PRESETS), default="none",
                      help="model mismatch between controller and simulated robot")
    kick.add_argument("--power", type=float_within(0.0, 1.0, low_open=True), default=1.0,
                      help="execution speed scale (0, 1]")
    kick.add_argument("--retraction-mode", choices=("climb", "ascent", "argmax"), default="climb",
                      help="hill-climb of f_δ over the grid cells (default), f_δ gradient ascent inside the QP, "
                           "or tracking of the grid argmax")
    kick.add_argument("--kinematics", choices=KINEMATICS_BACKENDS, default="compiled",
                      help="the tick's kinematics and QP build: the model's tree compiled to C (default; "
                           "Pinocchio and numpy where no C compiler runs) or Pinocchio and numpy")
    kick.add_argument("--vision", choices=("camera", "truth"), default="camera",
                      help="where the ball estimate comes from: the robot's camera (default) or ground truth")
    kick.add_argument("--camera-video", type=output_file(*VIDEO_SUFFIXES),
                      help="write what the robot saw, with detection and estimate")
    kick.add_argument("--obstacle", type=float_list, help="an opponent's leg: a cylinder X,Y,RADIUS [m] on the floor")
    kick.add_argument("--grid", choices=("physical", "kinematic"), default="physical",
                      help="which committed reachable grids the kick plans in (default: physically verified)")
    kick.add_argument("--kick-model", type=kick_model_choice, default="default", metavar="default|none|FILE",
                      help="the kick model that aims the swing (default: the committed one; none: no correction)")
    add_kick_options(kick)
    kick.add_argument("--seed", type=seed_int, default=0, help="seed of the sensor noise and mismatch (≥ 0)")
    kick.add_argument("--ball-model", choices=sorted(BALLS), default="orange")
    kick.add_argument("--video", type=output_file(*VIDEO_SUFFIXES), help="write an mp4/gif of the kick")
    kick.add_argument("--viewer", action="store_true",
                      help="watch the kick in the interactive MuJoCo viewer with the video's overlay (needs a display)")
    kick.add_argument("--plot", type=output_file(*FIGURE_SUFFIXES), help="write the traces figure (.png/.svg/.pdf)")
    kick.add_argument("--trajectory", type=output_file(*TRAJECTORY_SUFFIXES),
                      help="write the trajectory (.npz or .csv)")
    kick.add_argument("--json", type=output_file(".json"), help="also write the JSON result to this file")
    kick.set_defaults(handler=_cmd_kick)
