"""``wbc-kick experiment ...`` and ``wbc-kick tune``: the paper's experiments, the map, tuning."""

from __future__ import annotations

import argparse
from typing import Any

from wbc_kick.cli.args import (
    add_kick_options,
    emit_json,
    finite_float,
    float_list,
    int_at_least,
    jobs_count,
    kick_config,
    kick_model_choice,
    output_file,
    seed_int,
)
from wbc_kick.paths import FIGURE_SUFFIXES


def _cmd_experiment(args: argparse.Namespace) -> int:
    from wbc_kick.experiments.adaptation import adapt_direction, adapt_position, save_adaptation_figure
    from wbc_kick.session.setup import KickSetup

    setup = KickSetup(formulation=args.formulation, vision=args.vision, seed=args.seed, ball=args.ball_model)
    run = adapt_position if args.experiment == "adapt-position" else adapt_direction
    trace = run(setup, hold_s=args.hold)
    if args.plot is not None:
        save_adaptation_figure(trace, args.plot)
    emit_json(trace.to_dict(), args.json)
    return 0


def _cmd_accuracy(args: argparse.Namespace) -> int:
    from wbc_kick.experiments.accuracy import run_accuracy, save_accuracy_figure
    from wbc_kick.session.setup import KickSetup
    from wbc_kick.sim.world import NoiseConfig

    base = KickSetup(foot="auto", vision=args.vision, noise=NoiseConfig.realistic(), mismatch=args.mismatch,
                     formulation=args.formulation, kick_model=args.kick_model,
                     config=kick_config(args))
    report = run_accuracy(args.kicks, jobs=args.jobs, seed=args.seed, csv_path=args.resume or args.csv,
                          backend=args.backend, scheduler=args.scheduler, base=base, resume=args.resume is not None)
    if args.plot is not None:
        save_accuracy_figure(report, args.plot)
    if args.json is not None:
        emit_json(report, args.json, echo=False)
    emit_json(report["summary"], None)
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from wbc_kick.experiments.accuracy_map import public, run_accuracy_map, save_accuracy_map
    from wbc_kick.session.setup import KickSetup

    config = kick_config(args)
    report = run_accuracy_map(base=KickSetup(foot="auto", vision=args.vision, formulation=args.formulation,
                                             kick_model=args.kick_model, config=config),
                              jobs=args.jobs, csv_path=args.resume or args.csv, resume=args.resume is not None)
    if args.plot is not None:
        save_accuracy_map(report, args.plot)
    if args.json is not None:
        emit_json(public(report), args.json, echo=False)
    emit_json(report["summary"], None)
    return 0


def _cmd_stabilizer(args: argparse.Namespace) -> int:
    from wbc_kick.experiments.stabilizer import public, run_stabilizer_experiment, save_stabilizer_figure

    report = run_stabilizer_experiment(args.mismatch, tuple(range(args.seeds)), args.payloads)
    if args.plot is not None:
        save_stabilizer_figure(report, args.plot)
    emit_json(public(report), args.json)
    return 0


def _cmd_tune(args: argparse.Namespace) -> int:
    from wbc_kick.experiments.tuning import tune

    emit_json(tune(args.trials, args.storage, args.study, args.kicks, args.heldout, args.seed), args.json)
    return 0


def register(sub: Any) -> None:
    """Add ``experiment`` and ``tune`` to the ``wbc-kick`` parser."""
    import formulations
    from wbc_kick.experiments.stabilizer import DEFAULT_PAYLOADS
    from wbc_kick.model.balls import BALLS
    from wbc_kick.sim.mismatch import MISMATCH_PRESETS

    experiment = sub.add_parser("experiment",
                                help="the paper's experiments (VI.A adapt-position, VI.B adapt-direction)")
    esub = experiment.add_subparsers(dest="experiment", required=True, metavar="NAME")
    for name, text in (("adapt-position", "hold the retraction while the ball moves between positions (Fig. 8)"),
                       ("adapt-direction", "hold the retraction while the direction changes 0° → −45° (Fig. 9)")):
        exp = esub.add_parser(name, help=text, description=text)
        exp.add_argument("--formulation", choices=formulations.names(), default=formulations.DEFAULT)
        exp.add_argument("--vision", choices=("camera", "truth"), default="camera")
        exp.add_argument("--hold", type=finite_float, default=2.0, help="seconds between changes [s]")
        exp.add_argument("--seed", type=seed_int, default=0)
        exp.add_argument("--ball-model", choices=sorted(BALLS), default="orange")
        exp.add_argument("--plot", type=output_file(*FIGURE_SUFFIXES),
                         help="foot target and real foot over time (.png/.svg/.pdf)")
        exp.add_argument("--json", type=output_file(".json"), help="also write the JSON summary here")
        exp.set_defaults(handler=_cmd_experiment)

    from wbc_kick.experiments.sweep import BACKENDS

    acc = esub.add_parser("accuracy", help="direction accuracy over many kicks (paper VI.C, Fig. 10)")
    acc.add_argument("--kicks", type=int_at_least(1), default=50)
    acc.add_argument("--jobs", type=jobs_count, default=1, help="parallel trials (joblib processes)")
    acc.add_argument("--backend", choices=BACKENDS, default="loky", help="joblib backend (dask: a Dask cluster)")
    acc.add_argument("--scheduler", help="Dask scheduler address for --backend dask")
    rows = acc.add_mutually_exclusive_group()
    rows.add_argument("--csv", type=output_file(".csv"), help="write the trial rows here as they finish (a new file)")
    rows.add_argument("--resume", type=output_file(".csv"), metavar="CSV",
                      help="resume from this CSV: keep its rows made by this code for these set-ups, run the rest")
    acc.add_argument("--vision", choices=("camera", "truth"), default="camera")
    acc.add_argument("--mismatch", choices=sorted(MISMATCH_PRESETS), default="default")
    acc.add_argument("--formulation", choices=formulations.names(), default=formulations.DEFAULT)
    acc.add_argument("--kick-model", type=kick_model_choice, default="default", metavar="default|none|FILE",
                        help="the kick model that aims the swing (none: no correction)")
    add_kick_options(acc)
    acc.add_argument("--seed", type=seed_int, default=0)
    acc.add_argument("--plot", type=output_file(*FIGURE_SUFFIXES))
    acc.add_argument("--json", type=output_file(".json"), help="the summary and every kick (with its ball trace)")
    acc.set_defaults(handler=_cmd_accuracy)
    amap = esub.add_parser("map", help="success, direction error and ĝ over ball positions × directions")
    amap.add_argument("--jobs", type=jobs_count, default=1, help="parallel trials (joblib processes)")
    rows = amap.add_mutually_exclusive_group()
    rows.add_argument("--csv", type=output_file(".csv"), help="write the trial rows here as they finish (a new file)")
    rows.add_argument("--resume", type=output_file(".csv"), metavar="CSV",
                      help="resume from this CSV: keep its rows made by this code for these set-ups, run the rest")
    amap.add_argument("--vision", choices=("camera", "truth"), default="truth")
    amap.add_argument("--formulation", choices=formulations.names(), default=formulations.DEFAULT)
    add_kick_options(amap)
    amap.add_argument("--kick-model", type=kick_model_choice, default="default", metavar="default|none|FILE",
                        help="the kick model that aims the swing (none: no correction)")
    amap.add_argument("--plot", type=output_file(*FIGURE_SUFFIXES), help="the three heatmaps (.png/.svg/.pdf)")
    amap.add_argument("--json", type=output_file(".json"), help="the summary and every request")
    amap.set_defaults(handler=_cmd_map)
    stab = esub.add_parser("stabilizer", help="two feet → one leg with and without the stabiliser (Figs. 6, 7)")
    stab.add_argument("--mismatch", choices=sorted(MISMATCH_PRESETS), default="default")
    stab.add_argument("--seeds", type=int_at_least(1), default=3, help="seeds 0..N-1 of the mismatch")
    stab.add_argument("--payloads", type=float_list, default=DEFAULT_PAYLOADS,
                      help="unmodelled torso payloads [kg], comma-separated (each within [0, 1])")
    stab.add_argument("--plot", type=output_file(*FIGURE_SUFFIXES))
    stab.add_argument("--json", type=output_file(".json"))
    stab.set_defaults(handler=_cmd_stabilizer)

    tune = sub.add_parser("tune", help="tune δ, stabiliser gains, speeds and margins with Optuna")
    tune.add_argument("--trials", type=int_at_least(1), default=20)
    tune.add_argument("--storage", default="sqlite:///out/tune.db", help="Optuna storage URL (SQLite, PostgreSQL...)")
    tune.add_argument("--study", default="wbc-kick")
    tune.add_argument("--kicks", type=int_at_least(1), default=4, help="training kicks per trial")
    tune.add_argument("--heldout", type=int_at_least(1), default=4, help="held-out kicks for the final comparison")
    tune.add_argument("--seed", type=seed_int, default=0)
    tune.add_argument("--json", type=output_file(".json"))
    tune.set_defaults(handler=_cmd_tune)
