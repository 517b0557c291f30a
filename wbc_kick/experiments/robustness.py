"""Robustness experiments: the largest push survived (bisection), and sweeps of perception noise,
camera latency and model-mismatch magnitude. Trials run in parallel with joblib."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from wbc_kick.control.config import KickConfig, StabilizerConfig
from wbc_kick.errors import ConfigError, InvalidRequestError
from wbc_kick.experiments.sweep import random_reachable_setups, run_sweep, summarise
from wbc_kick.geometry import direction_vector
from wbc_kick.perception.camera import CameraConfig
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup
from wbc_kick.sim.mismatch import mismatch_preset

#: Pushes start this long after the retraction begins (single support) [s], last PUSH_DURATION.
PUSH_DELAY = 0.3
PUSH_DURATION = 0.05


@dataclass(frozen=True)
class PushTrial:
    """One push scenario: a kick, the push direction in the ground plane [deg] (0 = forward,
    90 = to the left), and the bisection's upper end [N·s]."""

    setup: KickSetup
    direction_deg: float
    max_impulse: float = 4.0
    iterations: int = 7

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_impulse) and self.max_impulse > 0 and self.iterations >= 1):
            raise ConfigError(f"push bisection needs max_impulse > 0 N·s and iterations ≥ 1, got {self}")


def survives_push(setup: KickSetup, direction_deg: float, impulse: float) -> bool:
    """Whether the kick of ``setup`` ends without a fall when the torso is pushed with
    ``impulse`` [N·s] towards ``direction_deg``, PUSH_DELAY after retraction starts."""
    session = _into_retraction(KickSession(setup), PUSH_DELAY)
    if session.controller.active and not session.finished:  # a done kick takes no push
        session.push(impulse * direction_vector(direction_deg), PUSH_DURATION)
    return not session.run()["fell"]


def _into_retraction(session: KickSession, delay_s: float) -> KickSession:
    """Step ``session`` until ``delay_s`` [s] after its retraction began (or it finished)."""
    while session.phase != "retraction" and not session.finished:
        session.step()
    start = session.time
    while session.time - start < delay_s - 1e-9 and not session.finished:
        session.step()
    return session


def _outcome_counts(rows: list[dict[str, Any]]) -> dict[str, int]:
    """How many rows ended how ("kicked", "aborted/obstacle", ...)."""
    outcomes: dict[str, int] = {}
    for r in rows:
        key = r["outcome"] if r["abort_reason"] is None else f"{r['outcome']}/{r['abort_reason']}"
        outcomes[key] = outcomes.get(key, 0) + 1
    return outcomes


def largest_push(trial: PushTrial) -> dict[str, Any]:
    """Bisection for the largest impulse survived [N·s] (a row of the push table)."""
    low, high = 0.0, trial.max_impulse
    if survives_push(trial.setup, trial.direction_deg, high):
        low = high
    else:
        for _ in range(trial.iterations):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if survives_push(trial.setup, trial.direction_deg, middle) else (low, middle)
    return {"direction_deg": trial.direction_deg, "stabilizer": trial.setup.config.stabilizer.enabled,
            "ball_x": trial.setup.ball_xy[0], "ball_y": trial.setup.ball_xy[1],
            "kick_direction_deg": trial.setup.direction_deg, "largest_push_ns": round(low, 4),
            "resolution_ns": round(high - low, 4) if low < trial.max_impulse else None}


def push_experiment(directions: tuple[float, ...] = (0.0, 90.0, 180.0, 270.0), jobs: int = 1, seed: int = 0,
                    max_impulse: float = 4.0, iterations: int = 7) -> dict[str, Any]:
    """Largest push survived for each direction, with the stabiliser on and off, on the default
    kick (true ball, default mismatch)."""
    from joblib import Parallel, delayed

    trials = []
    for enabled in (True, False):
        setup = KickSetup(mismatch="default", seed=seed,
                          config=KickConfig(stabilizer=StabilizerConfig(enabled=enabled)))
        trials += [PushTrial(setup, d, max_impulse, iterations) for d in directions]
    rows = Parallel(n_jobs=jobs)(delayed(largest_push)(t) for t in trials)
    by = {flag: [r["largest_push_ns"] for r in rows if r["stabilizer"] is flag] for flag in (True, False)}
    return {"rows": rows, "summary": {"median_largest_push_ns": {
        "on": float(np.median(by[True])), "off": float(np.median(by[False]))},
        "push_delay_s": PUSH_DELAY, "push_duration_s": PUSH_DURATION}}


def _level_row(name: str, value: Any, rows: list[dict[str, Any]]) -> dict[str, Any]:
    kicked = [r for r in rows if r["outcome"] == "kicked"]
    errors = [abs(r["direction_error_deg"]) for r in kicked if r["direction_error_deg"] is not None]
    return {"parameter": name, "value": value, **summarise(rows),
            "direction_error_deg_median": round(float(np.median(errors)), 3) if errors else None}


def sensitivity_sweeps(kicks: int = 10, jobs: int = 1, seed: int = 0,
                       pixel_noise: tuple[float, ...] = (0.0, 0.5, 2.0, 5.0), latency: tuple[int, ...] = (0, 1, 3, 6),
                       mismatch_scale: tuple[float, ...] = (0.0, 1.0, 2.0, 4.0)) -> list[dict[str, Any]]:
    """Kicked / fell / direction error against the camera's pixel noise [px] and latency [frames]
    (camera, nominal robot) and against the magnitude of the default mismatch (true ball), each
    level on the same ``kicks`` requests drawn inside the reachable region."""
    base, _ = random_reachable_setups(kicks, seed, KickSetup(foot="auto"))
    default = mismatch_preset("default")
    table = []
    for noise in pixel_noise:
        setups = [replace(s, vision="camera", camera=CameraConfig(pixel_noise_px=noise)) for s in base]
        table.append(_level_row("pixel_noise_px", noise, run_sweep(setups, jobs=jobs, progress=False)))
    for frames in latency:
        setups = [replace(s, vision="camera", camera=CameraConfig(latency_frames=frames)) for s in base]
        table.append(_level_row("latency_frames", frames, run_sweep(setups, jobs=jobs, progress=False)))
    for scale in mismatch_scale:
        setups = [replace(s, mismatch=default.scaled(scale)) for s in base]
        table.append(_level_row("mismatch_scale", scale, run_sweep(setups, jobs=jobs, progress=False)))
    return table


def obstacle_experiment(trials: int = 20, jobs: int = 1, seed: int = 0, radius: float = 0.03) -> dict[str, Any]:
    """The default kick with an obstacle (a leg of ``radius`` [m]) at seeded places around the
    kicking foot (Σ_sup x −0.20…0.25 m, y 0.0…0.25 m), clear of both feet and of the ball:
    outcomes, and the least distance between the kicking foot/shank and the obstacle."""
    from joblib import Parallel, delayed

    from wbc_kick.reach.obstacle import Obstacle

    rng = np.random.default_rng(seed)
    ball = KickSetup().ball_xy
    setups: list[KickSetup] = []
    while len(setups) < trials:
        x, y = float(rng.uniform(-0.20, 0.25)), float(rng.uniform(0.0, 0.25))
        if math.hypot(x - ball[0], y - ball[1]) < radius + 0.05:  # not on the ball or its first roll
            continue
        setup = KickSetup(obstacle=Obstacle(round(x, 3), round(y, 3), radius))
        try:
            KickSession(setup).close()  # clear of both feet, else InvalidRequestError
        except InvalidRequestError:
            continue
        setups.append(setup)
    rows = Parallel(n_jobs=jobs)(delayed(_obstacle_row)(s) for s in setups)
    clearances = [r["obstacle_clearance_m"] for r in rows if r["obstacle_clearance_m"] is not None]
    return {"rows": rows, "summary": {"trials": len(rows), "outcomes": _outcome_counts(rows),
                                      "touched": sum(c <= 0.0 for c in clearances),
                                      "clearance_m_min": min(clearances) if clearances else None,
                                      "clearance_m_median": float(np.median(clearances)) if clearances else None}}


def _obstacle_row(setup: KickSetup) -> dict[str, Any]:
    result = KickSession(setup).run()
    assert setup.obstacle is not None
    return {"obstacle_x": setup.obstacle.x, "obstacle_y": setup.obstacle.y, "radius": setup.obstacle.radius,
            "outcome": result["outcome"], "abort_reason": result["abort_reason"],
            "direction_error_deg": result["direction_error_deg"],
            "obstacle_clearance_m": result["obstacle_clearance_m"]}


def moving_ball_experiment(trials: int = 12, jobs: int = 1, seed: int = 0, max_speed: float = 0.2,
                           vision: str = "camera") -> dict[str, Any]:
    """The default kick with the ball set rolling 0.05 s into the retraction at a seeded velocity
    (speed uniform up to ``max_speed`` [m/s], direction uniform): outcomes and accuracy."""
    from joblib import Parallel, delayed

    rng = np.random.default_rng(seed)
    velocities = []
    for _ in range(trials):
        speed, heading = float(rng.uniform(0.0, max_speed)), float(rng.uniform(-math.pi, math.pi))
        velocities.append((round(speed * math.cos(heading), 4), round(speed * math.sin(heading), 4)))
    rows = Parallel(n_jobs=jobs)(delayed(_moving_ball_row)(KickSetup(vision=vision, seed=seed), v)
                                 for v in velocities)
    kicked = [r for r in rows if r["outcome"] == "kicked"]
    errors = [abs(r["direction_error_deg"]) for r in kicked if r["direction_error_deg"] is not None]
    return {"rows": rows, "summary": {"trials": len(rows), "outcomes": _outcome_counts(rows),
                                      "fell": sum(bool(r["fell"]) for r in rows),
                                      "direction_error_deg_median": float(np.median(errors)) if errors else None}}


def _moving_ball_row(setup: KickSetup, velocity: tuple[float, float]) -> dict[str, Any]:
    session = _into_retraction(KickSession(setup), 0.05)
    start = session.ball_position()
    if session.controller.active and not session.finished:  # a done kick takes no changes
        session.move_ball((float(start[0]), float(start[1])), velocity_xy=velocity)
    result = session.run()
    return {"velocity_x": velocity[0], "velocity_y": velocity[1], "speed_mps": round(math.hypot(*velocity), 4),
            "outcome": result["outcome"], "abort_reason": result["abort_reason"], "fell": result["fell"],
            "direction_error_deg": result["direction_error_deg"]}
