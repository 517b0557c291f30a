"""Pinocchio kinematics of the NAO: joint maps, forward kinematics, frame and CoM Jacobians.

The model has a free flyer at ``torso`` (Pinocchio leaves mass attached to the universe out of
the CoM, so the torso must be a moving body). With the base at identity every quantity is in the
torso frame. The two HipYawPitch joints are one motor: the URDF keeps both as revolute joints
(RHipYawPitch has a ``mimic`` tag), and the controller works in the 25 actuated coordinates u,
mapped to Pinocchio's joint velocities by ``v = S u̇`` where the LHipYawPitch column of S has a
one in both hip rows. Jacobians in u are ``J S``, so the pair can never move apart in anything
the controller computes.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ModelError, UnknownNameError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.files import file_hash, model_file


class NaoKinematics:
    """Pinocchio model + data of the NAO with name-based access.

    Args:
        urdf_path: URDF to load; default ``models/nao/nao.urdf``.
    """

    def __init__(self, urdf_path: Path | None = None) -> None:
        path = Path(urdf_path) if urdf_path is not None else model_file("nao.urdf")
        if not path.is_file():
            raise ModelError(f"URDF {path} does not exist")
        try:
            self.model: pin.Model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        except Exception as exc:  # Pinocchio raises ValueError/RuntimeError on parse errors
            raise ModelError(f"cannot parse URDF {path}: {exc}") from exc
        missing = [n for n in nd.JOINT_NAMES if not self.model.existJointName(n)]
        if missing:
            raise ModelError(f"URDF {path} lacks NAO joints {missing}")
        self.data: pin.Data = self.model.createData()
        self._frame_ids = {f.name: i for i, f in enumerate(self.model.frames)}
        #: The configuration of the last :meth:`forward`.
        self.q: FloatArray = pin.neutral(self.model)
        self.model_hash = file_hash(path)
        self.joint_names: tuple[str, ...] = nd.JOINT_NAMES
        self.actuated_names: tuple[str, ...] = nd.ACTUATED_JOINT_NAMES
        joints = [self.model.joints[self.model.getJointId(n)] for n in nd.JOINT_NAMES]
        #: Pinocchio q and v index of each NAOqi joint, in NAOqi order.
        self.q_index = np.array([j.idx_q for j in joints])
        self.v_index = np.array([j.idx_v for j in joints])
        #: v index of each actuated coordinate (the master's for the hip pair).
        self.actuated_v_index = self.v_index[[nd.JOINT_NAMES.index(n) for n in nd.ACTUATED_JOINT_NAMES]]
        self.selection = self._coupling_matrix()
        #: Reduced velocity map (nv × 31): v = T w with w = (base twist 6, actuated rates 25).
        self.reduced = np.hstack([np.eye(self.model.nv, 6), self.selection])
        #: q index of each reduced coordinate (-1 for the six base coordinates).
        self.reduced_q_index = np.concatenate(
            [np.full(6, -1), self.q_index[[nd.JOINT_NAMES.index(n) for n in nd.ACTUATED_JOINT_NAMES]]])
        #: Joint limits in NAOqi order [rad].
        self.lower = self.model.lowerPositionLimit[self.q_index].copy()
        self.upper = self.model.upperPositionLimit[self.q_index].copy()

    def _coupling_matrix(self) -> FloatArray:
        """S (nv × 25) with v = S u̇; the coupled hip joint copies its master's column."""
        s = np.zeros((self.model.nv, len(self.actuated_names)))
        col = {n: k for k, n in enumerate(self.actuated_names)}
        for name, idx in zip(self.joint_names, self.v_index, strict=True):
            s[idx, col[nd.COUPLING_MASTER if name == nd.COUPLED_JOINT else name]] = 1.0
        return s

    # ---------------------------------------------------------------- joint maps

    def q_from_joints(self, joints: Mapping[str, float] | None = None) -> FloatArray:
        """Pinocchio configuration from NAOqi joint names [rad]; unnamed joints are 0.

        Naming only LHipYawPitch also sets RHipYawPitch (one motor).
        """
        q = pin.neutral(self.model)
        if not joints:
            return q
        index = dict(zip(self.joint_names, self.q_index, strict=True))
        for name, value in joints.items():
            if name not in index:
                raise UnknownNameError("joint", name, self.joint_names)
            q[index[name]] = float(value)
        if nd.COUPLING_MASTER in joints and nd.COUPLED_JOINT not in joints:
            q[index[nd.COUPLED_JOINT]] = float(joints[nd.COUPLING_MASTER])
        return q

    def q_from_naoqi(self, values: FloatArray) -> FloatArray:
        """Pinocchio q from a vector in NAOqi joint order (26 values)."""
        q = pin.neutral(self.model)
        q[self.q_index] = values
        return q

    def naoqi_from_q(self, q: FloatArray) -> FloatArray:
        """Vector in NAOqi joint order from a Pinocchio q."""
        return np.asarray(q)[self.q_index]

    def q_from_actuated(self, u: FloatArray) -> FloatArray:
        """Configuration (base at identity) from the 25 actuated coordinates [rad]."""
        q = pin.neutral(self.model)
        q[self.q_index] = (self.selection @ u)[self.v_index]
        return q

    def actuated_from_q(self, q: FloatArray) -> FloatArray:
        """The 25 actuated coordinates of q (the master hip value for the pair)."""
        return np.asarray(q)[self.q_index[[self.joint_names.index(n) for n in self.actuated_names]]]

    # ---------------------------------------------------------------- frames

    def frame_id(self, name: str) -> int:
        """Pinocchio frame id; :class:`UnknownNameError` lists the valid frames."""
        try:
            return self._frame_ids[name]
        except KeyError:
            raise UnknownNameError("frame", name, self._frame_ids) from None

    def forward(self, q: FloatArray) -> None:
        """Forward kinematics, frame placements, joint Jacobians and CoM (+ its Jacobian) for q."""
        self.q = q
        # jacobianCenterOfMass runs the joint pass and fills every joint Jacobian (data.J) on the
        # way: the same numbers as computeJointJacobians first, without a second pass.
        pin.jacobianCenterOfMass(self.model, self.data, q, False)
        pin.updateFramePlacements(self.model, self.data)

    def frame_placement(self, name: str) -> pin.SE3:
        """Placement of a frame in the torso frame (after :meth:`forward`)."""
        return self.data.oMf[self.frame_id(name)]

    def frame_position(self, q: FloatArray, name: str) -> FloatArray:
        """Position of a frame in the torso frame [m] (computes FK)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame_id(name)].translation.copy()

    def frame_jacobian(self, name: str) -> FloatArray:
        """6×nv Jacobian of a frame, LOCAL_WORLD_ALIGNED (after :meth:`forward`)."""
        return pin.getFrameJacobian(self.model, self.data, self.frame_id(name), pin.LOCAL_WORLD_ALIGNED)

    def com(self, q: FloatArray) -> FloatArray:
        """Whole-body CoM in the torso frame [m]."""
        return pin.centerOfMass(self.model, self.data, q).copy()

    @property
    def total_mass(self) -> float:
        """Total mass [kg]."""
        return float(pin.computeTotalMass(self.model))

    def random_configuration(self, rng: np.random.Generator) -> FloatArray:
        """Uniform random q within the joint limits, with the hip pair coupled."""
        u_lo = self.actuated_from_q(self.model.lowerPositionLimit)
        u_hi = self.actuated_from_q(self.model.upperPositionLimit)
        return self.q_from_actuated(rng.uniform(u_lo, u_hi))
