"""The ground-truth ball observer: the simulator's ball in Σ_sup (perfect perception).

It implements :class:`wbc_kick.model.sensors.BallObserver`, as the camera observer does.
"""

from __future__ import annotations

import math

import numpy as np

from wbc_kick.model.sensors import BallEstimate, SensorReading
from wbc_kick.sim.world import Simulation


class GroundTruthObserver:
    """The simulator's ball, expressed in the support sole frame (perfect perception).

    Σ_sup is :func:`~wbc_kick.model.frames.support_from_world` of the support sole's pose: the
    sole's yaw ψ only, its origin projected on the floor, so p_sup = Rz(ψ)ᵀ (p − (x_s, y_s, 0)) and
    v_sup = Rz(ψ)ᵀ v, written out on floats (this runs every tick)."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim

    def observe(self, reading: SensorReading, support: str) -> BallEstimate:
        rotation, sole = self.sim.sole_pose(support)
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        c, s = math.cos(yaw), math.sin(yaw)
        x, y, z = self.sim.ball_position().tolist()
        vx, vy, vz = self.sim.ball_velocity().tolist()
        x, y = x - float(sole[0]), y - float(sole[1])
        return BallEstimate(np.array([c * x + s * y, c * y - s * x, z]),
                            np.array([c * vx + s * vy, c * vy - s * vx, vz]), True)
