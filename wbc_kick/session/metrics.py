"""Kick outcome figures from the ball's ground-truth trace (paper Fig. 10)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.geometry import direction_degrees, direction_vector, wrap_degrees

#: The ball counts as kicked once it moved this far [m].
KICKED_DISTANCE = 0.10
#: Contact is the first tick at which the ball is faster than this [m/s].
CONTACT_SPEED = 0.05
#: The paper's accuracy horizon [m].
ACCURACY_HORIZON = 2.0


@dataclass(frozen=True)
class BallOutcome:
    """Figures of one kick, in Σ_sup of the support foot at the start.

    Attributes:
        distance_m: distance from the initial to the final ball position [m].
        direction_actual_deg: direction of that displacement [deg] (nan if the ball barely moved).
        direction_error_deg: actual − requested, wrapped to (−180, 180].
        lateral_deviation_max_m: largest distance from the requested line over the first 2 m
            along it (the paper's VI.C measure), or over the whole path when the ball rolled less.
        rolled_horizon: whether the ball got 2 m along the requested line (else the lateral
            deviation is over a shorter path).
        speed_after_contact_mps: the ball's peak speed in the 0.2 s after contact [m/s].
        contact_time_s: when the ball started moving [s] (nan if it did not).
    """

    distance_m: float
    direction_actual_deg: float
    direction_error_deg: float
    lateral_deviation_max_m: float
    speed_after_contact_mps: float
    contact_time_s: float
    rolled_horizon: bool = False

    @property
    def kicked(self) -> bool:
        return self.distance_m >= KICKED_DISTANCE


def ball_outcome(times: FloatArray, positions: FloatArray, speeds: FloatArray,
                 direction_requested_deg: float) -> BallOutcome:
    """Figures from a trace: times (N,) [s], positions (N, 3) [m], speeds (N,) [m/s]."""
    positions = np.asarray(positions, dtype=float)
    start = positions[0, :2]
    displacement = positions[-1, :2] - start
    distance = float(np.linalg.norm(displacement))
    requested = direction_vector(direction_requested_deg)[:2]
    if distance < 1e-3:
        actual = error = math.nan
    else:
        actual = direction_degrees(displacement)
        error = wrap_degrees(actual - direction_requested_deg)
    rel = positions[:, :2] - start
    along = rel @ requested
    lateral = np.abs(rel[:, 0] * requested[1] - rel[:, 1] * requested[0])
    within = along <= ACCURACY_HORIZON
    lateral_max = float(lateral[within].max()) if within.any() else 0.0
    moving = np.flatnonzero(np.asarray(speeds) > CONTACT_SPEED)
    if moving.size:
        contact = float(times[moving[0]])
        window = (times >= contact) & (times <= contact + 0.2)
        speed = float(np.max(np.asarray(speeds)[window]))
    else:
        contact, speed = math.nan, 0.0
    rolled = bool(along.size and float(along.max()) >= ACCURACY_HORIZON)
    return BallOutcome(distance, actual, error, lateral_max, speed, contact, rolled)
