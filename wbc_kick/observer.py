"""Where the ball is: the ``BallObserver`` interface and the ground-truth observer.

An observer returns the ball estimate in Σ_sup of the current support foot each tick. The
camera observer (visual feedback) implements the same interface.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from wbc_kick.frames import support_from_world, transform_direction, transform_point
from wbc_kick.sim import SensorReading, Simulation

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BallEstimate:
    """Ball centre [m] and velocity [m/s] in Σ_sup; ``valid`` False when the ball is lost."""

    position: FloatArray
    velocity: FloatArray
    valid: bool
    age_s: float = 0.0


class BallObserver(Protocol):
    """Anything that estimates the ball for the controller."""

    def observe(self, reading: SensorReading, support: str) -> BallEstimate:
        """The estimate at this tick in Σ_sup of ``support``; never raises, never NaN."""
        ...


class GroundTruthObserver:
    """The simulator's ball, expressed in the support sole frame (perfect perception)."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim

    def observe(self, reading: SensorReading, support: str) -> BallEstimate:
        transform = support_from_world(*self.sim.sole_pose(support))
        return BallEstimate(transform_point(transform, self.sim.ball_position()),
                            transform_direction(transform, self.sim.ball_velocity()), True)
