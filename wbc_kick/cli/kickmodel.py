"""``wbc-kick kickmodel fit|info``: the kick model that aims the swing (:mod:`wbc_kick.reach.kick_model`)."""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

from wbc_kick.cli.args import add_kick_options, int_at_least, jobs_count, kick_config, kick_flags, output_file


def _cmd_fit(args: argparse.Namespace) -> int:
    from wbc_kick.experiments.kick_model_fit import fit_kick_model_from_simulation
    from wbc_kick.reach.kick_model import default_kick_model_file

    out = args.out if args.out is not None else default_kick_model_file()
    include = tuple(args.include or ())
    model = fit_kick_model_from_simulation(args.kicks, seed=args.seed, jobs=args.jobs, csv_path=args.csv,
                                           aim_with=args.aim_with, include=include, config=kick_config(args))
    command = f"wbc-kick kickmodel fit --kicks {args.kicks} --seed {args.seed}{kick_flags(args)}"
    command += f" --aim-with {args.aim_with}" if args.aim_with is not None else ""
    command += "".join(f" --include {p}" for p in include)
    model = replace(model, training={**model.training, "command": command})
    model.save(out)
    print(json.dumps({"file": str(out), **model.training}, indent=2))
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from wbc_kick.reach.kick_model import KickModel, default_kick_model_file

    path = args.path if args.path is not None else default_kick_model_file()
    model = KickModel.load(path)
    info = {"file": str(path), "version": model.version, "model_hash": model.model_hash, "feet": list(model.feet),
            **model.identity, "training": dict(model.training)}
    print(json.dumps(info, indent=2))
    return 0


def existing_file(text: str) -> Path:
    """An argparse type: a file that exists."""
    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"expected an existing file, got {text!r}")
    return path


def register(sub: Any) -> None:
    """Add the ``kickmodel`` subcommand to the ``wbc-kick`` parser."""
    from wbc_kick.experiments.kick_model_fit import TRAINING_SEED

    parser = sub.add_parser("kickmodel", help="fit or inspect the kick model that aims the swing")
    actions = parser.add_subparsers(dest="kickmodel_command", required=True, metavar="ACTION")
    fit = actions.add_parser("fit", help="simulate the training kicks (parallel, progress bar) and fit the model")
    fit.add_argument("--kicks", type=int_at_least(0), default=300,
                     help="new training kicks (default 300; 0: refit the --include rows alone)")
    fit.add_argument("--seed", type=int_at_least(1), default=TRAINING_SEED,
                     help=f"training set seed (default {TRAINING_SEED}; 0 draws the evaluation sets)")
    fit.add_argument("--jobs", type=jobs_count, default=-1, help="worker processes (default: all cores)")
    fit.add_argument("--out", type=output_file(".json"),
                     help="model file (default: the committed models/nao/kick_model.json)")
    fit.add_argument("--csv", type=output_file(".csv"), help="also write the training kicks here")
    add_kick_options(fit)
    fit.add_argument("--aim-with", type=existing_file, metavar="MODEL",
                     help="aim the training kicks with this kick model (a refit on the swings it commands)")
    fit.add_argument("--include", type=existing_file, action="append", metavar="CSV",
                     help="also fit to the kicks of this training CSV (repeatable)")
    fit.set_defaults(handler=_cmd_fit)
    info = actions.add_parser("info", help="print a kick model's metadata and training figures")
    info.add_argument("path", type=Path, nargs="?", help="model file (default: the committed one)")
    info.set_defaults(handler=_cmd_info)
