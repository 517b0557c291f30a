"""What the controller is given each tick: NAO's sensor reading and the ball estimate.

These are the types between the simulated robot (:mod:`wbc_kick.sim`), perception and the
controller; none of them needs the simulator.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import UnknownNameError
from wbc_kick.model import nao_data as nd

#: FSR sensor names, left foot then right (front-left, front-right, rear-left, rear-right).
FSR_NAMES: tuple[str, ...] = tuple(f.name for f in nd.FRAMES if f.kind == "fsr")


@dataclass(frozen=True)
class SensorReading:
    """What NAO senses at one tick (NAOqi joint order, 26 joints; FSR order :data:`FSR_NAMES`).

    Attributes:
        time: [s].
        joint_positions: encoders [rad].
        joint_velocities: [rad/s].
        gyro: angular velocity in the IMU frame [rad/s].
        accelerometer: specific force in the IMU frame [m/s²].
        imu_orientation: torso attitude quaternion (w, x, y, z), world from torso.
        fsr: normal force per FSR [N].
    """

    time: float
    joint_positions: FloatArray
    joint_velocities: FloatArray
    gyro: FloatArray
    accelerometer: FloatArray
    imu_orientation: FloatArray
    fsr: FloatArray

    def joint(self, name: str) -> float:
        """One encoder value [rad] by NAOqi name."""
        try:
            return float(self.joint_positions[nd.JOINT_NAMES.index(name)])
        except ValueError:
            raise UnknownNameError("joint", name, nd.JOINT_NAMES) from None


#: A controller maps a sensor reading to 25 servo targets [rad] (order ACTUATED_JOINT_NAMES).
Controller = Callable[[SensorReading], FloatArray]


@dataclass(frozen=True)
class BallEstimate:
    """Ball centre [m] and velocity [m/s] in Σ_sup; ``valid`` False when the ball is lost."""

    position: FloatArray
    velocity: FloatArray
    valid: bool
    age_s: float = 0.0


class BallObserver(Protocol):
    """Anything that estimates the ball for the controller (ground truth, the camera observer)."""

    def observe(self, reading: SensorReading, support: str) -> BallEstimate:
        """The estimate at this tick in Σ_sup of ``support``; never raises, never NaN."""
        ...
