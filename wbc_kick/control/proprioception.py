"""What the controller reads from NAO's own sensors: encoders, IMU attitude and the support sole's FSRs.

Nothing here sees the simulator's ground truth; every estimate is in the gravity-aligned Σ_sup
of the support foot [m].
"""

from __future__ import annotations

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.kinematics_backend import PinocchioTickKinematics, TickKinematicsBackend
from wbc_kick.control.limits import GRAVITY
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import FSR_NAMES, SensorReading

#: A support CoP this close to the edge of the FSRs' rectangle [m] means the sole tips on that edge.
TIPPING_MARGIN = 0.004


class Proprioception:
    """Estimates from one :class:`~wbc_kick.model.sensors.SensorReading` for the support foot ``support``;
    ``kinematics`` computes the measured CoM (default: Pinocchio)."""

    def __init__(self, kin: NaoKinematics, support: str, kinematics: TickKinematicsBackend | None = None) -> None:
        self.kin = kin
        self.support = support
        self.kinematics = kinematics if kinematics is not None else PinocchioTickKinematics(kin, support)
        prefix = "L" if support == "left" else "R"
        self._support_fsr = np.array([i for i, n in enumerate(FSR_NAMES) if n.startswith(prefix)])
        frames = {f.name: f for f in nd.FRAMES}
        self._support_fsr_xy = np.array([frames[FSR_NAMES[i]].xyz[:2] for i in self._support_fsr])
        self._fsr_low = self._support_fsr_xy.min(axis=0)
        self._fsr_high = self._support_fsr_xy.max(axis=0)
        #: The robot's weight [N].
        self.weight = float(sum(link.inertial.mass for link in nd.LINKS)) * GRAVITY

    def actuated(self, reading: SensorReading) -> FloatArray:
        """The 25 actuated joint angles [rad] from the encoders."""
        return self.kin.actuated_from_q(self.kin.q_from_naoqi(reading.joint_positions))

    def com(self, reading: SensorReading) -> FloatArray:
        """CoM from encoders + IMU in the gravity-aligned Σ_sup [m]."""
        return self.kinematics.measured_com(reading.joint_positions, reading.imu_orientation)

    def support_cop(self, reading: SensorReading, flat_only: bool = False) -> FloatArray | None:
        """Centre of pressure of the support sole's FSRs in Σ_sup [m]; None unless it carries at
        least half the robot's weight (the sole is then flat and Σ_sup is the sole's frame), and
        with ``flat_only`` also None while the sole tips (:meth:`sole_tipping`).

        The controller asks for ``flat_only`` in wrap-up: after the kick the swing's reaction rocks
        the sole from one edge onto the other, and integrating a CoP pinned at an edge winds the
        stabiliser up until it throws the robot over the other edge. Before contact the CoP is
        passed as it is: the kick model was identified with it."""
        forces = reading.fsr[self._support_fsr]
        total = float(forces.sum())
        if total < 0.5 * self.weight:
            return None
        cop = np.asarray(forces @ self._support_fsr_xy / total)
        return None if flat_only and self.sole_tipping(cop) else cop

    def sole_tipping(self, cop: FloatArray) -> bool:
        """Whether the support CoP [m] lies within :data:`TIPPING_MARGIN` of the edge of the FSRs'
        rectangle: the sole then tips on that edge, and the CoP is pinned there instead of
        following the CoM."""
        return bool(np.any(cop < self._fsr_low + TIPPING_MARGIN) or np.any(cop > self._fsr_high - TIPPING_MARGIN))

    def support_share(self, reading: SensorReading) -> float:
        """The support sole's share of the FSR load, 0 when the feet carry under 10 % of the weight."""
        forces = reading.fsr
        total = float(forces.sum())
        return float(forces[self._support_fsr].sum()) / total if total > 0.1 * self.weight else 0.0
