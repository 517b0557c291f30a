"""The ground-truth ball observer: the simulator's ball in Σ_sup (perfect perception).

It implements :class:`wbc_kick.model.sensors.BallObserver`, as the camera observer does.
"""

from __future__ import annotations

from wbc_kick.model.frames import support_from_world, transform_direction, transform_point
from wbc_kick.model.sensors import BallEstimate, SensorReading
from wbc_kick.sim.world import Simulation


class GroundTruthObserver:
    """The simulator's ball, expressed in the support sole frame (perfect perception)."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim

    def observe(self, reading: SensorReading, support: str) -> BallEstimate:
        transform = support_from_world(*self.sim.sole_pose(support))
        return BallEstimate(transform_point(transform, self.sim.ball_position()),
                            transform_direction(transform, self.sim.ball_velocity()), True)
