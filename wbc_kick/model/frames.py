"""Frames of the kick: world, torso and Σ_sup (the support sole), and the stand frame Σ_stand.

Σ_sup is the support sole frame (paper §II.D). Σ_stand is the frame midway between the two soles
of the stand pose, the natural frame of a request whose kicking foot is still to be chosen
("auto"): it is Σ_sup of either foot shifted by half the stance width along y.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from wbc_kick.arrays import FloatArray
from wbc_kick.geometry import yaw_rotation
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import SOLE_FRAME, check_foot

#: Lateral distance of each sole from the stand frame's origin [m] (hip offset, facts §1.2).
STAND_HALF_WIDTH = 0.050


def support_from_torso(kin: NaoKinematics, q: FloatArray, support: str) -> pin.SE3:
    """Transform from torso to Σ_sup for joint configuration q (base ignored): p_sup = T · p_torso.

    Uses the encoders only; the torso's attitude relative to the sole follows from the joints.
    """
    check_foot(support)
    q = q.copy()
    q[:7] = pin.SE3ToXYZQUAT(pin.SE3.Identity())
    pin.framesForwardKinematics(kin.model, kin.data, q)
    return kin.data.oMf[kin.frame_id(SOLE_FRAME[support])].inverse()


def support_from_world(sole_rotation: ArrayLike, sole_position: ArrayLike) -> pin.SE3:
    """Transform from world to Σ_sup given the support sole's world pose (3×3, 3,).

    Σ_sup keeps z up (paper §II.D): only the sole's yaw is used, so a sole rocking on its edge
    does not tilt the frame (and the ball does not seem to sink into the floor). Its origin is
    the sole point projected on the floor.
    """
    rotation = np.asarray(sole_rotation, dtype=float)
    yaw = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
    level = yaw_rotation(yaw)
    origin = np.asarray(sole_position, dtype=float) * (1.0, 1.0, 0.0)
    return pin.SE3(level, origin).inverse()


def transform_point(transform: pin.SE3, point: ArrayLike) -> FloatArray:
    """``transform`` applied to a point [m]."""
    return np.asarray(transform.act(np.asarray(point, dtype=float)))


def transform_direction(transform: pin.SE3, direction: ArrayLike) -> FloatArray:
    """``transform``'s rotation applied to a direction."""
    return np.asarray(transform.rotation @ np.asarray(direction, dtype=float))


def stand_to_support(point: ArrayLike, support: str) -> FloatArray:
    """A point in Σ_stand expressed in Σ_sup of ``support`` (stand pose: soles at y = ±0.05 m)."""
    check_foot(support)
    shift = STAND_HALF_WIDTH if support == "right" else -STAND_HALF_WIDTH
    return np.asarray(point, dtype=float) + np.array([0.0, shift, 0.0])
