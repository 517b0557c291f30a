"""Toe routes: a polyline the toe target runs along with a trapezoidal speed profile."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wbc_kick.arrays import FloatArray


@dataclass
class ToeRoute:
    """A polyline [m] the toe target runs along from rest to rest: trapezoidal speed, at most
    ``speed`` [m/s], speeding up and braking at ``acceleration`` [m/s²]. A step in foot speed
    would jerk the support foot off its contact, at the start and at the end of a swing."""

    points: FloatArray
    speed: float
    acceleration: float

    def __post_init__(self) -> None:
        self.arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.points, axis=0), axis=1))])
        self.s = 0.0
        self.velocity = 0.0

    @property
    def finished(self) -> bool:
        return self.s >= self.arc[-1]

    def advance(self, dt: float) -> FloatArray:
        """Move on by one tick of ``dt`` [s]; the new target point."""
        a = self.acceleration
        braking = math.sqrt(2.0 * a * max(self.arc[-1] - self.s, 0.0)) + a * dt
        self.velocity = min(self.velocity + a * dt, self.speed, braking)
        self.s = min(self.s + self.velocity * dt, float(self.arc[-1]))
        return np.array([np.interp(self.s, self.arc, self.points[:, k]) for k in range(self.points.shape[1])])


def smooth(s: float) -> float:
    """Cosine ramp 0 → 1 on s ∈ [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * s)
