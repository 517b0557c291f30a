"""Fitting the kick model (``wbc-kick kickmodel fit``) from simulated kicks of a training set.

The training set is drawn like the nominal set (balls x 0.14–0.22 m, y −0.10–0.10 m in the stand
frame, directions −45°…45°, true ball, nominal robot, foot auto) but from its own seed, and is
checked to be disjoint from every evaluation set: the nominal set and VI.C draw from seed 0, the
sweeps and the map lie on lattices. The kicks run without a kick model (θ_c = θ*), in parallel
(joblib) with a progress bar; each kicked one gives the swing's features and e = θ_out − θ_c
(mirrored for the right foot, :mod:`wbc_kick.reach.kick_model`).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.control.config import KickConfig
from wbc_kick.errors import ConfigError
from wbc_kick.experiments.sweep import Row, random_reachable_setups, trial_id
from wbc_kick.reach.kick_model import FEATURES, KickModel, fit_kick_model
from wbc_kick.session.setup import KickSetup

#: Seed of the committed model's training set.
TRAINING_SEED = 2026
#: Seeds the evaluation sets draw from (the nominal set and VI.C: 0; the further nominal draws: 1, 2,
#: 300 kicks each); a training set may not use them, nor repeat one of their requests.
EVALUATION_SEEDS = (0, 1, 2)
#: Requests each evaluation seed draws.
EVALUATION_KICKS = {0: 200, 1: 300, 2: 300}
#: Two requests closer than this in ball place [m] and direction [deg] count as the same.
SAME_BALL_M, SAME_DIRECTION_DEG = 1e-3, 0.5
TRAINING_COLUMNS = ("trial", "ball_x", "ball_y", "direction_deg", "foot", "outcome", "direction_commanded_deg",
                    "direction_actual_deg", "error_mirrored_deg", *FEATURES)


def training_setups(kicks: int, seed: int = TRAINING_SEED, aim_with: Path | None = None,
                    config: KickConfig | None = None) -> list[KickSetup]:
    """``kicks`` seeded training set-ups (module doc), checked disjoint from the evaluation sets;
    ``aim_with`` a kick model that aims them (None: the swing along the request);
    ``config`` the kick's configuration (None: the default)."""
    if seed in EVALUATION_SEEDS:
        raise ConfigError(f"seed {seed} draws the evaluation sets; pick another training seed "
                          f"(not one of {EVALUATION_SEEDS})")
    base = KickSetup(foot="auto", kick_model=aim_with, config=config or KickConfig())
    setups = random_reachable_setups(kicks, seed, base)[0]
    for evaluation_seed in EVALUATION_SEEDS:
        evaluation = random_reachable_setups(EVALUATION_KICKS[evaluation_seed], evaluation_seed,
                                             KickSetup(foot="auto", kick_model=None))[0]
        assert_disjoint(setups, evaluation)
    return setups


def assert_disjoint(training: list[KickSetup], evaluation: list[KickSetup]) -> None:
    """ConfigError if a training request repeats an evaluation request (same place and direction)."""
    if not training or not evaluation:
        return
    ball = np.array([s.ball_xy for s in evaluation])
    direction = np.array([s.direction_deg for s in evaluation])
    for s in training:
        same = (np.linalg.norm(ball - np.array(s.ball_xy), axis=1) < SAME_BALL_M) & (
            np.abs(direction - s.direction_deg) < SAME_DIRECTION_DEG)
        if same.any():
            raise ConfigError(f"training request {s.ball_xy}, {s.direction_deg:.2f}° repeats an evaluation request")


def training_row(setup: KickSetup) -> Row:
    """One training kick (run here; the worker's entry point)."""
    from wbc_kick.session.kick_session import run_kick

    result = run_kick(setup)
    row: dict[str, Any] = {"trial": trial_id(setup), "ball_x": setup.ball_xy[0], "ball_y": setup.ball_xy[1],
                           "direction_deg": setup.direction_deg, "foot": result["foot"],
                           "outcome": result["outcome"], "direction_commanded_deg": result["direction_commanded_deg"],
                           "direction_actual_deg": result["direction_actual_deg"], "error_mirrored_deg": None}
    features = result["swing_features"] or {}
    row.update({name: features.get(name) for name in FEATURES})
    commanded, actual = result["direction_commanded_deg"], result["direction_actual_deg"]
    if result["outcome"] == "kicked" and commanded is not None and actual is not None:
        side = 1.0 if result["foot"] == "left" else -1.0
        row["error_mirrored_deg"] = side * (actual - commanded)
    return row


def fit_from_rows(rows: list[Row], training: dict[str, Any] | None = None) -> KickModel:
    """The kick model of the kicked training rows."""
    usable = [r for r in rows if r["outcome"] == "kicked" and r["error_mirrored_deg"] is not None
              and all(r[name] is not None and math.isfinite(float(r[name])) for name in FEATURES)]
    features = np.array([[float(r[name]) for name in FEATURES] for r in usable]).reshape(-1, len(FEATURES))
    errors = np.array([float(r["error_mirrored_deg"]) for r in usable])
    info = {**(training or {}), "trials": len(rows)}
    return fit_kick_model(features, errors, training=info)


def run_training(setups: list[KickSetup], jobs: int = -1, progress: bool = True,
                 csv_path: Path | None = None) -> list[Row]:
    """Run the training kicks in parallel (joblib, tqdm); rows in set-up order, each also appended to
    ``csv_path`` (a new file) as it finishes, so a killed fit leaves what it had."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    handle = None
    if csv_path is not None:
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        handle = csv_path.open("w", newline="")
    try:
        writer = csv.DictWriter(handle, fieldnames=TRAINING_COLUMNS) if handle is not None else None
        if writer is not None:
            writer.writeheader()
        rows: list[Row] = []
        # Ordered results, matched by position: a trial id would hash the source, which must not
        # change under a long run (a worker that restarts would hash the edited files).
        results = Parallel(n_jobs=jobs, return_as="generator")(delayed(training_row)(s) for s in setups)
        for row in tqdm(results, total=len(setups), desc="training kicks", disable=not progress):
            rows.append(row)
            if writer is not None and handle is not None:
                writer.writerow(row)
                handle.flush()
        return rows
    finally:
        if handle is not None:
            handle.close()


def read_training_rows(path: Path) -> list[Row]:
    """The rows of a training CSV written by :func:`run_training` (numbers parsed, empty cells None)."""
    text = {"trial", "foot", "outcome"}
    with Path(path).open(newline="") as fh:
        reader = csv.DictReader(fh)
        if reader.fieldnames is None or list(reader.fieldnames) != list(TRAINING_COLUMNS):
            raise ConfigError(f"{path} is not a kick model training CSV (expected the columns "
                              f"{', '.join(TRAINING_COLUMNS)})")
        try:
            return [{k: (v if k in text else (None if v == "" else float(v))) for k, v in row.items()}
                    for row in reader]
        except ValueError as exc:
            raise ConfigError(f"{path}: a non-numeric cell in a number column: {exc}") from None


def _variant_info(config: KickConfig | None) -> dict[str, Any]:
    """The training kicks' variant (:meth:`KickConfig.variant`) where it is not the default."""
    default = KickConfig().variant()
    return {name: value for name, value in (config or KickConfig()).variant().items() if value != default[name]}


def fit_kick_model_from_simulation(kicks: int, seed: int = TRAINING_SEED, jobs: int = -1, progress: bool = True,
                                   csv_path: Path | None = None, aim_with: Path | None = None,
                                   include: tuple[Path, ...] = (), config: KickConfig | None = None) -> KickModel:
    """Run the training set (:func:`training_setups`, aimed by ``aim_with`` if given) and fit the
    model to its rows and those of the training CSVs ``include`` (an earlier round's kicks: a model
    refitted on kicks it aimed itself learns the swings it commands). ``kicks`` 0 refits the
    included rows alone. Rows to ``csv_path`` if given."""
    if kicks == 0 and not include:
        raise ConfigError("a fit with no new kicks (--kicks 0) needs the rows of an earlier round (--include CSV)")
    earlier = [row for path in include for row in read_training_rows(path)]
    rows = [] if kicks == 0 else run_training(training_setups(kicks, seed, aim_with, config), jobs=jobs,
                                              progress=progress, csv_path=csv_path)
    info: dict[str, Any] = {"seed": seed if kicks else None, "requested_kicks": kicks,
                            "aimed_with": None if aim_with is None else Path(aim_with).name,
                            "included": [Path(p).name for p in include], "included_rows": len(earlier),
                            **(_variant_info(config) if kicks else {})}
    return fit_from_rows(earlier + rows, info)
