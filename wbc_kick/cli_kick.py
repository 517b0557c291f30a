"""``wbc-kick kick``: one simulated kick, the README's main job."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def _unit(text: str) -> float:
    value = float(text)
    if not (0.0 < value <= 1.0):
        raise argparse.ArgumentTypeError(f"expected a number in (0, 1], got {text!r}")
    return value


def _cmd_kick(args: argparse.Namespace) -> int:
    from wbc_kick.cli import emit_json
    from wbc_kick.config import KickConfig, StabilizerConfig
    from wbc_kick.errors import ConfigError
    from wbc_kick.obstacle import Obstacle
    from wbc_kick.session import KickSession, KickSetup

    if len(args.ball) != 2:
        raise ConfigError(f"--ball takes X,Y [m], got {len(args.ball)} numbers")
    if args.obstacle is not None and len(args.obstacle) != 3:
        raise ConfigError(f"--obstacle takes X,Y,RADIUS [m], got {len(args.obstacle)} numbers")
    config = KickConfig(power=args.power, retraction_mode=args.retraction_mode,
                        stabilizer=StabilizerConfig(enabled=not args.no_stabilizer))
    setup = KickSetup(ball_xy=(args.ball[0], args.ball[1]), direction_deg=args.direction, foot=args.foot,
                      formulation=args.formulation, config=config, mismatch=args.mismatch, seed=args.seed,
                      ball=args.ball_model, vision=args.vision, grid_stage=args.grid,
                      obstacle=None if args.obstacle is None else Obstacle(*args.obstacle))
    session = KickSession(setup, video=args.video, trajectory=args.trajectory, camera_video=args.camera_video)
    result = session.run()
    if args.plot is not None:
        from wbc_kick.kick_plots import save_kick_figure

        save_kick_figure(session, args.plot)
    emit_json(result, args.json)
    return 0


def _cmd_experiment(args: argparse.Namespace) -> int:
    from wbc_kick.cli import emit_json
    from wbc_kick.experiments import adapt_direction, adapt_position, save_adaptation_figure
    from wbc_kick.session import KickSetup

    setup = KickSetup(formulation=args.formulation, vision=args.vision, seed=args.seed, ball=args.ball_model)
    run = adapt_position if args.experiment == "adapt-position" else adapt_direction
    trace = run(setup, hold_s=args.hold)
    if args.plot is not None:
        save_adaptation_figure(trace, args.plot)
    emit_json(trace.to_dict(), args.json)
    return 0


def _cmd_accuracy(args: argparse.Namespace) -> int:
    from wbc_kick.accuracy import run_accuracy, save_accuracy_figure
    from wbc_kick.cli import emit_json
    from wbc_kick.session import KickSetup
    from wbc_kick.sim import NoiseConfig

    base = KickSetup(foot="auto", vision=args.vision, noise=NoiseConfig.realistic(), mismatch=args.mismatch,
                     formulation=args.formulation)
    report = run_accuracy(args.kicks, jobs=args.jobs, seed=args.seed, csv_path=args.csv, backend=args.backend,
                          scheduler=args.scheduler, base=base)
    if args.plot is not None:
        save_accuracy_figure(report, args.plot)
    if args.json is not None:
        emit_json(report, args.json, echo=False)
    emit_json(report["summary"], None)
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from wbc_kick.accuracy_map import public, run_accuracy_map, save_accuracy_map
    from wbc_kick.cli import emit_json
    from wbc_kick.session import KickSetup

    report = run_accuracy_map(base=KickSetup(foot="auto", vision=args.vision, formulation=args.formulation),
                              jobs=args.jobs, csv_path=args.csv)
    if args.plot is not None:
        save_accuracy_map(report, args.plot)
    if args.json is not None:
        emit_json(public(report), args.json, echo=False)
    emit_json(report["summary"], None)
    return 0


def _cmd_stabilizer(args: argparse.Namespace) -> int:
    from wbc_kick.cli import emit_json
    from wbc_kick.stabilizer_experiment import public, run_stabilizer_experiment, save_stabilizer_figure

    report = run_stabilizer_experiment(args.mismatch, tuple(range(args.seeds)), args.payloads)
    if args.plot is not None:
        save_stabilizer_figure(report, args.plot)
    emit_json(public(report), args.json)
    return 0


def _cmd_tune(args: argparse.Namespace) -> int:
    from wbc_kick.cli import emit_json
    from wbc_kick.tuning import tune

    emit_json(tune(args.trials, args.storage, args.study, args.kicks, args.heldout, args.seed), args.json)
    return 0


def register(sub: Any, float_list: Any, finite_float: Any) -> None:
    """Add ``kick`` to the ``wbc-kick`` parser."""
    import formulations
    from wbc_kick.balls import BALLS
    from wbc_kick.mismatch import MISMATCH_PRESETS
    from wbc_kick.session import DEFAULT_BALL_XY
    from wbc_kick.stabilizer_experiment import DEFAULT_PAYLOADS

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
    kick.add_argument("--power", type=_unit, default=1.0, help="execution speed scale (0, 1]")
    kick.add_argument("--retraction-mode", choices=("ascent", "argmax"), default="ascent",
                      help="f_δ ascent inside the QP (default) or tracking of the grid argmax")
    kick.add_argument("--vision", choices=("camera", "truth"), default="camera",
                      help="where the ball estimate comes from: the robot's camera (default) or ground truth")
    kick.add_argument("--camera-video", type=Path, help="write what the robot saw, with detection and estimate")
    kick.add_argument("--obstacle", type=float_list, help="an opponent's leg: a cylinder X,Y,RADIUS [m] on the floor")
    kick.add_argument("--grid", choices=("physical", "kinematic"), default="physical",
                      help="which committed reachable grids the kick plans in (default: physically verified)")
    kick.add_argument("--seed", type=int, default=0)
    kick.add_argument("--ball-model", choices=sorted(BALLS), default="orange")
    kick.add_argument("--video", type=Path, help="write an mp4/gif of the kick")
    kick.add_argument("--plot", type=Path, help="write the traces figure (.png/.svg/.pdf)")
    kick.add_argument("--trajectory", type=Path, help="write the trajectory (.npz or .csv)")
    kick.add_argument("--json", type=Path, help="also write the JSON result to this file")
    kick.set_defaults(handler=_cmd_kick)

    experiment = sub.add_parser("experiment",
                                help="the paper's experiments (VI.A adapt-position, VI.B adapt-direction)")
    esub = experiment.add_subparsers(dest="experiment", required=True, metavar="NAME")
    for name, text in (("adapt-position", "hold the retraction while the ball moves between positions (Fig. 8)"),
                       ("adapt-direction", "hold the retraction while the direction changes 0° → −45° (Fig. 9)")):
        exp = esub.add_parser(name, help=text, description=text)
        exp.add_argument("--formulation", choices=formulations.names(), default=formulations.DEFAULT)
        exp.add_argument("--vision", choices=("camera", "truth"), default="camera")
        exp.add_argument("--hold", type=finite_float, default=2.0, help="seconds between changes [s]")
        exp.add_argument("--seed", type=int, default=0)
        exp.add_argument("--ball-model", choices=sorted(BALLS), default="orange")
        exp.add_argument("--plot", type=Path, help="foot target and real foot over time (.png/.svg/.pdf)")
        exp.add_argument("--json", type=Path, help="also write the JSON summary here")
        exp.set_defaults(handler=_cmd_experiment)

    from wbc_kick.sweep import BACKENDS

    acc = esub.add_parser("accuracy", help="direction accuracy over many kicks (paper VI.C, Fig. 10)")
    acc.add_argument("--kicks", type=int, default=50)
    acc.add_argument("--jobs", type=int, default=1, help="parallel trials (joblib processes)")
    acc.add_argument("--backend", choices=BACKENDS, default="loky", help="joblib backend (dask: a Dask cluster)")
    acc.add_argument("--scheduler", help="Dask scheduler address for --backend dask")
    acc.add_argument("--csv", type=Path, help="append trial rows here as they finish; rerun to resume")
    acc.add_argument("--vision", choices=("camera", "truth"), default="camera")
    acc.add_argument("--mismatch", choices=sorted(MISMATCH_PRESETS), default="default")
    acc.add_argument("--formulation", choices=formulations.names(), default=formulations.DEFAULT)
    acc.add_argument("--seed", type=int, default=0)
    acc.add_argument("--plot", type=Path)
    acc.add_argument("--json", type=Path, help="the summary and every kick (with its ball trace)")
    acc.set_defaults(handler=_cmd_accuracy)
    amap = esub.add_parser("map", help="success, direction error and ĝ over ball positions × directions")
    amap.add_argument("--jobs", type=int, default=1, help="parallel trials (joblib processes)")
    amap.add_argument("--csv", type=Path, help="append trial rows here as they finish; rerun to resume")
    amap.add_argument("--vision", choices=("camera", "truth"), default="truth")
    amap.add_argument("--formulation", choices=formulations.names(), default=formulations.DEFAULT)
    amap.add_argument("--plot", type=Path, help="the three heatmaps (.png/.svg/.pdf)")
    amap.add_argument("--json", type=Path, help="the summary and every request")
    amap.set_defaults(handler=_cmd_map)
    stab = esub.add_parser("stabilizer", help="two feet → one leg with and without the stabiliser (Figs. 6, 7)")
    stab.add_argument("--mismatch", choices=sorted(MISMATCH_PRESETS), default="default")
    stab.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 of the mismatch")
    stab.add_argument("--payloads", type=float_list, default=DEFAULT_PAYLOADS,
                      help="unmodelled torso payloads [kg], comma-separated (each within [0, 1])")
    stab.add_argument("--plot", type=Path)
    stab.add_argument("--json", type=Path)
    stab.set_defaults(handler=_cmd_stabilizer)

    tune = sub.add_parser("tune", help="tune δ, stabiliser gains, speeds and margins with Optuna")
    tune.add_argument("--trials", type=int, default=20)
    tune.add_argument("--storage", default="sqlite:///out/tune.db", help="Optuna storage URL (SQLite, PostgreSQL...)")
    tune.add_argument("--study", default="wbc-kick")
    tune.add_argument("--kicks", type=int, default=4, help="training kicks per trial")
    tune.add_argument("--heldout", type=int, default=4, help="held-out kicks for the final comparison")
    tune.add_argument("--seed", type=int, default=0)
    tune.add_argument("--json", type=Path)
    tune.set_defaults(handler=_cmd_tune)
