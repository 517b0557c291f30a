"""The ball's track in Σ_sup: a constant-velocity Kalman filter on (x, y, vx, vy) (OpenCV's).

Model, per axis, over a step dt [s] (continuous white-noise acceleration of power spectral
density q [m²/s³]; the velocity's standard deviation grows by √(q·dt)):

    x⁺ = F x,  F = [[1, dt], [0, 1]],   Q = q [[dt³/3, dt²/2], [dt²/2, dt]]

Measurements are ball positions (x, y) [m] with a covariance R supplied per detection (the pixel
noise propagated through the ground projection). Detections arrive with latency: the filter's
state stays at the capture time of the last measurement, a detection updates it at its own
capture time, and the output is the state predicted to "now" without changing it. A measurement
whose Mahalanobis distance exceeds the gate is rejected, unless ``reinit_after`` arrive in a row
(the ball was moved or kicked): then the filter restarts there. Nothing here raises or returns NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError

_H = np.hstack([np.eye(2), np.zeros((2, 2))])


@dataclass(frozen=True)
class BallFilterConfig:
    """Kalman filter settings.

    Attributes:
        lost_timeout_s: without a measurement for this long the ball is lost [s]. 1 s: a ball close in
            front of the kicking foot is hidden by that foot in the bottom camera for most of the
            retraction (about 0.6 s at (0.15, ±0.09) m in the stand frame); with 0.5 s those kicks
            aborted ``ball_lost`` although the ball lay still where the filter predicted it.
        acceleration_psd: q, the power spectral density of the white-noise acceleration [m²/s³]
            (a rolling ball decelerates smoothly; kicks and teleports are caught by the gate).
        initial_speed_std: standard deviation of the unknown speed at the first detection [m/s].
        gate_chi2: Mahalanobis gate on the innovation (χ², 2 DoF; 13.8 ≈ 99.9 %).
        reinit_after: this many gated measurements in a row restart the track.
    """

    lost_timeout_s: float = 1.0
    acceleration_psd: float = 0.005
    initial_speed_std: float = 0.5
    gate_chi2: float = 13.8
    reinit_after: int = 3

    def __post_init__(self) -> None:
        for name in ("lost_timeout_s", "acceleration_psd", "initial_speed_std", "gate_chi2"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"ball filter {name} must be finite and > 0, got {value!r}")
        if not (isinstance(self.reinit_after, int) and self.reinit_after >= 1):
            raise ConfigError(f"ball filter reinit_after must be a whole number ≥ 1, got {self.reinit_after!r}")


def transition(dt: float, acceleration_psd: float) -> tuple[FloatArray, FloatArray]:
    """F and Q of the constant-velocity model over dt [s] (state x, y, vx, vy)."""
    # Written out (it runs every tick): x and vx, y and vy each share the white-acceleration block
    # psd·[[dt³/3, dt²/2], [dt²/2, dt]].
    f = np.array([[1.0, 0.0, dt, 0.0], [0.0, 1.0, 0.0, dt], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    p, v, pv = acceleration_psd * (dt**3 / 3.0), acceleration_psd * dt, acceleration_psd * (dt**2 / 2.0)
    q = np.array([[p, 0.0, pv, 0.0], [0.0, p, 0.0, pv], [pv, 0.0, v, 0.0], [0.0, pv, 0.0, v]])
    return f, q


class BallKalmanFilter:
    """Constant-velocity track of the ball on the ground plane.

    Attributes:
        time: capture time [s] the state refers to (that of the last measurement).
        last_measurement_time: capture time [s] of the last accepted measurement (-inf before any).
    """

    def __init__(self, config: BallFilterConfig | None = None) -> None:
        self.config = config or BallFilterConfig()
        self._kf = cv2.KalmanFilter(4, 2, 0, cv2.CV_64F)
        self._kf.measurementMatrix = _H.copy()
        self.reset()

    def reset(self) -> None:
        """Forget the track."""
        self.initialized = False
        self.time = -math.inf
        self.last_measurement_time = -math.inf
        self._gated_in_row = 0

    # ---------------------------------------------------------------- measurements

    def update(self, time: float, position: FloatArray, covariance: FloatArray) -> str:
        """Fuse a measured position (x, y) [m] with covariance (2×2) captured at ``time`` [s].

        Returns "initialised", "accepted", "gated" (rejected as an outlier), "stale" (older than
        the state) or "invalid" (non-finite input).
        """
        z = np.asarray(position, dtype=float).reshape(2)
        r = np.asarray(covariance, dtype=float).reshape(2, 2)
        if not (math.isfinite(time) and np.all(np.isfinite(z)) and np.all(np.isfinite(r))):
            return "invalid"
        if not self.initialized:
            self._start(time, z, r)
            return "initialised"
        if time < self.time:
            return "stale"
        f, q = transition(time - self.time, self.config.acceleration_psd)
        kf = self._kf
        kf.transitionMatrix, kf.processNoiseCov, kf.measurementNoiseCov = f, q, r
        kf.predict()  # OpenCV copies the prediction into statePost: the state is now at ``time``
        self.time = time
        innovation = z - _H @ kf.statePre.ravel()
        s = _H @ kf.errorCovPre @ _H.T + r
        try:
            distance2 = float(innovation @ np.linalg.solve(s, innovation))
        except np.linalg.LinAlgError:
            return "invalid"
        if distance2 > self.config.gate_chi2:
            self._gated_in_row += 1
            if self._gated_in_row < self.config.reinit_after:
                return "gated"
            self._start(time, z, r)
            return "initialised"
        kf.correct(z.reshape(2, 1))
        self._gated_in_row = 0
        self.last_measurement_time = time
        if not (np.all(np.isfinite(kf.statePost)) and np.all(np.isfinite(kf.errorCovPost))):
            self._start(time, z, r)
        return "accepted"

    def _start(self, time: float, z: FloatArray, r: FloatArray) -> None:
        kf = self._kf
        kf.statePost = np.array([[z[0]], [z[1]], [0.0], [0.0]])
        p = np.zeros((4, 4))
        p[:2, :2] = r
        p[2, 2] = p[3, 3] = self.config.initial_speed_std**2
        kf.errorCovPost = p
        self.initialized = True
        self.time = time
        self.last_measurement_time = time
        self._gated_in_row = 0

    # ---------------------------------------------------------------- output

    def predict(self, time: float) -> tuple[FloatArray, FloatArray]:
        """State (x, y, vx, vy) [m, m/s] and its covariance predicted to ``time`` (state unchanged).

        Before the first measurement: zeros and an infinite-free large covariance.
        """
        if not self.initialized:
            return np.zeros(4), np.eye(4) * 1e6
        f, q = transition(max(time - self.time, 0.0), self.config.acceleration_psd)
        state = f @ self._kf.statePost.ravel()
        return state, f @ self._kf.errorCovPost @ f.T + q

    def age(self, time: float) -> float:
        """Time since the capture of the last accepted measurement [s] (inf before any)."""
        return max(time - self.last_measurement_time, 0.0) if self.initialized else math.inf

    def lost(self, time: float) -> bool:
        """No track, or no measurement for longer than ``lost_timeout_s``."""
        return self.age(time) > self.config.lost_timeout_s

    def change_frame(self, rotation: FloatArray, translation: FloatArray) -> None:
        """Re-express the track in another ground frame: p' = R p + t (R a 2×2 rotation)."""
        if not self.initialized:
            return
        big = np.zeros((4, 4))
        big[:2, :2] = big[2:, 2:] = rotation
        kf = self._kf
        state = big @ kf.statePost.ravel()
        state[:2] += translation
        kf.statePost = state.reshape(4, 1)
        kf.errorCovPost = big @ kf.errorCovPost @ big.T
