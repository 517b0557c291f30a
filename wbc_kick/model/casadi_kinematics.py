"""The NAO's kinematic tree as CasADi SX expressions of the 25 actuated coordinates u.

The PyPI ``pin`` wheel has no ``pinocchio.casadi``, so the tree is rebuilt symbolically from the
loaded Pinocchio model itself (``model.parents``, ``model.jointPlacements``, each revolute joint's
axis, ``model.inertias`` and the frames' placements), which keeps it the same model as
:class:`~wbc_kick.model.kinematics.NaoKinematics` by construction. With the base at identity every
joint placement in the torso frame is

    ᵗM_i(u) = ᵗM_parent(i)(u) · M_i⁰ · Rot(a_i, θ_i),   θ_i = (S u)_i,

where S is the HipYawPitch coupling of :class:`NaoKinematics` (both hip joints read the one
actuated coordinate). Rooting at the support sole s (paper's Σ_sup, support sole = identity)
maps any placement X to ˢX = (ᵗM_s)⁻¹ ᵗX; the CoM is c = Σ m_i (p_i + R_i c_i) / Σ m_i.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import SOLE_FRAME, TOE_FRAME, check_foot, other_foot

#: Axis of each axis-aligned revolute joint model of Pinocchio.
_ALIGNED_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class RootedKinematics:
    """Task quantities in Σ_sup as SX expressions of u [m, rad].

    Attributes:
        toe: kicking toe position (3×1) [m].
        kick_sole: kicking sole position (3×1) [m].
        kick_rotation: kicking sole rotation (3×3).
        torso_rotation: torso rotation (3×3).
        com: whole-body centre of mass (3×1) [m].
    """

    toe: ca.SX
    kick_sole: ca.SX
    kick_rotation: ca.SX
    torso_rotation: ca.SX
    com: ca.SX


@dataclass(frozen=True)
class RootedTaskRows:
    """One tick's task quantities in Σ_sup as SX expressions of the joint angles θ [m, rad], with
    their Jacobians in the 25 actuated rates u̇ (the hip pair's two columns summed).

    Attributes:
        toe, kick_sole, kick_rotation, torso_rotation, com: as :class:`RootedKinematics`.
        support_rotation, support_translation: the support sole's placement in the torso frame.
        rows: 13×25, rows 0–2 the toe's linear Jacobian, 3–5 and 6–8 the kicking sole's and the
            torso's angular Jacobians, 9–11 the CoM's, 12 the centroidal yaw momentum's [kg·m²]
            (the layout of :attr:`~wbc_kick.control.tick.TickKinematics.task_rows`).
    """

    toe: ca.SX
    kick_sole: ca.SX
    kick_rotation: ca.SX
    torso_rotation: ca.SX
    com: ca.SX
    support_rotation: ca.SX
    support_translation: ca.SX
    rows: ca.SX


def _axis_rotation(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    """Rot(a, θ) = I + sin θ [a]ₓ + (1 − cos θ) [a]ₓ² for a unit axis a (Rodrigues)."""
    K = ca.DM(pin.skew(axis))
    return ca.DM.eye(3) + ca.sin(angle) * K + (1.0 - ca.cos(angle)) * (K @ K)


def _joint_axis(joint: pin.JointModel) -> np.ndarray:
    """Unit rotation axis of a revolute joint model (in its own frame)."""
    name = joint.shortname()
    if name in _ALIGNED_AXES:
        return np.array(_ALIGNED_AXES[name])
    if name == "JointModelRevoluteUnaligned":
        axis = np.asarray(joint.extract().axis, dtype=float)
        return axis / np.linalg.norm(axis)
    raise ValueError(f"joint model {name} is not a revolute joint; the NAO tree has only revolute joints")


class CasadiKinematics:
    """Symbolic forward kinematics and CoM of the NAO, rooted at a support sole.

    Args:
        kin: the Pinocchio model to transcribe (default: a new :class:`NaoKinematics`).
    """

    def __init__(self, kin: NaoKinematics | None = None) -> None:
        self.kin = kin if kin is not None else NaoKinematics()
        model = self.kin.model
        #: Actuated coordinate read by each Pinocchio joint id ≥ 2 (the hip pair reads one).
        self._coordinate: dict[int, int] = {}
        for joint_id in range(2, model.njoints):
            v = model.joints[joint_id].idx_v
            self._coordinate[joint_id] = int(np.flatnonzero(self.kin.selection[v])[0])
        self._axes = {j: _joint_axis(model.joints[j]) for j in range(2, model.njoints)}
        self.n = self.kin.selection.shape[1]
        self._functions: dict[str, ca.Function] = {}

    # ---------------------------------------------------------------- expressions

    def placements(self, u: ca.SX) -> list[tuple[ca.SX, ca.SX]]:
        """(R, p) of every Pinocchio joint in the torso frame (index = joint id; 0 and 1 identity)."""
        return self.joint_placements({j: u[k] for j, k in self._coordinate.items()})

    def joint_placements(self, angles: dict[int, ca.SX]) -> list[tuple[ca.SX, ca.SX]]:
        """(R, p) of every Pinocchio joint in the torso frame for the joint angles [rad] by joint id
        (≥ 2), which need not keep the hip pair together (an encoder reading)."""
        model = self.kin.model
        eye, zero = ca.SX.eye(3), ca.SX.zeros(3, 1)
        out: list[tuple[ca.SX, ca.SX]] = [(eye, zero), (eye, zero)]
        for joint_id in range(2, model.njoints):
            R_parent, p_parent = out[model.parents[joint_id]]
            M0 = model.jointPlacements[joint_id]
            R_fixed = R_parent @ ca.DM(M0.rotation)
            p = p_parent + R_parent @ ca.DM(M0.translation)
            R = R_fixed @ _axis_rotation(self._axes[joint_id], angles[joint_id])
            out.append((R, p))
        return out

    def frame(self, joints: list[tuple[ca.SX, ca.SX]], name: str) -> tuple[ca.SX, ca.SX]:
        """(R, p) of a Pinocchio frame in the torso frame, given :meth:`placements`."""
        frame = self.kin.model.frames[self.kin.frame_id(name)]
        R_joint, p_joint = joints[frame.parentJoint]
        return R_joint @ ca.DM(frame.placement.rotation), p_joint + R_joint @ ca.DM(frame.placement.translation)

    def body_centres(self, joints: list[tuple[ca.SX, ca.SX]]) -> list[tuple[int, pin.Inertia, ca.SX]]:
        """(joint id, inertia, centre of mass in the torso frame [m]) of every body (the universe's
        inertia excluded, as Pinocchio does)."""
        model = self.kin.model
        return [(j, model.inertias[j], joints[j][1] + joints[j][0] @ ca.DM(model.inertias[j].lever))
                for j in range(1, model.njoints)]

    def com_in_torso(self, joints: list[tuple[ca.SX, ca.SX]]) -> ca.SX:
        """Whole-body CoM in the torso frame [m]."""
        bodies = self.body_centres(joints)
        return sum((inertia.mass * centre for _, inertia, centre in bodies), ca.SX.zeros(3, 1)) / sum(
            inertia.mass for _, inertia, _ in bodies)

    def rooted(self, u: ca.SX, support: str) -> RootedKinematics:
        """Task quantities of u rooted at the ``support`` sole (Σ_sup)."""
        check_foot(support)
        kick = other_foot(support)
        joints = self.placements(u)
        R_s, p_s = self.frame(joints, SOLE_FRAME[support])
        R_k, p_k = self.frame(joints, SOLE_FRAME[kick])
        _, p_toe = self.frame(joints, TOE_FRAME[kick])
        R_inv = R_s.T
        return RootedKinematics(
            toe=R_inv @ (p_toe - p_s), kick_sole=R_inv @ (p_k - p_s), kick_rotation=R_inv @ R_k,
            torso_rotation=R_inv, com=R_inv @ (self.com_in_torso(joints) - p_s))

    def _path(self, joint_id: int) -> set[int]:
        """The revolute joints (ids ≥ 2) between the torso and joint ``joint_id``, itself included."""
        path = set()
        while joint_id >= 2:
            path.add(joint_id)
            joint_id = self.kin.model.parents[joint_id]
        return path

    def rooted_task_rows(self, theta: ca.SX, support: str) -> RootedTaskRows:
        """The tick's task quantities for the 26 joint angles θ (Pinocchio's q[7:]) rooted at the
        ``support`` sole, with geometric Jacobians (no symbolic differentiation).

        With the support sole fixed, a point of body i moves with joint j (axis a_j through o_j, in
        Σ_sup) by σ_ij (a_j × (p − o_j)) and turns by σ_ij a_j, σ_ij = [j ∈ P(i)] − [j ∈ P(s)]
        (P: the joints between the torso and a body; a support-leg joint turns the torso's side
        the other way). The CoM's Jacobian is Σ m_i J_ci / M, and the centroidal momentum's vertical
        row Σ_i e_zᵀ (m_i (c_i − c) × J_ci + R_i Ī_i R_iᵀ J_ωi) (Ī_i about the body's CoM), the rows of
        Pinocchio's ``getFrameJacobian``, ``jacobianCenterOfMass`` and ``computeCentroidalMap``
        times the rooted basis B (a test checks them to 1e-12)."""
        check_foot(support)
        model = self.kin.model
        joints = self.joint_placements({j: theta[model.joints[j].idx_q - 7] for j in range(2, model.njoints)})
        R_s, p_s = self.frame(joints, SOLE_FRAME[support])
        R_inv = R_s.T
        origin = {j: R_inv @ (joints[j][1] - p_s) for j in range(2, model.njoints)}
        axis = {j: R_inv @ joints[j][0] @ ca.DM(self._axes[j]) for j in range(2, model.njoints)}
        support_path = self._path(model.frames[self.kin.frame_id(SOLE_FRAME[support])].parentJoint)

        def moving(body: int) -> list[tuple[int, float]]:
            path = self._path(body)
            return [(j, 1.0) for j in sorted(path - support_path)] + [(j, -1.0) for j in sorted(support_path - path)]

        def angular(body: int) -> ca.SX:
            columns = [ca.SX.zeros(3, 1) for _ in range(self.n)]
            for j, sign in moving(body):
                columns[self._coordinate[j]] += sign * axis[j]
            return ca.horzcat(*columns)

        def linear(point: ca.SX, body: int) -> ca.SX:
            columns = [ca.SX.zeros(3, 1) for _ in range(self.n)]
            for j, sign in moving(body):
                columns[self._coordinate[j]] += sign * ca.cross(axis[j], point - origin[j])
            return ca.horzcat(*columns)

        def rooted_frame(name: str) -> tuple[int, ca.SX, ca.SX]:
            R, p = self.frame(joints, name)
            return model.frames[self.kin.frame_id(name)].parentJoint, R_inv @ R, R_inv @ (p - p_s)

        kick = other_foot(support)
        toe_body, _, toe = rooted_frame(TOE_FRAME[kick])
        sole_body, kick_rotation, kick_sole = rooted_frame(SOLE_FRAME[kick])
        bodies = [(j, inertia, R_inv @ (centre - p_s), R_inv @ joints[j][0])
                  for j, inertia, centre in self.body_centres(joints)]
        mass = sum(inertia.mass for _, inertia, _, _ in bodies)
        com = sum((inertia.mass * centre for _, inertia, centre, _ in bodies), ca.SX.zeros(3, 1)) / mass
        J_com, J_yaw = ca.SX.zeros(3, self.n), ca.SX.zeros(1, self.n)
        for j, inertia, centre, R in bodies:
            if inertia.mass == 0.0:
                continue
            J_c = linear(centre, j)
            J_com += inertia.mass * J_c
            d = centre - com
            spin = (R @ ca.DM(inertia.inertia) @ R.T)[2, :] @ angular(j)  # e_zᵀ R Ī Rᵀ J_ω
            J_yaw += inertia.mass * (d[0] * J_c[1, :] - d[1] * J_c[0, :]) + spin
        rows = ca.vertcat(linear(toe, toe_body), angular(sole_body), angular(1), J_com / mass, J_yaw)
        return RootedTaskRows(toe=toe, kick_sole=kick_sole, kick_rotation=kick_rotation, torso_rotation=R_inv,
                              com=com, support_rotation=R_s, support_translation=p_s, rows=rows)

    # ---------------------------------------------------------------- numeric functions

    def function(self, support: str) -> ca.Function:
        """``f(u) -> (toe, kick_sole, kick_rotation, torso_rotation, com)`` rooted at ``support`` (cached)."""
        if support not in self._functions:
            u = ca.SX.sym("u", self.n)
            r = self.rooted(u, support)
            self._functions[support] = ca.Function(
                f"nao_rooted_{support}", [u], [r.toe, r.kick_sole, r.kick_rotation, r.torso_rotation, r.com],
                ["u"], ["toe", "kick_sole", "kick_rotation", "torso_rotation", "com"])
        return self._functions[support]

    def evaluate(self, u: np.ndarray, support: str) -> dict[str, np.ndarray]:
        """Numeric values of :meth:`function` at u, as numpy arrays (vectors flattened)."""
        values = self.function(support)(np.asarray(u, dtype=float))
        names = ("toe", "kick_sole", "kick_rotation", "torso_rotation", "com")
        return {n: (np.asarray(v).ravel() if v.shape[1] == 1 else np.asarray(v)) for n, v in zip(names, values,
                                                                                                   strict=True)}
