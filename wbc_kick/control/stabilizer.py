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

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import StabilizerConfig


def measured_com(com_encoders: FloatArray, torso_rotation_encoders: FloatArray,
                 imu_quaternion: FloatArray) -> FloatArray:
    """CoM in the gravity-aligned Σ_sup [m] from the encoder CoM and the IMU attitude (w, x, y, z).

    Only the IMU's tilt is used (its yaw drifts on the real robot and is not observable here).
    """
    imu = quaternion_matrix(imu_quaternion)
    tilt = imu @ torso_rotation_encoders.T  # robot rotation about the sole, world ← model
    yaw = math.atan2(tilt[1, 0], tilt[0, 0])
    c, s = math.cos(-yaw), math.sin(-yaw)
    tilt = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ tilt
    return np.asarray(tilt @ com_encoders)


def quaternion_matrix(quaternion: FloatArray) -> FloatArray:
    """The rotation matrix of a unit quaternion (w, x, y, z), as Eigen's ``toRotationMatrix``
    computes it (the same products in the same order), without ``pin.Quaternion``'s ~5 µs."""
    w, x, y, z = np.asarray(quaternion, dtype=float).tolist()
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    return np.array([[1.0 - (tyy + tzz), txy - twz, txz + twy],
                     [txy + twz, 1.0 - (txx + tzz), tyz - twx],
                     [txz - twy, tyz + twx, 1.0 - (txx + tyy)]])


def _dead_band(value: float, band: float) -> float:
    """sign(v) max(|v| − band, 0)."""
    sign = 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)
    return sign * max(abs(value) - band, 0.0)


def _clip(value: float, limit: float) -> float:
    """value clipped to ±limit."""
    return min(max(value, -limit), limit)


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
        ``cop`` the support sole's FSR centre of pressure [m] (Σ_sup) or None when not loaded.

        The arithmetic is on the two axes' floats (numpy's per-call cost on 2-vectors is most of
        this method's otherwise), in the same order as the vector form in the comments."""
        c = self.config
        cx, cy, cz = (float(v) for v in com)
        if not c.enabled or not (math.isfinite(cx) and math.isfinite(cy) and math.isfinite(cz)):
            return self.inclination * 0.0, self.offset * 0.0
        tx, ty = float(target_xy[0]), float(target_xy[1])
        ox, oy = float(self._cop_offset[0]), float(self._cop_offset[1])
        if cop is not None and math.isfinite(float(cop[0])) and math.isfinite(float(cop[1])):
            # Mass and CoM errors of the model are invisible to the encoders but not to the FSRs:
            # standing still, the CoP is the real CoM's ground point, so its slow error is integrated.
            # Δc_cop ← clip(Δc_cop − k_cop dt (cop − target), ±com_limit)
            k = c.cop_gain * self.dt
            ox = _clip(ox - k * (float(cop[0]) - tx), c.com_limit)
            oy = _clip(oy - k * (float(cop[1]) - ty), c.com_limit)
            self._cop_offset = np.array([ox, oy])
        ex, ey = cx - tx, cy - ty  # e = c_xy − target
        height = max(cz, 0.05)
        # The CoM offset seen from the sole [deg], beyond the thresholds (a dead band).
        beyond_x = _dead_band(math.degrees(math.atan2(ex, height)), c.thresholds_deg[0])
        beyond_y = _dead_band(math.degrees(math.atan2(ey, height)), c.thresholds_deg[1])
        k_pitch, k_roll = c.gains
        # CoM behind (x < 0) → pitch forward (> 0); CoM too far left (y > 0) → roll right (> 0).
        pitch = _clip(k_pitch * beyond_x, c.limit_deg)
        roll = _clip(-k_roll * beyond_y, c.limit_deg)
        self.inclination = np.array([math.radians(roll), math.radians(pitch)])
        if self._previous is None:
            rate_x = rate_y = 0.0
        else:
            rate_x, rate_y = (ex - float(self._previous[0])) / self.dt, (ey - float(self._previous[1])) / self.dt
        self._previous = np.array([ex, ey])
        # PD on the CoM error moves the QP's CoM target against it (NaoTH's CoM PID, kI = 0):
        # Δc = clip(−k_com deadband(e) − k_d ė + Δc_cop, ±com_limit).
        self.offset = np.array([
            _clip(-c.com_gain * _dead_band(ex, c.com_dead_band) - c.com_damping * rate_x + ox, c.com_limit),
            _clip(-c.com_gain * _dead_band(ey, c.com_dead_band) - c.com_damping * rate_y + oy, c.com_limit)])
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
