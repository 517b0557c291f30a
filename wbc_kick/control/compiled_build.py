"""The tick QP's numbers compiled to C: the same H, c, A and bounds as the numpy build of
:class:`~wbc_kick.control.problem.TickQP`, from the same inputs.

The numpy build is ~40 small array operations (~44 µs a tick on this project's machine, most of it
Python's cost per call); :func:`tick_qp_function` writes them as one CasADi function of one packed
input vector (the tick's kinematics, then what the phase's targets and the configuration set), which
:mod:`~wbc_kick.model.compiled` compiles with the tick's kinematics. The arithmetic is the numpy
build's, in its order, but sums may be grouped differently: the two agree to rounding (a test
compares them to 1e-12), not bit for bit.

The rotation errors are log(R* Rᵀ) as :func:`pinocchio.log3` defines them: ω = θ/(2 sin θ) (R − Rᵀ)^∨
with θ = acos((tr R − 1)/2), and ω = (1 + θ²/6)/2 (R − Rᵀ)^∨ below θ = 10⁻⁴. Near θ = π that form
loses its precision (Pinocchio switches formula 10⁻² before π), so the function also returns the
larger θ, and :class:`CompiledQPBuild` hands such a tick to the numpy build (a tick's rotation errors
are tenths of a radian).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import casadi as ca
import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import CompileError
from wbc_kick.model.compiled import CompiledFunction
from wbc_kick.model.support import SupportPolygon

#: Joints (the columns of every row) and the stacked task rows (TickKinematics.task_rows).
JOINTS, TASK_ROWS = 25, 13
#: Half-planes of the polygon blocks (limits.POLYGON_ROWS; that module imports the tick's kinematics,
#: which this one's library is compiled with, so the number is repeated here and a test compares them).
POLYGON_ROWS = 16
#: OSQP's infinity and the largest per-tick recovery of a violated polygon row [m] (limits.INF and
#: limits.COM_RECOVERY_STEP, compared by the same test).
INF, COM_RECOVERY_STEP, GRAVITY = 1e20, 0.002, 9.81
#: Constraint rows: joints, CoM polygon, capture point, clearance, reachable box (problem.ROW_BLOCKS).
ROWS = JOINTS + 2 * POLYGON_ROWS + 1 + 3
#: Above this θ [rad] of either rotation error the numpy build runs (module doc).
MAX_LOG_ANGLE = math.pi - 1e-2

#: The packed input, in order: (name, size); matrices row by row (numpy's order).
INPUT_LAYOUT = (
    # the tick's kinematics
    ("toe", 3), ("kick_rotation", 9), ("torso_rotation", 9), ("com", 3), ("task_rows", TASK_ROWS * JOINTS),
    ("u", JOINTS),
    # what the phase's targets set
    ("toe_target", 3), ("toe_step", 1), ("foot_yaw", 1), ("torso_target", 9), ("com_target", 3),
    ("weights", TASK_ROWS), ("retraction_weight", 1), ("ascent_step", 2), ("posture_reference", JOINTS),
    ("posture_weights", JOINTS), ("diagonal", JOINTS), ("half_planes", 2 * POLYGON_ROWS),
    ("offsets", POLYGON_ROWS), ("half_plane_count", 1), ("toe_height_min", 1),
    # fixed over a kick
    ("com_margin", 1), ("capture_point_margin", 1), ("dt", 1), ("joint_lower", JOINTS), ("joint_upper", JOINTS),
    ("max_step", JOINTS))
#: The output, in order: H (row by row), c, A (row by row), lower, upper, the larger log angle θ.
OUTPUT_LAYOUT = (("H", JOINTS * JOINTS), ("c", JOINTS), ("A", ROWS * JOINTS), ("lower", ROWS), ("upper", ROWS),
                 ("log_angle", 1))


def _slices(layout: tuple[tuple[str, int], ...]) -> dict[str, slice]:
    slices, start = {}, 0
    for name, size in layout:
        slices[name] = slice(start, start + size)
        start += size
    return slices


INPUT, OUTPUT = _slices(INPUT_LAYOUT), _slices(OUTPUT_LAYOUT)
INPUT_SIZE, OUTPUT_SIZE = INPUT["max_step"].stop, OUTPUT["log_angle"].stop


def _matrix(v: ca.SX, rows: int, columns: int) -> ca.SX:
    """The row-by-row vector ``v`` as a rows × columns matrix (CasADi reshapes column by column)."""
    return ca.reshape(v, columns, rows).T


def _log3(R: ca.SX) -> tuple[ca.SX, ca.SX]:
    """(log R, θ): the rotation vector [rad] of R and its angle (module doc)."""
    cosine = ca.fmin(ca.fmax((R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0, -1.0), 1.0)
    theta = ca.acos(cosine)
    ratio = ca.if_else(theta > 1e-4, theta / ca.sin(ca.fmax(theta, 1e-4)), 1.0 + theta * theta / 6.0)
    return ratio / 2.0 * ca.vertcat(R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]), theta


def _hessian(M: ca.SX, diagonal: ca.SX) -> ca.SX:
    """2 M Mᵀ + diag(``diagonal``), each entry above the diagonal computed once and used on both
    sides (exactly symmetric, as numpy's M Mᵀ is)."""
    n = M.shape[0]
    entries = [[ca.SX(0.0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            entries[i][j] = entries[j][i] = 2.0 * ca.dot(M[i, :], M[j, :]) + (diagonal[i] if i == j else 0.0)
    return ca.vertcat(*[ca.horzcat(*row) for row in entries])


def tick_qp_function(name: str, structure: np.ndarray | None = None) -> ca.Function:
    """``name(x) -> y``: the tick QP of :meth:`~wbc_kick.control.problem.TickQP.build` (``x`` laid out
    as :data:`INPUT_LAYOUT`, ``y`` as :data:`OUTPUT_LAYOUT`; the reachable box's bounds are left open
    for the caller, who looks them up in the grid).

    ``structure`` (13 × 25 bool): the task rows' entries that can be non-zero, where the others are
    zero for every configuration (the kinematics' own expressions say which: a joint off a body's
    path from the support sole moves none of its rows, e.g. an arm joint the toe); the products
    with those are left out (about half of H's). None: every entry may be non-zero.

    Cost ½ Δuᵀ H Δu + cᵀ Δu with M = [Jᵀ √W, √w_r J_xyᵀ]: H = 2 M Mᵀ + D (= 2 (Jᵀ W J + w_r J_xyᵀ J_xy) + D)
    and c = −2 (Jᵀ W r + w_r J_xyᵀ s + w_p ∘ (u_ref − u)), r the stacked errors (toe, sole, torso,
    CoM, yaw momentum 0), s the ascent's toe step (w_r = 0 outside the ascent), D the posture and
    regularisation diagonal."""
    x = ca.SX.sym("x", INPUT_SIZE)
    p = {key: x[block] for key, block in INPUT.items()}
    J = _matrix(p["task_rows"], TASK_ROWS, JOINTS)
    if structure is not None:
        if structure.shape != (TASK_ROWS, JOINTS):
            raise CompileError(f"the task rows' structure must be {TASK_ROWS}×{JOINTS}, got {structure.shape}")
        J = ca.vertcat(*[ca.horzcat(*[J[i, j] if structure[i, j] else ca.SX(0.0) for j in range(JOINTS)])
                         for i in range(TASK_ROWS)])
    toe, com = p["toe"], p["com"]
    error = p["toe_target"] - toe
    norm = ca.sqrt(ca.dot(error, error))
    error = ca.if_else(norm > p["toe_step"], error * (p["toe_step"] / norm), error)
    yaw = p["foot_yaw"]
    target_sole = ca.vertcat(ca.horzcat(ca.cos(yaw), -ca.sin(yaw), 0.0), ca.horzcat(ca.sin(yaw), ca.cos(yaw), 0.0),
                             ca.horzcat(0.0, 0.0, 1.0))
    sole_error, sole_angle = _log3(target_sole @ _matrix(p["kick_rotation"], 3, 3).T)
    torso_error, torso_angle = _log3(_matrix(p["torso_target"], 3, 3) @ _matrix(p["torso_rotation"], 3, 3).T)
    target = p["com_target"]
    residual = ca.vertcat(error, sole_error, torso_error, target[0] - com[0], target[1] - com[1],
                          target[2] - com[2], 0.0)
    root = ca.sqrt(p["weights"])
    M = J.T @ ca.diag(root)
    J_xy = J[:2, :]
    H = _hessian(ca.horzcat(M, ca.sqrt(p["retraction_weight"]) * J_xy.T), p["diagonal"])
    c = M @ (root * residual) + p["retraction_weight"] * (J_xy.T @ p["ascent_step"])
    c = -2.0 * (c + p["posture_weights"] * (p["posture_reference"] - p["u"]))
    # Rows: the joints' identity, the polygon's half-planes on the CoM and on the capture point,
    # the toe's height, the toe's box (bounds from the caller).
    planes = _matrix(p["half_planes"], POLYGON_ROWS, 2)
    AJ = planes @ J[9:11, :]
    Ac = planes @ com[:2]
    omega = ca.sqrt(GRAVITY / ca.fmax(com[2], 1e-3))
    gain = 1.0 + 1.0 / (omega * p["dt"])
    used = ca.DM(np.arange(POLYGON_ROWS, dtype=float)) < p["half_plane_count"]
    com_upper = ca.if_else(used, ca.fmax(p["offsets"] - p["com_margin"] - Ac, -COM_RECOVERY_STEP), INF)
    capture_upper = ca.if_else(used, ca.fmax(p["offsets"] - p["capture_point_margin"] - Ac, -COM_RECOVERY_STEP), INF)
    A = ca.vertcat(ca.DM.eye(JOINTS), AJ, gain * AJ, J[2, :], J[0:3, :])
    step = p["max_step"]
    high = ca.fmin(p["joint_upper"] - p["u"], step)
    low = ca.fmin(ca.fmax(p["joint_lower"] - p["u"], -step), high)
    open_low = ca.DM.ones(POLYGON_ROWS) * -INF
    lower = ca.vertcat(low, open_low, open_low, p["toe_height_min"] - toe[2], -INF * ca.DM.ones(3))
    upper = ca.vertcat(high, com_upper, capture_upper, INF, INF * ca.DM.ones(3))
    out = ca.vertcat(ca.vec(H.T), c, ca.vec(A.T), lower, upper, ca.fmax(sole_angle, torso_angle))
    return ca.Function(name, [x], [ca.densify(out)])


class CompiledQPBuild:
    """The compiled :func:`tick_qp_function` on its packed input buffer.

    Args:
        function: the loaded function.
        joint_lower, joint_upper: joint limits [rad] (25,); max_step: velocity limit × dt [rad] (25,).
        dt: control period [s]; com_margin, capture_point_margin: the polygon rows' margins [m].

    What stays fixed over a kick is written once; the posture's arrays and the polygon are
    rewritten only when the targets hand over other objects.
    """

    def __init__(self, function: CompiledFunction, joint_lower: FloatArray, joint_upper: FloatArray,
                 max_step: FloatArray, dt: float, com_margin: float, capture_point_margin: float) -> None:
        if (function.input_size, function.output_size) != (INPUT_SIZE, OUTPUT_SIZE):
            raise CompileError(f"{function.name} does not have this version's tick QP layout")
        self._function = function
        x = function.input
        self._x = x
        self._views = {name: x[block] for name, block in INPUT.items()}
        v = self._views
        v["joint_lower"][:], v["joint_upper"][:], v["max_step"][:] = joint_lower, joint_upper, max_step
        v["dt"][0], v["com_margin"][0], v["capture_point_margin"][0] = dt, com_margin, capture_point_margin
        self._kick_rotation, self._torso_rotation = v["kick_rotation"].reshape(3, 3), v["torso_rotation"].reshape(3, 3)
        self._torso_target, self._task_rows = v["torso_target"].reshape(3, 3), v["task_rows"].reshape(TASK_ROWS, JOINTS)
        self._planes = v["half_planes"].reshape(POLYGON_ROWS, 2)
        self._scalar = {name: INPUT[name].start for name in ("toe_step", "foot_yaw", "retraction_weight",
                                                             "half_plane_count", "toe_height_min")}
        self._polygon: SupportPolygon | None = None
        self._posture: tuple[FloatArray | None, FloatArray | None, FloatArray | None] = (None, None, None)

    def __call__(self, toe: FloatArray, kick_rotation: FloatArray, torso_rotation: FloatArray, com: FloatArray,
                 task_rows: FloatArray, u: FloatArray, toe_target: FloatArray, toe_step: float, foot_yaw: float,
                 torso_target: FloatArray, com_target: Sequence[float], weights: Sequence[float],
                 retraction_weight: float, ascent_step: FloatArray, posture_reference: FloatArray,
                 posture_weights: FloatArray, diagonal: FloatArray, polygon: SupportPolygon,
                 toe_height_min: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray] | None:
        """(H, c, A, lower, upper) of the tick (arrays of their own; the reachable box's rows open),
        or None where a rotation error is too near π for this formula (module doc)."""
        v, x, at = self._views, self._x, self._scalar
        v["toe"][:], v["com"][:], v["u"][:], v["toe_target"][:] = toe, com, u, toe_target
        self._kick_rotation[:], self._torso_rotation[:], self._task_rows[:] = kick_rotation, torso_rotation, task_rows
        self._torso_target[:] = torso_target
        v["com_target"][:], v["weights"][:], v["ascent_step"][:] = com_target, weights, ascent_step
        x[at["toe_step"]], x[at["foot_yaw"]], x[at["retraction_weight"]] = toe_step, foot_yaw, retraction_weight
        x[at["toe_height_min"]] = toe_height_min
        reference, weighting, diagonal_now = self._posture
        if posture_reference is not reference or posture_weights is not weighting or diagonal is not diagonal_now:
            v["posture_reference"][:], v["posture_weights"][:], v["diagonal"][:] = (posture_reference, posture_weights,
                                                                                  diagonal)
            self._posture = (posture_reference, posture_weights, diagonal)
        if polygon is not self._polygon:
            count = min(len(polygon.b), POLYGON_ROWS)
            self._planes[:] = 0.0
            self._planes[:count] = polygon.A[:count]
            v["offsets"][:] = 0.0
            v["offsets"][:count] = polygon.b[:count]
            x[at["half_plane_count"]] = count
            self._polygon = polygon
        out = self._function.evaluate()
        if not float(out[-1]) <= MAX_LOG_ANGLE:
            return None
        return (out[OUTPUT["H"]].reshape(JOINTS, JOINTS), out[OUTPUT["c"]], out[OUTPUT["A"]].reshape(ROWS, JOINTS),
                out[OUTPUT["lower"]], out[OUTPUT["upper"]])
