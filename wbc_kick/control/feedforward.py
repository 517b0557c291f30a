"""Servo feed-forward: the position servos lag and sag, so the command leads the plan.

NAO's joints are position servos, τ = k_p (u_cmd − q) − k_v q̇. Holding the one-leg stance they
deflect by τ / k_p (up to 0.6° per leg joint, which puts the kicking toe ~1 cm below and inside
the planned one). The command is

    u_cmd = u + α τ_u(u) / k_p

with α ∈ [0, 1] the share of the weight on the support sole (its FSRs) and τ_u the static motor
torques of the posture standing on the support sole:

    g(q) = Sᵀτ + J_sᵀ f,   f = J_s,baseᵀ⁻¹ g_base,   τ_u = Sᵀ (g − J_sᵀ f)

(the sole wrench f from the six unactuated base rows, :func:`single_support_torques`). With the
sole fixed this is the gradient of the potential energy M g c_z(u), so the controller takes it
from the tick's rooted CoM Jacobian, τ_u = M g ∂c_z/∂u (:meth:`ServoFeedforward.offset`; a test
checks the two to 1e-12). Standing on one leg the deflection falls from up to 0.64° to below
0.05°. The servos' velocity lag (k_v + d) u̇ / k_p and the inertial terms are left out on purpose:
leading by the QP's per-tick steps fed their dither back into the servos (a chatter at 50 Hz), and
by their second differences shook the robot off its feet.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray, clip, solve
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import SOLE_FRAME

#: Largest feed-forward per joint [rad] (a leg servo at its peak torque deflects ≈ 0.08–0.12 rad).
MAX_OFFSET = 0.12


def single_support_torques(kin: NaoKinematics, q: FloatArray, support: str) -> FloatArray:
    """Static motor torques [N·m] (25, actuated order) that hold ``q`` standing on ``support``: the
    reference the controller's M g ∂c_z/∂u is tested against.

    The base of ``q`` must be rooted with the support sole flat (gravity along −z of Σ_sup).
    """
    data = kin.model.createData()
    gravity = pin.computeGeneralizedGravity(kin.model, data, q)
    pin.computeJointJacobians(kin.model, data, q)
    pin.updateFramePlacements(kin.model, data)
    J_sole = pin.getFrameJacobian(kin.model, data, kin.frame_id(SOLE_FRAME[support]), pin.LOCAL_WORLD_ALIGNED)
    wrench = solve(J_sole[:, :6].T, gravity[:6])
    return np.asarray(kin.selection.T @ (gravity - J_sole.T @ wrench))


class ServoFeedforward:
    """The command offset u_cmd − u [rad] of the module docstring.

    Args:
        kin: the model (its mass and gravity).
    """

    def __init__(self, kin: NaoKinematics) -> None:
        #: M g [N]: the static torques are M g ∂c_z/∂u [N·m].
        self.weight = float(pin.computeTotalMass(kin.model)) * float(np.linalg.norm(kin.model.gravity.linear))
        self.kp = np.array([j.kp for j in nd.ACTUATED_JOINTS])

    def offset(self, com_height_jacobian: FloatArray, support_share: float) -> FloatArray:
        """Offset [rad] (25) from ∂c_z/∂u [m/rad] (25: the z row of the rooted CoM Jacobian,
        ``TickKinematics.J_com[2]``); ``support_share`` ∈ [0, 1] is the fraction of the weight on
        the support sole."""
        share = min(max(float(support_share), 0.0), 1.0)  # a scalar: np.clip costs ~15 µs here
        if share == 0.0:
            return np.zeros(len(self.kp))
        return clip((share * self.weight) * com_height_jacobian / self.kp, -MAX_OFFSET, MAX_OFFSET)
