"""Numbers of the NAO H25 V5, transcribed from ``shared/reference/nao_h25_facts.md``.

This module is the single source of truth of the robot model: :mod:`wbc_kick.model.generate`
writes ``models/nao/nao.urdf`` (Pinocchio) and ``models/nao/nao.xml`` (MuJoCo) from it.
Section numbers (§) refer to the facts sheet. Units: m, kg, kg·m², rad, rad/s, N·m.

Modelling choices (where the sources disagree or are silent):

* FootHeight = 0.04511 m, the SoftBank URDF value, so that the sole, the FSRs and the
  B-Human foot box share one plane (§11.1). The left sole is at (0, 0.050, -0.33301) at zero pose.
* Joint position limits are the NAOqi V4/V5 values (§2.1); RKneePitch uses its own
  documented range, not the left values the URDF reuses (§11.3).
* Velocity limits are the V4/V5 no-load joint speeds, motor rpm / reduction (§2.4);
  effort limits are the SoftBank URDF values (§2.3) in the URDF; the MuJoCo servos saturate at
  the derived stall torques of §8.2 (motor stall torque × reduction: 11.97 N·m for the 201.3
  joints, 7.78 N·m for the 130.85 joints, 2.27 / 2.61 N·m for the 150.27 / 173.22 joints), since
  the URDF efforts are nominal values that NAO exceeds briefly whenever it stands on one leg.
* Inertias are about the link CoM, in link axes (§4.1, §4.2), as both URDF and MJCF expect.
* Hands (LHand/RHand, 0..1) are revolute stubs of 2e-6 kg, like the SoftBank URDF stubs;
  the hand mass is in ``l_wrist``/``r_wrist``.
* Rotor inertias are not in the facts sheet. We assume Maxon-class rotors
  (RE-max 24: 4.0e-7 kg·m², RE-max 17: 8.6e-8, A-max 12: 6e-9) and reflect them through the
  gear reductions of §8.2 as MuJoCo ``armature`` (J_rotor · N²).
* The foot's collision shape is the sole footprint of B-Human's outline (§5.3): a box from
  the heel (x = -0.055) to x = 0.055, and a vertical cylinder of radius r_f = 0.0444 m
  (half the sole width, 88.8 mm) centred there, whose front reaches x = 0.0994 (outline: 0.09942).
  This is the "round front" of the paper's Fig. 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

SQRT1_2 = math.sqrt(0.5)

#: Sole below the ankle-roll axis [m] (§1.2, §11.1).
FOOT_HEIGHT = 0.04511
#: Height of the foot's collision box [m] (§9: 30 mm, bottom face on the sole plane).
FOOT_THICKNESS = 0.030
#: Half width of the sole = radius of its round front, r_f [m] (§5.3 outline: y ∈ [-0.05002, 0.03877]).
FOOT_FRONT_RADIUS = 0.0444
#: Sole extents in the ankle frame of the LEFT foot [m] (§5.3, heel from §9).
SOLE_BACK_X = -0.055
SOLE_Y_OUTER_LEFT = 0.05002
SOLE_Y_INNER_LEFT = -0.03877
#: Centre of the round front, left foot, ankle frame [m].
TOE_CENTER_X = 0.0994 - FOOT_FRONT_RADIUS
TOE_CENTER_Y_LEFT = 0.5 * (SOLE_Y_OUTER_LEFT + SOLE_Y_INNER_LEFT)
#: The kick point: centre of the round front at mid height of the foot, ankle frame (left) [m].
#: The reachable grid holds this point, so the paper's p_f (eq 2) is directly a grid point.
TOE_LEFT = (TOE_CENTER_X, TOE_CENTER_Y_LEFT, -FOOT_HEIGHT + 0.5 * FOOT_THICKNESS)


@dataclass(frozen=True)
class Inertial:
    """Mass [kg], CoM [m] in the link frame, inertia about the CoM [kg·m²] (ixx iyy izz ixy ixz iyz)."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class Shape:
    """A primitive geometry in a link frame.

    ``kind`` is box (size = half extents), sphere (radius,), cylinder (radius, half height).
    ``rpy`` is the fixed-axis roll-pitch-yaw [rad] of the shape in the link frame.
    """

    kind: str
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    role: str = "collision"  # "collision" or "sole" (the only geoms that touch the ground standing)


@dataclass(frozen=True)
class Joint:
    """An actuated revolute joint (§1.2, §2)."""

    name: str
    parent: str
    child: str
    origin: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float  # [rad/s]
    effort: float  # URDF effort [N·m]
    reduction: float  # gear ratio (§8.2)
    rotor_inertia: float  # [kg·m²], assumption (see module doc)
    kp: float  # servo stiffness [N·m/rad]
    peak_torque: float  # servo saturation in MuJoCo [N·m]

    @property
    def armature(self) -> float:
        """Reflected rotor inertia [kg·m²]."""
        return self.rotor_inertia * self.reduction**2

    @property
    def kv(self) -> float:
        """Servo damping [N·m·s/rad]: kv = 2ζ·sqrt(kp·armature)."""
        return 2.0 * SERVO_DAMPING_RATIO * math.sqrt(self.kp * self.armature)


@dataclass(frozen=True)
class Frame:
    """A fixed frame (sole, toe, FSR, IMU, camera) attached to a link."""

    name: str
    parent: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    kind: str = "site"  # site | fsr | camera | imu


@dataclass(frozen=True)
class Link:
    name: str
    inertial: Inertial
    shapes: tuple[Shape, ...] = field(default_factory=tuple)


# Rotor inertias [kg·m²] (assumption, module doc).
_RE_MAX_24 = 4.0e-7
_RE_MAX_17 = 8.6e-8
_A_MAX_12 = 6.0e-9
_HAND_MOTOR = 2.0e-9

#: Servo damping ratio ζ (assumption).
SERVO_DAMPING_RATIO = 0.9
#: Passive joint damping [N·m·s/rad] and dry friction [N·m] (gearbox losses; assumption).
JOINT_DAMPING = 0.05
JOINT_FRICTIONLOSS = 0.01

# Servo stiffness [N·m/rad]: a leg joint deflects about 1° under the one-leg stance's load
# (~1.5 N·m), like NAO at stiffness 1; arms and head are softer.
_KP_LEG = 100.0
_KP_ARM = 12.0
_KP_HEAD = 6.0
_KP_HAND = 0.5

# (velocity [rad/s], effort [N·m], reduction, rotor inertia, kp, peak torque [N·m]) per joint type.
_HIP_ROLL_LIKE = (4.318, 3.348, 201.3, _RE_MAX_24, _KP_LEG, 11.97)  # HipYawPitch, HipRoll, AnkleRoll
_PITCH_LIKE = (6.643, 3.023, 130.85, _RE_MAX_24, _KP_LEG, 7.78)  # HipPitch, KneePitch, AnklePitch
_HEAD_YAW = (7.457, 1.547, 150.27, _RE_MAX_17, _KP_HEAD, 2.27)
_HEAD_PITCH = (6.469, 1.532, 173.22, _RE_MAX_17, _KP_HEAD, 2.61)
_SHOULDER_PITCH = (7.457, 1.329, 150.27, _RE_MAX_17, _KP_ARM, 2.27)
_SHOULDER_ROLL = (6.469, 1.7835, 173.22, _RE_MAX_17, _KP_ARM, 2.61)
_ELBOW_YAW = (7.457, 1.547, 150.27, _RE_MAX_17, _KP_ARM, 2.27)
_ELBOW_ROLL = (6.469, 1.532, 173.22, _RE_MAX_17, _KP_ARM, 2.61)
_WRIST_YAW = (17.381, 0.4075, 50.61, _A_MAX_12, _KP_ARM, 0.4075)
_HAND = (24.273, 0.292, 36.24, _HAND_MOTOR, _KP_HAND, 0.292)


def _j(name, parent, child, origin, axis, lower, upper, params) -> Joint:  # type: ignore[no-untyped-def]
    return Joint(name, parent, child, origin, axis, lower, upper, *params)


# Joint table in NAOqi order (§1.2 origins/axes, §2.1 limits).
JOINTS: tuple[Joint, ...] = (
    _j("HeadYaw", "torso", "Neck", (0, 0, 0.1265), (0, 0, 1), -2.085700, 2.085700, _HEAD_YAW),
    _j("HeadPitch", "Neck", "Head", (0, 0, 0), (0, 1, 0), -0.672000, 0.514900, _HEAD_PITCH),
    _j("LShoulderPitch", "torso", "LShoulder", (0, 0.098, 0.100), (0, 1, 0), -2.085700, 2.085700, _SHOULDER_PITCH),
    _j("LShoulderRoll", "LShoulder", "LBicep", (0, 0, 0), (0, 0, 1), -0.314159, 1.326450, _SHOULDER_ROLL),
    _j("LElbowYaw", "LBicep", "LElbow", (0.105, 0.015, 0), (1, 0, 0), -2.085700, 2.085700, _ELBOW_YAW),
    _j("LElbowRoll", "LElbow", "LForeArm", (0, 0, 0), (0, 0, 1), -1.544620, -0.034907, _ELBOW_ROLL),
    _j("LWristYaw", "LForeArm", "l_wrist", (0.05595, 0, 0), (1, 0, 0), -1.823800, 1.823800, _WRIST_YAW),
    _j("LHand", "l_wrist", "l_gripper", (0.05775, 0, -0.01231), (1, 0, 0), 0.0, 1.0, _HAND),
    _j("LHipYawPitch", "torso", "LPelvis", (0, 0.050, -0.085), (0, SQRT1_2, -SQRT1_2), -1.145303, 0.740810, _HIP_ROLL_LIKE),
    _j("LHipRoll", "LPelvis", "LHip", (0, 0, 0), (1, 0, 0), -0.379472, 0.790477, _HIP_ROLL_LIKE),
    _j("LHipPitch", "LHip", "LThigh", (0, 0, 0), (0, 1, 0), -1.535889, 0.484090, _PITCH_LIKE),
    _j("LKneePitch", "LThigh", "LTibia", (0, 0, -0.100), (0, 1, 0), -0.092346, 2.112528, _PITCH_LIKE),
    _j("LAnklePitch", "LTibia", "LAnklePitch", (0, 0, -0.1029), (0, 1, 0), -1.189516, 0.922747, _PITCH_LIKE),
    _j("LAnkleRoll", "LAnklePitch", "l_ankle", (0, 0, 0), (1, 0, 0), -0.397880, 0.769001, _HIP_ROLL_LIKE),
    _j("RHipYawPitch", "torso", "RPelvis", (0, -0.050, -0.085), (0, SQRT1_2, SQRT1_2), -1.145303, 0.740810, _HIP_ROLL_LIKE),
    _j("RHipRoll", "RPelvis", "RHip", (0, 0, 0), (1, 0, 0), -0.790477, 0.379472, _HIP_ROLL_LIKE),
    _j("RHipPitch", "RHip", "RThigh", (0, 0, 0), (0, 1, 0), -1.535889, 0.484090, _PITCH_LIKE),
    _j("RKneePitch", "RThigh", "RTibia", (0, 0, -0.100), (0, 1, 0), -0.103083, 2.120198, _PITCH_LIKE),
    _j("RAnklePitch", "RTibia", "RAnklePitch", (0, 0, -0.1029), (0, 1, 0), -1.186448, 0.932056, _PITCH_LIKE),
    _j("RAnkleRoll", "RAnklePitch", "r_ankle", (0, 0, 0), (1, 0, 0), -0.768992, 0.397935, _HIP_ROLL_LIKE),
    _j("RShoulderPitch", "torso", "RShoulder", (0, -0.098, 0.100), (0, 1, 0), -2.085700, 2.085700, _SHOULDER_PITCH),
    _j("RShoulderRoll", "RShoulder", "RBicep", (0, 0, 0), (0, 0, 1), -1.326450, 0.314159, _SHOULDER_ROLL),
    _j("RElbowYaw", "RBicep", "RElbow", (0.105, -0.015, 0), (1, 0, 0), -2.085700, 2.085700, _ELBOW_YAW),
    _j("RElbowRoll", "RElbow", "RForeArm", (0, 0, 0), (0, 0, 1), 0.034907, 1.544620, _ELBOW_ROLL),
    _j("RWristYaw", "RForeArm", "r_wrist", (0.05595, 0, 0), (1, 0, 0), -1.823800, 1.823800, _WRIST_YAW),
    _j("RHand", "r_wrist", "r_gripper", (0.05775, 0, -0.01213), (1, 0, 0), 0.0, 1.0, _HAND),
)

#: The mimic joint: RHipYawPitch = 1.0 · LHipYawPitch + 0 (§1.3). One motor, one actuator.
COUPLED_JOINT = "RHipYawPitch"
COUPLING_MASTER = "LHipYawPitch"

_D2R = math.pi / 180.0


def _foot_shapes(side: float) -> tuple[Shape, ...]:
    """Sole box + round toe cylinder for one foot; ``side`` = +1 left, -1 right (mirror y)."""
    y_c = side * TOE_CENTER_Y_LEFT
    z_c = -FOOT_HEIGHT + 0.5 * FOOT_THICKNESS
    half_len = 0.5 * (TOE_CENTER_X - SOLE_BACK_X)
    return (
        Shape("box", (half_len, FOOT_FRONT_RADIUS, 0.5 * FOOT_THICKNESS),
              (SOLE_BACK_X + half_len, y_c, z_c), role="sole"),
        Shape("cylinder", (FOOT_FRONT_RADIUS, 0.5 * FOOT_THICKNESS), (TOE_CENTER_X, y_c, z_c), role="sole"),
    )


def _leg_shapes(side: float) -> dict[str, tuple[Shape, ...]]:
    p = "L" if side > 0 else "R"
    f = "l" if side > 0 else "r"
    return {
        f"{p}Hip": (Shape("sphere", (0.055,), (0, 0, -0.010)),),
        f"{p}Thigh": (Shape("box", (0.035, 0.035, 0.045), (0, 0, -0.050), (0, -10 * _D2R, 0)),),
        f"{p}Tibia": (Shape("box", (0.035, 0.035, 0.045), (0, 0, -0.051375), (0, 10 * _D2R, 0)),),
        f"{f}_ankle": _foot_shapes(side),
    }


def _arm_shapes(side: float) -> dict[str, tuple[Shape, ...]]:
    p = "L" if side > 0 else "R"
    f = "l" if side > 0 else "r"
    return {
        f"{p}Bicep": (Shape("box", (0.070, 0.025, 0.025), (0.025, 0, 0), (45 * _D2R, 0, side * 10 * _D2R)),),
        f"{p}ForeArm": (Shape("box", (0.0275, 0.0235, 0.0235), (0.027, 0, 0.005), (45 * _D2R, 0, 0)),),
        f"{f}_wrist": (Shape("box", (0.040, 0.025, 0.025), (0.040, 0, 0)),),
    }


# Collision primitives, §9 (B-Human SimRobot V6 shapes), feet from §5.3 (module doc).
SHAPES: dict[str, tuple[Shape, ...]] = {
    "torso": (Shape("box", (0.050, 0.060, 0.095), (0, 0, 0.020)),),
    "Head": (Shape("sphere", (0.062,), (0, 0, 0.055)),),
    **_leg_shapes(+1.0),
    **_leg_shapes(-1.0),
    **_arm_shapes(+1.0),
    **_arm_shapes(-1.0),
}

_STUB = Inertial(2e-6, (0.0, 0.0, 0.0), (1.1e-9, 1.1e-9, 1.1e-9, 0.0, 0.0, 0.0))

# §4.1: mass, CoM (link frame), inertia about CoM (ixx iyy izz ixy ixz iyz).
INERTIALS: dict[str, Inertial] = {
    "torso": Inertial(1.04956, (-0.00413, 0, 0.04342), (0.00308361, 0.0028835, 0.0015924, 1.43116e-05, -3.30211e-05, -2.70793e-05)),
    "Neck": Inertial(0.07842, (-1e-05, 0, -0.02742), (1.60324e-05, 1.70394e-05, 5.53372e-06, 1.57e-09, 3.16276e-09, -5.295e-08)),
    "Head": Inertial(0.60533, (-0.00112, 0, 0.05258), (0.000957766, 0.000816836, 0.000984976, 8.78814e-06, 5.33702e-06, -2.99579e-05)),
    "LShoulder": Inertial(0.09304, (-0.00165, -0.02663, 0.00014), (1.83025e-05, 1.39005e-05, 2.01862e-05, 2.06011e-06, 1.88776e-09, -3.66592e-07)),
    "LBicep": Inertial(0.15777, (0.02455, 0.00563, 0.0033), (8.7181e-05, 0.000274712, 0.000241812, -2.53381e-05, -1.4213e-05, 4.71439e-07)),
    "LElbow": Inertial(0.06483, (-0.02744, 0, -0.00014), (5.59588e-06, 2.66179e-05, 2.76294e-05, 4.21e-09, 2.92241e-07, -1.84e-09)),
    "LForeArm": Inertial(0.07761, (0.02556, 0.00281, 0.00076), (2.46746e-05, 3.83837e-05, 3.59708e-05, 3.23152e-06, 1.58221e-06, 1.39194e-07)),
    "l_wrist": Inertial(0.18533, (0.03434, -0.00088, 0.00308), (6.86477e-05, 0.000135756, 0.000133228, 1.15465e-07, -2.87254e-06, 2.67539e-06)),
    "l_gripper": _STUB,
    "RShoulder": Inertial(0.09304, (-0.00165, 0.02663, 0.00014), (1.83025e-05, 1.39005e-05, 2.01862e-05, -2.06011e-06, 1.88776e-09, 3.66592e-07)),
    "RBicep": Inertial(0.15777, (0.02455, -0.00563, 0.0033), (0.000103401, 0.00027077, 0.000254529, 5.48849e-05, -1.32643e-05, 9.16707e-06)),
    "RElbow": Inertial(0.06483, (-0.02744, 0, -0.00014), (5.59588e-06, 2.66179e-05, 2.76294e-05, 4.21e-09, 2.92241e-07, -1.84e-09)),
    "RForeArm": Inertial(0.07761, (0.02556, -0.00281, 0.00076), (2.47331e-05, 3.84719e-05, 3.59319e-05, -3.2418e-06, 9.06451e-07, -1.38804e-07)),
    "r_wrist": Inertial(0.18533, (0.03434, 0.00088, 0.00308), (6.86477e-05, 0.000135756, 0.000133228, 1.13165e-05, -2.87254e-06, 3.68003e-06)),
    "r_gripper": _STUB,
    "LPelvis": Inertial(0.06981, (-0.00781, -0.01114, 0.02661), (2.3407e-05, 4.76355e-05, 4.97021e-05, 1.07922e-06, -1.76003e-06, 2.76058e-06)),
    "LHip": Inertial(0.14053, (-0.01549, 0.00029, -0.00515), (2.38445e-05, 6.08246e-05, 5.43691e-05, -6.53605e-07, 7.12893e-06, -2.14072e-07)),
    "LThigh": Inertial(0.38968, (0.00138, 0.00221, -0.05373), (0.000509844, 0.000465358, 0.000301098, 2.11296e-06, 5.64129e-05, -7.91029e-06)),
    "LTibia": Inertial(0.30142, (0.00453, 0.00225, -0.04936), (0.000446171, 0.000388084, 0.000185516, 3.70584e-06, -3.09008e-05, 6.01953e-06)),
    "LAnklePitch": Inertial(0.13416, (0.00045, 0.00029, 0.00685), (3.22034e-05, 6.7943e-05, 5.48269e-05, -8.83212e-09, 4.27549e-06, 2.84849e-07)),
    "l_ankle": Inertial(0.17184, (0.02542, 0.0033, -0.03239), (8.72911e-05, 0.000353024, 0.000412846, 8.71925e-06, -2.10563e-06, 3.73459e-07)),
    "RPelvis": Inertial(0.06981, (-0.00781, 0.01114, 0.02661), (3.18766e-05, 5.18361e-05, 5.39657e-05, -1.07152e-06, -1.77295e-06, -7.00664e-06)),
    "RHip": Inertial(0.14053, (-0.01549, -0.00029, -0.00515), (2.38475e-05, 6.0824e-05, 5.43727e-05, 6.12085e-07, 7.10235e-06, 2.12392e-07)),
    "RThigh": Inertial(0.38968, (0.00138, -0.00221, -0.05373), (0.000510607, 0.0004665, 0.000301333, -2.02799e-06, 5.69893e-05, 7.09563e-06)),
    "RTibia": Inertial(0.30142, (0.00453, -0.00225, -0.04936), (0.000446921, 0.000387711, 0.000183741, -3.96872e-06, -3.94009e-05, -5.00034e-06)),
    "RAnklePitch": Inertial(0.13416, (0.00045, -0.00029, 0.00685), (3.22017e-05, 6.79885e-05, 5.48747e-05, 4.68321e-08, 4.28821e-06, -2.71089e-07)),
    "r_ankle": Inertial(0.17184, (0.02542, -0.0033, -0.03239), (8.71513e-05, 0.000352156, 0.000412125, -8.53992e-06, -2.35184e-06, -4.81708e-07)),
}

LINKS: tuple[Link, ...] = tuple(Link(name, inertial, SHAPES.get(name, ())) for name, inertial in INERTIALS.items())

_SOLE_Z = -FOOT_HEIGHT
_FSR_Z = -FOOT_HEIGHT
_TOP_PITCH = 0.0209435
_BOTTOM_PITCH = 0.692896

#: Fixed frames (§1.2 soles, §5.1 FSRs, §6.1 cameras, §6.2 IMU) and the toe kick points.
FRAMES: tuple[Frame, ...] = (
    Frame("l_sole", "l_ankle", (0, 0, _SOLE_Z)),
    Frame("r_sole", "r_ankle", (0, 0, _SOLE_Z)),
    Frame("l_toe", "l_ankle", TOE_LEFT),
    Frame("r_toe", "r_ankle", (TOE_LEFT[0], -TOE_LEFT[1], TOE_LEFT[2])),
    Frame("LFsrFL", "l_ankle", (0.07025, 0.0299, _FSR_Z), kind="fsr"),
    Frame("LFsrFR", "l_ankle", (0.07025, -0.0231, _FSR_Z), kind="fsr"),
    Frame("LFsrRL", "l_ankle", (-0.03025, 0.0299, _FSR_Z), kind="fsr"),
    Frame("LFsrRR", "l_ankle", (-0.02965, -0.0191, _FSR_Z), kind="fsr"),
    Frame("RFsrFL", "r_ankle", (0.07025, 0.0231, _FSR_Z), kind="fsr"),
    Frame("RFsrFR", "r_ankle", (0.07025, -0.0299, _FSR_Z), kind="fsr"),
    Frame("RFsrRL", "r_ankle", (-0.03025, 0.0191, _FSR_Z), kind="fsr"),
    Frame("RFsrRR", "r_ankle", (-0.02965, -0.0299, _FSR_Z), kind="fsr"),
    Frame("CameraTop_frame", "Head", (0.05871, 0, 0.06364), (0, _TOP_PITCH, 0), kind="camera"),
    Frame("CameraBottom_frame", "Head", (0.05071, 0, 0.01774), (0, _BOTTOM_PITCH, 0), kind="camera"),
    Frame("imu_gyro", "torso", (-0.008, 0.006, 0.029), kind="imu"),
    Frame("imu_accel", "torso", (-0.008, 0.00606, 0.027), kind="imu"),
)

#: Camera field of view, V4/V5 MT9M114 (§6.1): horizontal and vertical [deg].
CAMERA_HFOV_DEG = 60.97
CAMERA_VFOV_DEG = 47.64

#: The stand posture [rad]: knees bent, sole parallel to the torso (HipPitch + Knee + AnklePitch = 0),
#: arms hanging beside the body. Joints not listed are 0.
STAND_POSE: dict[str, float] = {
    "HeadPitch": 0.0,
    "LShoulderPitch": 1.45, "LShoulderRoll": 0.15, "LElbowYaw": -1.2, "LElbowRoll": -0.5, "LHand": 0.3,
    "RShoulderPitch": 1.45, "RShoulderRoll": -0.15, "RElbowYaw": 1.2, "RElbowRoll": 0.5, "RHand": 0.3,
    "LHipPitch": -0.42, "LKneePitch": 0.84, "LAnklePitch": -0.42,
    "RHipPitch": -0.42, "RKneePitch": 0.84, "RAnklePitch": -0.42,
}

JOINT_NAMES: tuple[str, ...] = tuple(j.name for j in JOINTS)
#: Actuated joints: one motor each, the coupled RHipYawPitch has none (25 DOF).
ACTUATED_JOINT_NAMES: tuple[str, ...] = tuple(n for n in JOINT_NAMES if n != COUPLED_JOINT)
#: The actuated joints themselves, in that order.
ACTUATED_JOINTS: tuple[Joint, ...] = tuple(j for j in JOINTS if j.name != COUPLED_JOINT)


def stand_joint_positions() -> dict[str, float]:
    """The stand posture for every joint (NAOqi names) [rad]; the coupled joint follows its master."""
    q = {name: STAND_POSE.get(name, 0.0) for name in JOINT_NAMES}
    q[COUPLED_JOINT] = q[COUPLING_MASTER]
    return q
