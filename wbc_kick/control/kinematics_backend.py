"""Where the tick's kinematics come from: Pinocchio, or the same tree compiled to C.

:func:`~wbc_kick.control.tick.tick_kinematics` runs Pinocchio's passes on the rooted configuration
(~30 µs alone, ~45 µs of a tick on this project's machine, most of it Python around small calls).
:class:`CompiledTickKinematics` evaluates :meth:`~wbc_kick.model.casadi_kinematics.CasadiKinematics.rooted_task_rows`
(the Pinocchio model transcribed into CasADi, with geometric Jacobians) compiled to C
(:mod:`~wbc_kick.model.compiled`): the same numbers to rounding (a test compares them to 1e-12)
in ~2.4 µs of C, ~11 µs with the Python that packs them into a
:class:`~wbc_kick.control.tick.TickKinematics`. Both backends also give the measured CoM (encoders
and IMU) that :class:`~wbc_kick.control.proprioception.Proprioception` reads. The compiled one's
library also holds the tick QP's build (:mod:`~wbc_kick.control.compiled_build`). Where no C
compiler is available the controller falls back to Pinocchio and numpy, and says why
(``kinematics_note`` in the result).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.control.compiled_build import tick_qp_function
from wbc_kick.control.config import KINEMATICS_BACKENDS
from wbc_kick.control.stabilizer import measured_com
from wbc_kick.control.tick import TickKinematics, tick_kinematics
from wbc_kick.errors import CompileError, ConfigError
from wbc_kick.model.casadi_kinematics import CasadiKinematics
from wbc_kick.model.compiled import CompiledFunction, compile_library, load_function
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import FEET, SOLE_FRAME, check_foot, other_foot

#: Version of the generated tick functions: raise it whenever their outputs change.
TICK_FUNCTIONS_VERSION = 4
#: The compiled function's output vector, in order: (name, shape); matrices row by row.
OUTPUT_LAYOUT = (("toe", (3,)), ("kick_sole", (3,)), ("kick_rotation", (3, 3)), ("torso_rotation", (3, 3)),
                 ("com", (3,)), ("support_rotation", (3, 3)), ("support_translation", (3,)), ("rows", (13, 25)))


def _output_slices() -> dict[str, slice]:
    slices, start = {}, 0
    for name, shape in OUTPUT_LAYOUT:
        size = int(np.prod(shape))
        slices[name] = slice(start, start + size)
        start += size
    return slices


_SLICES = _output_slices()
_TOE, _KICK_SOLE, _KICK_ROTATION, _TORSO_ROTATION, _COM, _SUPPORT_ROTATION, _SUPPORT_TRANSLATION, _ROWS = (
    _SLICES[name] for name, _ in OUTPUT_LAYOUT)
OUTPUT_SIZE = _ROWS.stop
#: The tick QP's functions in the same library, one per support (:mod:`~wbc_kick.control.compiled_build`).
QP_FUNCTION = "nao_tick_qp"


def tick_functions(kin: NaoKinematics) -> list[ca.Function]:
    """``nao_tick_<support>(θ) -> output`` for both supports, θ the 26 joint angles (Pinocchio's
    q[7:]) and the output laid out as :data:`OUTPUT_LAYOUT`, ``nao_measured_com_<support>((θ, q_imu)) -> c``
    (:func:`~wbc_kick.control.stabilizer.measured_com` of the rooted CoM and torso, q_imu the IMU's
    (w, x, y, z)), and ``nao_tick_qp_<support>(x) -> y``
    (:func:`~wbc_kick.control.compiled_build.tick_qp_function`, with the task rows' structural zeros
    of that support's expressions)."""
    tree = CasadiKinematics(kin)
    functions = []
    for support in FEET:
        theta = ca.SX.sym("theta", kin.model.nq - 7)
        r = tree.rooted_task_rows(theta, support)
        # vec() runs down columns, so vec(Xᵀ) lists X row by row (numpy's order).
        out = ca.vertcat(r.toe, r.kick_sole, ca.vec(r.kick_rotation.T), ca.vec(r.torso_rotation.T), r.com,
                         ca.vec(r.support_rotation.T), r.support_translation, ca.vec(r.rows.T))
        functions.append(ca.Function(f"nao_tick_{support}", [theta], [ca.densify(out)]))
        # The measured CoM alone: a function ~40 times smaller than the tick's, so it runs in its
        # own few microseconds instead of evicting the tick's code from the CPU's cache.
        imu = ca.SX.sym("imu", 4)
        functions.append(ca.Function(f"nao_measured_com_{support}", [ca.vertcat(theta, imu)],
                                     [ca.densify(_measured_com(r.com, r.torso_rotation, imu))]))
        rows = np.array([[not r.rows[i, j].is_zero() for j in range(r.rows.shape[1])] for i in range(r.rows.shape[0])])
        functions.append(tick_qp_function(f"{QP_FUNCTION}_{support}", rows))
    return functions


def _measured_com(com: ca.SX, torso_rotation: ca.SX, quaternion: ca.SX) -> ca.SX:
    """:func:`~wbc_kick.control.stabilizer.measured_com` in CasADi, in its order of operations: the
    IMU's rotation (Eigen's ``toRotationMatrix``), the tilt R_imu R_tᵀ with its yaw taken out, times
    the encoders' CoM."""
    w, x, y, z = quaternion[0], quaternion[1], quaternion[2], quaternion[3]
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz, txx, txy, txz = tx * w, ty * w, tz * w, tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    imu = ca.vertcat(ca.horzcat(1.0 - (tyy + tzz), txy - twz, txz + twy),
                     ca.horzcat(txy + twz, 1.0 - (txx + tzz), tyz - twx),
                     ca.horzcat(txz - twy, tyz + twx, 1.0 - (txx + tyy)))
    tilt = imu @ torso_rotation.T
    yaw = ca.atan2(tilt[1, 0], tilt[0, 0])
    c, s = ca.cos(-yaw), ca.sin(-yaw)
    unyaw = ca.vertcat(ca.horzcat(c, -s, 0.0), ca.horzcat(s, c, 0.0), ca.horzcat(0.0, 0.0, 1.0))
    return (unyaw @ tilt) @ com


def library_key(kin: NaoKinematics) -> str:
    """What the compiled library depends on: the model file, the functions' version, CasADi's."""
    source = f"{kin.model_hash}/{TICK_FUNCTIONS_VERSION}/{ca.CasadiMeta.version()}"
    return hashlib.sha256(source.encode()).hexdigest()[:16]


class PinocchioTickKinematics:
    """The tick's kinematics by Pinocchio (:func:`~wbc_kick.control.tick.tick_kinematics`).

    Args:
        kin: the controller's model.
        support: the support foot.
        note: why this backend runs where the compiled one was asked for, else None.
    """

    backend = "pinocchio"
    #: No compiled QP build comes with it.
    qp_function: CompiledFunction | None = None

    def __init__(self, kin: NaoKinematics, support: str, note: str | None = None) -> None:
        check_foot(support)
        self.kin, self.support, self.note = kin, support, note
        self._data = kin.model.createData()
        self._sole = kin.frame_id(SOLE_FRAME[support])

    def __call__(self, u: FloatArray) -> TickKinematics:
        return tick_kinematics(self.kin, u, self.support)

    def com_and_torso(self, joint_positions: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The encoders' CoM [m] and torso rotation in the (not gravity-aligned) Σ_sup, from the 26
        joint angles in NAOqi order: c_sup = R_sᵀ (c − p_s) and R_sᵀ, (p_s, R_s) the support sole
        in the torso frame (one kinematics pass with the base at identity)."""
        model = self.kin.model
        com = pin.centerOfMass(model, self._data, self.kin.q_from_naoqi(joint_positions))
        sole = pin.updateFramePlacement(model, self._data, self._sole)
        torso = sole.rotation.T
        return torso @ (com - sole.translation), torso

    def measured_com(self, joint_positions: FloatArray, imu_quaternion: FloatArray) -> FloatArray:
        """The measured CoM in the gravity-aligned Σ_sup [m] (:func:`~wbc_kick.control.stabilizer.measured_com`)
        from the 26 joint angles in NAOqi order and the IMU's (w, x, y, z)."""
        return measured_com(*self.com_and_torso(joint_positions), imu_quaternion)


class CompiledTickKinematics:
    """The tick's kinematics by the compiled :func:`tick_functions` (the same numbers as Pinocchio's).

    Args:
        kin: the controller's model.
        support: the support foot.
        folder: where the library is kept (default :func:`~wbc_kick.model.compiled.cache_folder`).

    Raises :class:`~wbc_kick.errors.CompileError` where it cannot be compiled or loaded.
    """

    backend = "compiled"
    note = None

    def __init__(self, kin: NaoKinematics, support: str, folder: Path | None = None) -> None:
        check_foot(support)
        self.kin, self.support, self.kick = kin, support, other_foot(support)
        library = compile_library("nao_tick", library_key(kin), lambda: tick_functions(kin), folder)
        self._function = load_function(library, f"nao_tick_{support}")
        self._com = load_function(library, f"nao_measured_com_{support}")
        #: The tick QP's build, compiled with the kinematics (:class:`~wbc_kick.control.problem.TickQP`).
        self.qp_function: CompiledFunction | None = load_function(library, f"{QP_FUNCTION}_{support}")
        joints = kin.model.nq - 7
        if ((self._function.input_size, self._function.output_size, self._com.input_size, self._com.output_size)
                != (joints, OUTPUT_SIZE, joints + 4, 3)):
            raise CompileError(f"{library} does not hold this version's tick functions")
        #: θ = Pinocchio's q[7:] from u (the revolute joints' q and v indices differ by one).
        self._theta_from_u = np.ascontiguousarray(kin.selection[6:])
        #: θ from the 26 joint angles in NAOqi order.
        self._theta_from_naoqi = np.argsort(kin.q_index)

    def __call__(self, u: FloatArray) -> TickKinematics:
        theta = self._theta_from_u @ u
        out = self._function(theta)  # a new array: the fields below are views of it
        base = pin.SE3(out[_SUPPORT_ROTATION].reshape(3, 3), out[_SUPPORT_TRANSLATION]).inverse()
        rows = out[_ROWS].reshape(13, 25)
        return TickKinematics(
            q=np.concatenate([pin.SE3ToXYZQUAT(base), theta]), u=u.copy(), support=self.support, kick=self.kick,
            toe=out[_TOE], J_toe=rows[0:3], kick_sole=out[_KICK_SOLE], kick_rotation=out[_KICK_ROTATION].reshape(3, 3),
            J_kick_angular=rows[3:6], torso_rotation=out[_TORSO_ROTATION].reshape(3, 3), J_torso_angular=rows[6:9],
            com=out[_COM], J_com=rows[9:12], J_yaw_momentum=rows[12:13], task_rows=rows)

    def measured_com(self, joint_positions: FloatArray, imu_quaternion: FloatArray) -> FloatArray:
        """As :meth:`PinocchioTickKinematics.measured_com`, in one compiled call."""
        buffer = self._com.input
        buffer[:-4] = np.asarray(joint_positions, dtype=float)[self._theta_from_naoqi]
        buffer[-4:] = imu_quaternion
        return self._com.evaluate()


TickKinematicsBackend = PinocchioTickKinematics | CompiledTickKinematics


def tick_kinematics_backend(kin: NaoKinematics, support: str, choice: str = "compiled") -> TickKinematicsBackend:
    """The backend ``choice`` (:data:`KINEMATICS_BACKENDS`); "compiled" falls back to Pinocchio,
    with the reason in its ``note``, where the library cannot be compiled or loaded."""
    if choice not in KINEMATICS_BACKENDS:
        raise ConfigError(f"kinematics must be one of {', '.join(KINEMATICS_BACKENDS)}, got {choice!r}")
    if choice == "pinocchio":
        return PinocchioTickKinematics(kin, support)
    try:
        return CompiledTickKinematics(kin, support)
    except CompileError as exc:
        return PinocchioTickKinematics(kin, support, note=f"compiled kinematics unavailable: {exc}")
