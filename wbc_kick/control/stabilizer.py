"""Body-inclination control (paper §V, Fig. 5): keep the measured CoM over the support foot.

The measured CoM comes from the encoders and the IMU: the encoder kinematics rooted at the
support sole give the CoM and the torso attitude as if the sole were flat on the floor; the IMU
gives the real torso attitude; their difference is the tilt of the whole robot about the sole,
which rotates the encoder CoM into the gravity-aligned support frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray, clip
from wbc_kick.control.config import StabilizerConfig


def measured_com(com_encoders: FloatArray, torso_rotation_encoders: FloatArray,
                 imu_quaternion: FloatArray) -> FloatArray:
    """CoM in the gravity-aligned Σ_sup [m] from the encoder CoM and the IMU attitude (w, x, y, z).

    Only the IMU's tilt is used (its yaw drifts on the real robot and is not observable here).
    """
    w, x, y, z = imu_quaternion
    imu = pin.Quaternion(w, x, y, z).toRotationMatrix()
    tilt = imu @ torso_rotation_encoders.T  # robot rotation about the sole, world ← model
    yaw = math.atan2(tilt[1, 0], tilt[0, 0])
    c, s = math.cos(-yaw), math.sin(-yaw)
    tilt = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ tilt
    return np.asarray(tilt @ com_encoders)


def _dead_band(value: FloatArray, band: FloatArray) -> FloatArray:
    return np.sign(value) * np.maximum(np.abs(value) - band, 0.0)


@dataclass
class BodyInclinationController:
    """P-control of the torso inclination and of the QP's CoM target from the measured CoM error,
    plus an integral of the FSR centre-of-pressure error on the CoM target.

    ``update`` returns (inclination (roll, pitch) [rad], CoM-target offset (x, y) [m]).
    """

    config: StabilizerConfig

    dt: float = 0.01

    def __post_init__(self) -> None:
        self.offset = np.zeros(2)
        self.inclination = np.zeros(2)
        self._cop_offset = np.zeros(2)
        self._previous: FloatArray | None = None

    def reset(self) -> None:
        self.offset[:] = 0.0
        self._cop_offset[:] = 0.0
        self.inclination[:] = 0.0
        self._previous = None

    def update(self, com: FloatArray, target_xy: FloatArray,
               cop: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """One tick: ``com`` the measured CoM [m] (Σ_sup), ``target_xy`` the polygon centre [m],
        ``cop`` the support sole's FSR centre of pressure [m] (Σ_sup) or None when not loaded."""
        if not self.config.enabled or not np.all(np.isfinite(com)):
            return self.inclination * 0.0, self.offset * 0.0
        if cop is not None and np.all(np.isfinite(cop)):
            # Mass and CoM errors of the model are invisible to the encoders but not to the FSRs:
            # standing still, the CoP is the real CoM's ground point, so its slow error is integrated.
            self._cop_offset = clip(self._cop_offset - self.config.cop_gain * self.dt * (cop - target_xy),
                                    -self.config.com_limit, self.config.com_limit)
        error = com[:2] - target_xy
        height = max(float(com[2]), 0.05)
        angle_deg = np.degrees(np.arctan2(error, height))  # CoM offset seen from the sole
        beyond = _dead_band(angle_deg, np.asarray(self.config.thresholds_deg))
        k_pitch, k_roll = self.config.gains
        limit = self.config.limit_deg
        # CoM behind (x < 0) → pitch forward (> 0); CoM too far left (y > 0) → roll right (> 0).
        pitch = clip(k_pitch * beyond[0], -limit, limit)
        roll = clip(-k_roll * beyond[1], -limit, limit)
        self.inclination = np.radians(np.array([roll, pitch]))
        correction = _dead_band(error, np.full(2, self.config.com_dead_band))
        rate = np.zeros(2) if self._previous is None else (error - self._previous) / self.dt
        self._previous = error
        # PD on the CoM error moves the QP's CoM target against it (NaoTH's CoM PID, kI = 0).
        self.offset = clip(-self.config.com_gain * correction - self.config.com_damping * rate + self._cop_offset,
                           -self.config.com_limit, self.config.com_limit)
        return self.inclination.copy(), self.offset.copy()

    def relax(self, time_constant: float = 0.2) -> tuple[FloatArray, FloatArray]:
        """One tick on both feet: the corrections decay to zero (time constant [s]) instead of
        acting; the loop is tuned for the one-leg stand and would rock the robot in double support."""
        decay = math.exp(-self.dt / time_constant)
        self.inclination *= decay
        self.offset *= decay
        self._cop_offset *= decay
        self._previous = None
        return self.inclination.copy(), self.offset.copy()

    @staticmethod
    def rotation(inclination: FloatArray) -> FloatArray:
        """Torso target attitude for (roll, pitch) [rad]."""
        roll, pitch = inclination
        return np.asarray(pin.rpy.rpyToMatrix(float(roll), float(pitch), 0.0))
