"""Pointing the head at the ball: HeadYaw/HeadPitch targets within NAO's head limits.

Geometry (torso frame, facts §1.2/§6.1): HeadYaw turns about the torso z axis through the neck
N = (0, 0, 0.1265) m, HeadPitch about the yawed y axis (positive looks down). A camera sits at
c = (c_x, 0, c_z) in the Head frame, its optical axis pitched down by p_c (top 0.021 rad, bottom
0.693 rad). For a ball at b relative to N:

    yaw = atan2(b_y, b_x)                       (the optical axis passes over the yaw axis)
    pitch: depression of the ray camera → ball, δ(pitch) = atan2(c_z' − b_z, ρ − c_x'), with
           ρ = |b_xy| and (c_x', c_z') the camera after the pitch; pitch = δ − p_c, a fixed point
           found in a few iterations (the camera is only ~6 cm from the pitch axis).

The yaw follows the bearing only beyond a slack (``yaw_slack``), so the head turns little for
balls in front of the feet. Near balls are watched with the bottom camera, far ones with the top
camera (the top camera's axis cannot look down more than 1.2° + 29.5°, about 0.75 m ahead). The
pitch is clamped to the yaw-dependent anti-collision limits of facts §2.2, interpolated linearly
in |yaw|; the targets move at most ``max_speed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError, UnknownNameError
from wbc_kick.model import nao_data as nd
from wbc_kick.perception.camera import CAMERA_CHOICES, CAMERA_NAMES

#: Facts §2.2 (V4/V5 anti-collision table): |HeadYaw| [rad] → (HeadPitch min, max) [rad].
HEAD_PITCH_LIMITS: tuple[tuple[float, float, float], ...] = (
    (0.0, -0.671951, 0.515047),
    (0.486074, -0.671951, 0.422021),
    (0.756077, -0.548033, 0.370010),
    (0.903033, -0.479965, 0.330041),
    (1.089958, -0.430049, 0.300022),
    (1.526988, -0.330041, 0.200015),
    (2.086017, -0.449073, 0.330041),
)
_JOINTS = {j.name: j for j in nd.JOINTS}
_CAMERA_FRAMES = {f.name.removesuffix("_frame"): f for f in nd.FRAMES if f.kind == "camera"}
#: The neck (HeadYaw and HeadPitch axes) in the torso frame [m].
NECK_IN_TORSO: FloatArray = np.asarray(_JOINTS["HeadYaw"].origin, dtype=float)


def limits_for_yaw(yaw: float) -> tuple[float, float]:
    """HeadPitch (min, max) [rad] allowed at HeadYaw ``yaw`` [rad]: the §2.2 table interpolated
    linearly in |yaw|, intersected with the joint's own range."""
    table = np.asarray(HEAD_PITCH_LIMITS)
    magnitude = abs(float(yaw)) if math.isfinite(yaw) else float(table[-1, 0])
    low = float(np.interp(magnitude, table[:, 0], table[:, 1]))
    high = float(np.interp(magnitude, table[:, 0], table[:, 2]))
    pitch = _JOINTS["HeadPitch"]
    return max(low, pitch.lower), min(high, pitch.upper)


@dataclass(frozen=True)
class HeadConfig:
    """Head-pointing settings.

    Attributes:
        max_speed: largest rate of the head targets [rad/s].
        near_distance: balls closer than this (horizontal, from the neck) are watched with the
            bottom camera in "auto" mode [m].
        hysteresis: the switch back needs this much more (or less) distance [m].
        yaw_slack: the head turns only as far as the ball's bearing exceeds this [rad]: a ball
            off to the side stays in view (half the horizontal field of view is 0.53 rad) while
            the head keeps out of the shoulders' way, which hide near balls from a turned head.
        search_yaw, search_pitch: head pose while no ball is known [rad] (bottom camera over the
            ground 0–0.45 m ahead, where kicks start).
    """

    max_speed: float = 2.0
    yaw_slack: float = 0.5
    near_distance: float = 0.7
    hysteresis: float = 0.05
    search_yaw: float = 0.0
    search_pitch: float = 0.45

    def __post_init__(self) -> None:
        for name in ("max_speed", "near_distance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"head {name} must be finite and > 0, got {value!r}")
        if not (math.isfinite(self.yaw_slack) and 0.0 <= self.yaw_slack <= 0.5):
            raise ConfigError(f"head yaw_slack must be in [0, 0.5] rad, got {self.yaw_slack!r}")
        if not (math.isfinite(self.hysteresis) and 0.0 <= self.hysteresis < self.near_distance):
            raise ConfigError(f"head hysteresis must be in [0, near_distance), got {self.hysteresis!r}")
        yaw = _JOINTS["HeadYaw"]
        if not (math.isfinite(self.search_yaw) and yaw.lower <= self.search_yaw <= yaw.upper):
            raise ConfigError(f"search_yaw must be in [{yaw.lower}, {yaw.upper}] rad, got {self.search_yaw!r}")
        low, high = limits_for_yaw(self.search_yaw)
        if not (math.isfinite(self.search_pitch) and low <= self.search_pitch <= high):
            raise ConfigError(f"search_pitch must be in [{low:.4f}, {high:.4f}] rad at search_yaw, "
                              f"got {self.search_pitch!r}")


def aim(ball_in_torso: FloatArray, camera: str, iterations: int = 4) -> tuple[float, float]:
    """(HeadYaw, HeadPitch) [rad] that put the ball on ``camera``'s optical axis (no limits applied)."""
    frame = _CAMERA_FRAMES[camera]
    cx, _, cz = frame.xyz
    axis_pitch = frame.rpy[1]
    b = np.asarray(ball_in_torso, dtype=float) - NECK_IN_TORSO
    yaw = math.atan2(b[1], b[0])
    rho = math.hypot(b[0], b[1])
    pitch = math.atan2(-b[2], rho) - axis_pitch
    for _ in range(iterations):
        c, s = math.cos(pitch), math.sin(pitch)
        cam_x, cam_z = cx * c + cz * s, -cx * s + cz * c  # the camera after HeadPitch (about +y)
        pitch = math.atan2(cam_z - b[2], rho - cam_x) - axis_pitch
    return yaw, pitch


class HeadController:
    """Chooses the camera and the head targets that keep the ball estimate in view.

    Args:
        config: settings.
        camera: "CameraTop", "CameraBottom" (always that one) or "auto".
        start: (yaw, pitch) [rad] the head holds now (default: the search pose).
    """

    def __init__(self, config: HeadConfig | None = None, camera: str = "auto",
                 start: tuple[float, float] | None = None) -> None:
        if camera not in CAMERA_CHOICES:
            raise UnknownNameError("camera", camera, CAMERA_CHOICES)
        self.config = config or HeadConfig()
        self.mode = camera
        #: The camera the head aims with.
        self.camera = "CameraBottom" if camera == "auto" else camera
        self._target = start if start is not None else (self.config.search_yaw, self.config.search_pitch)
        self._time: float | None = None

    @staticmethod
    def limits_for_yaw(yaw: float) -> tuple[float, float]:
        """HeadPitch (min, max) [rad] at ``yaw`` (see :func:`limits_for_yaw`)."""
        return limits_for_yaw(yaw)

    @property
    def target(self) -> tuple[float, float]:
        """The current (HeadYaw, HeadPitch) target [rad], always within the limits."""
        return self._target

    def update(self, time: float, ball_in_torso: FloatArray | None) -> tuple[float, float]:
        """Move the target towards the ball (or the search pose when ``ball_in_torso`` is None).

        ``time`` [s] sets the rate limit's step; never raises, never returns NaN.
        """
        dt = 0.0 if self._time is None or not math.isfinite(time) else max(time - self._time, 0.0)
        self._time = time if math.isfinite(time) else self._time
        goal = (self.config.search_yaw, self.config.search_pitch)
        if ball_in_torso is not None and np.all(np.isfinite(ball_in_torso)):
            self._choose_camera(np.asarray(ball_in_torso, dtype=float))
            bearing, pitch = aim(ball_in_torso, self.camera)
            slack = self.config.yaw_slack
            goal = (math.copysign(max(abs(bearing) - slack, 0.0), bearing), pitch)
        yaw_joint = _JOINTS["HeadYaw"]
        step = self.config.max_speed * dt
        yaw = _clip(goal[0], yaw_joint.lower, yaw_joint.upper)
        yaw = _clip(yaw, self._target[0] - step, self._target[0] + step)
        low, high = limits_for_yaw(yaw)
        pitch = _clip(_clip(goal[1], low, high), self._target[1] - step, self._target[1] + step)
        self._target = (yaw, _clip(pitch, low, high))
        return self._target

    def _choose_camera(self, ball_in_torso: FloatArray) -> None:
        if self.mode != "auto":
            return
        distance = math.hypot(*(ball_in_torso - NECK_IN_TORSO)[:2])
        c = self.config
        if self.camera == "CameraBottom" and distance > c.near_distance + c.hysteresis:
            self.camera = "CameraTop"
        elif self.camera == "CameraTop" and distance < c.near_distance - c.hysteresis:
            self.camera = "CameraBottom"


def _clip(value: float, low: float, high: float) -> float:
    return float(min(max(value, low), high)) if math.isfinite(value) else float(0.5 * (low + high))


__all__ = ["CAMERA_NAMES", "HEAD_PITCH_LIMITS", "HeadConfig", "HeadController", "aim", "limits_for_yaw"]
