"""Postures in support-foot coordinates: rooting a configuration at a sole, the one-leg stance.

Σ_sup is the support sole's frame (origin on the sole plane below the ankle, x forward, z up;
paper §II.D). A configuration "rooted" at a sole has its free-flyer base placed so that this
sole is the world origin, so every Pinocchio world quantity is in Σ_sup.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import UnknownNameError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.ik import ComTask, FrameOrientationTask, FramePositionTask, Task, solve_ik
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.support import SupportPolygon, sole_footprint

FEET = ("left", "right")
SOLE_FRAME = {"left": "l_sole", "right": "r_sole"}
TOE_FRAME = {"left": "l_toe", "right": "r_toe"}
#: Lift of the kicking sole in the one-leg stance [m].
STANCE_LIFT = 0.04
#: Lateral distance of the kicking sole from the support sole in the one-leg stance [m]
#: (stand: 0.10; closer keeps the kicking ankle roll off its limit; the lift clears the support foot)..
STANCE_WIDTH = 0.08


def other_foot(foot: str) -> str:
    """The foot that is not ``foot``."""
    check_foot(foot)
    return "right" if foot == "left" else "left"


def check_foot(foot: str) -> None:
    """Raise :class:`UnknownNameError` unless ``foot`` is "left" or "right"."""
    if foot not in FEET:
        raise UnknownNameError("foot", foot, FEET)


#: The free flyer's (x, y, z, quaternion) at identity.
_BASE_AT_IDENTITY = pin.SE3ToXYZQUAT(pin.SE3.Identity())
_BASE_AT_IDENTITY.flags.writeable = False


def root_at_sole(kin: NaoKinematics, q: FloatArray, support: str) -> FloatArray:
    """``q`` with its base moved so that the ``support`` sole is the world origin (identity)."""
    check_foot(support)
    q = q.copy()
    q[:7] = _BASE_AT_IDENTITY
    # Only the sole's placement is needed: the joint pass plus that one frame (the same numbers as
    # updating every frame, which ran once per tick for ~100 unused frames). Other frames of
    # ``kin.data`` are left as they were; every caller runs its own kinematics on the result.
    pin.forwardKinematics(kin.model, kin.data, q)
    sole_in_torso = pin.updateFramePlacement(kin.model, kin.data, kin.frame_id(SOLE_FRAME[support]))
    q[:7] = pin.SE3ToXYZQUAT(sole_in_torso.inverse())
    return q


def stand_configuration(kin: NaoKinematics, support: str = "right") -> FloatArray:
    """The ``stand`` keyframe posture, rooted at the ``support`` sole."""
    return root_at_sole(kin, kin.q_from_joints(nd.stand_joint_positions()), support)


def support_centroid(foot: str) -> FloatArray:
    """Centroid of a sole's footprint in its own sole frame (x, y) [m]."""
    return SupportPolygon.from_points(sole_footprint(foot)).centroid


def single_support_stance(kin: NaoKinematics, support: str = "right", lift: float = STANCE_LIFT) -> FloatArray:
    """The one-leg stance: CoM over the support sole's centroid, torso upright, the kicking sole
    lifted by ``lift`` [m] at its stand place, parallel to the ground. Rooted at ``support``."""
    kick = other_foot(support)
    q = stand_configuration(kin, support)
    kin.forward(q)
    com_height = kin.data.com[0][2]
    side = 1.0 if kick == "left" else -1.0
    centroid = support_centroid(support)
    eye = np.eye(3)
    tasks: list[Task] = [
        FramePositionTask(SOLE_FRAME[support], np.zeros(3), weight=1e4),
        FrameOrientationTask(SOLE_FRAME[support], eye, weight=1e4),
        ComTask(np.array([centroid[0], centroid[1], com_height]), axes=(0, 1, 2), weight=1e2),
        FrameOrientationTask("torso", eye, weight=1.0),
        FramePositionTask(SOLE_FRAME[kick], np.array([0.0, side * STANCE_WIDTH, lift]), weight=1e2),
        FrameOrientationTask(SOLE_FRAME[kick], eye, weight=1e2),
    ]
    active = np.zeros(31, dtype=bool)
    active[:6] = True
    legs = [n for n in nd.ACTUATED_JOINT_NAMES if "Hip" in n or "Knee" in n or "Ankle" in n]
    for name in legs:
        active[6 + nd.ACTUATED_JOINT_NAMES.index(name)] = True
    result = solve_ik(kin, q, tasks, active, tolerances=(1e-5, 1e-4, 1e-4, 2e-2, 1e-4, 1e-3), max_iterations=200)
    return root_at_sole(kin, result.q, support)


def arms_out(u: FloatArray, abduction: float) -> FloatArray:
    """The actuated posture ``u`` [rad] (25) with both shoulders rolled ``abduction`` [rad] further
    out, away from the legs (LShoulderRoll up, RShoulderRoll down; clipped to their limits)."""
    names = nd.ACTUATED_JOINT_NAMES
    out = np.asarray(u, dtype=float).copy()
    for name, sign in (("LShoulderRoll", 1.0), ("RShoulderRoll", -1.0)):
        joint = nd.ACTUATED_JOINTS[names.index(name)]
        out[names.index(name)] = np.clip(out[names.index(name)] + sign * abduction, joint.lower, joint.upper)
    return out
