"""Tuning the kick with Optuna (the paper's "learning good strategy and parameters").

The search space covers δ, the stabiliser gains, the execution speed, the CoM margin and the
retraction speed. A trial kicks a fixed training set; its score is the mean over kicks of
success × accuracy (1 − lateral deviation / 10 cm, at least 0) minus a penalty per fall. The study
lives in any Optuna storage: SQLite by default, an RDB URL (e.g. PostgreSQL) lets many workers
share it; a study resumes where it stopped. The best parameters are compared with the defaults
on a held-out set that tuning never saw.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.control.config import KickConfig, StabilizerConfig
from wbc_kick.errors import ConfigError
from wbc_kick.experiments.accuracy import accuracy_setups
from wbc_kick.experiments.sweep import Row, kick_row
from wbc_kick.session.setup import KickSetup

FALL_PENALTY = 1.0
ACCURACY_SCALE = 0.10  # [m]


def config_from_params(params: dict[str, float]) -> KickConfig:
    """A KickConfig from a trial's parameters (missing ones keep their defaults)."""
    base = KickConfig()
    stab = base.stabilizer
    gains = (params.get("pitch_gain", stab.gains[0]), params.get("roll_gain", stab.gains[1]))
    stabilizer = StabilizerConfig(gains=gains, com_gain=params.get("com_gain", stab.com_gain))
    return replace(base, delta=params.get("delta", base.delta),
                   execution_speed=params.get("execution_speed", base.execution_speed),
                   com_margin=params.get("com_margin", base.com_margin),
                   retraction_speed=params.get("retraction_speed", base.retraction_speed), stabilizer=stabilizer)


def score(rows: Sequence[Row]) -> float:
    """Mean of success × accuracy, minus FALL_PENALTY per fall (per kick)."""
    values = []
    for r in rows:
        lateral = r["lateral_deviation_max_m"] if r["lateral_deviation_max_m"] is not None else ACCURACY_SCALE
        accuracy = max(0.0, 1.0 - lateral / ACCURACY_SCALE)
        values.append((r["outcome"] == "kicked") * accuracy - FALL_PENALTY * bool(r["fell"]))
    return float(np.mean(values)) if values else 0.0


def evaluate(config: KickConfig, setups: Sequence[KickSetup]) -> tuple[float, list[Row]]:
    rows = [kick_row(replace(s, config=config)) for s in setups]
    return score(rows), rows


def tune(trials: int = 20, storage: str = "sqlite:///out/tune.db", study: str = "wbc-kick", kicks: int = 4,
         heldout: int = 4, seed: int = 0, vision: str = "truth") -> dict[str, Any]:
    """Run ``trials`` more trials of the study; the best against the defaults on held-out kicks."""
    import optuna

    from wbc_kick.experiments.services import check_storage_url

    if trials < 1 or kicks < 1 or heldout < 1:
        raise ConfigError(f"trials, kicks and heldout must be integers ≥ 1, got {trials}, {kicks}, {heldout}")
    check_storage_url(storage)  # before any kick: a bad or dead database fails in seconds
    base = KickSetup(foot="auto", vision=vision)
    training = accuracy_setups(kicks, seed, base)
    held_out = accuracy_setups(heldout, seed + 1, base)

    def objective(trial: optuna.Trial) -> float:
        params = {
            "delta": trial.suggest_float("delta", 0.99, 0.9999),
            "pitch_gain": trial.suggest_float("pitch_gain", -0.6, 0.0),
            "roll_gain": trial.suggest_float("roll_gain", -0.6, 0.0),
            "com_gain": trial.suggest_float("com_gain", 0.0, 1.5),
            "execution_speed": trial.suggest_float("execution_speed", 0.5, 1.5),
            "com_margin": trial.suggest_float("com_margin", 0.005, 0.03),
            "retraction_speed": trial.suggest_float("retraction_speed", 0.1, 0.6),
        }
        return evaluate(config_from_params(params), training)[0]

    if storage.startswith("sqlite:///"):
        Path(storage.removeprefix("sqlite:///")).parent.mkdir(parents=True, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=seed)
    the_study = optuna.create_study(study_name=study, storage=storage, direction="maximize", sampler=sampler,
                                    load_if_exists=True)
    the_study.optimize(objective, n_trials=trials)
    best = the_study.best_trial
    best_score, _ = evaluate(config_from_params(best.params), held_out)
    default_score, _ = evaluate(KickConfig(), held_out)
    return {"study": study, "storage": storage, "trials": len(the_study.trials), "best_params": best.params,
            "best_training_score": best.value, "heldout_kicks": heldout, "heldout_score_best": best_score,
            "heldout_score_default": default_score}
