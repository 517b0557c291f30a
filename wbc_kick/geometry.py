"""Planar angles: kick directions in degrees ↔ unit vectors, and yaw rotations.

Directions are degrees in the ground plane, 0 along +x (straight ahead), positive to the left
(towards +y), as everywhere in the package.
"""

from __future__ import annotations

import math

import numpy as np

from wbc_kick.arrays import FloatArray


def direction_vector(degrees: float) -> FloatArray:
    """The unit 3-vector (cos θ, sin θ, 0) of a direction θ [deg]."""
    theta = math.radians(degrees)
    return np.array([math.cos(theta), math.sin(theta), 0.0])


def direction_degrees(vector: FloatArray) -> float:
    """The direction [deg] of a vector's (x, y) part, in (−180, 180]."""
    return math.degrees(math.atan2(float(vector[1]), float(vector[0])))


def wrap_degrees(angle: float) -> float:
    """``angle`` [deg] wrapped to [−180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


def yaw_rotation(yaw: float) -> FloatArray:
    """Rotation matrix (3×3) about z by ``yaw`` [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
