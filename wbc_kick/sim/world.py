"""The simulated world: MuJoCo physics stepped at ≤ 2 ms, a controller called every 10 ms.

The controller sees only what NAO senses (:class:`SensorReading`: encoders, IMU, FSRs), with
optional seeded noise. Commands are servo targets of the 25 motors; like NAO's DCM, each
target is approached no faster than the joint's velocity limit (the setpoint ramps at
``velocity × dt`` per physics step) and the servo torque is clipped at the effort limit.
Ground truth (CoM, soles, ball) is available to the harness for scoring, never to a controller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from wbc_kick.arrays import FloatArray, clip
from wbc_kick.errors import ConfigError, ModelError, UnknownNameError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.balls import BALLS, DEFAULT_BALL, get_ball
from wbc_kick.model.files import SCENE_FILES, model_file
from wbc_kick.model.sensors import FSR_NAMES, SensorReading
from wbc_kick.model.support import SupportPolygon, transform_footprint

#: A sole closer than this to the floor counts as on the ground [m].
GROUND_CONTACT_HEIGHT = 0.003
#: The robot has fallen when the torso is lower than this [m] or tilted more than FALL_TILT.
FALL_TORSO_HEIGHT = 0.18
FALL_TILT = math.radians(50.0)
_SENSOR_BIT = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


@dataclass(frozen=True)
class NoiseConfig:
    """Sensor noise standard deviations (Gaussian, seeded). Zero means a perfect sensor.

    Attributes:
        joint_position: encoder noise [rad].
        joint_velocity: [rad/s].
        gyro: [rad/s].
        accelerometer: [m/s²].
        orientation: IMU attitude noise, a random rotation of this angle scale [rad].
        fsr: [N].
    """

    joint_position: float = 0.0
    joint_velocity: float = 0.0
    gyro: float = 0.0
    accelerometer: float = 0.0
    orientation: float = 0.0
    fsr: float = 0.0

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"noise {name} must be a finite value ≥ 0, got {value!r}")

    @classmethod
    def realistic(cls) -> NoiseConfig:
        """Noise in the range of NAO's sensors (12-bit encoders, MEMS IMU, FSR ±0.2 N)."""
        return cls(joint_position=0.0015, joint_velocity=0.02, gyro=0.005, accelerometer=0.05,
                   orientation=0.003, fsr=0.2)


@dataclass(frozen=True)
class SimConfig:
    """Simulation settings.

    Attributes:
        ball: ball name (see :data:`wbc_kick.model.balls.BALLS`).
        physics_dt: MuJoCo timestep [s], 0 < dt ≤ 0.002.
        control_dt: controller period [s], a whole multiple of physics_dt (NAO's DCM: 0.01).
        seed: seed of the sensor noise.
        noise: sensor noise.
        servo_rate_limit: ramp servo setpoints at the joint velocity limits.
    """

    ball: str = DEFAULT_BALL
    physics_dt: float = 0.002
    control_dt: float = 0.01
    seed: int = 0
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    servo_rate_limit: bool = True

    def __post_init__(self) -> None:
        if self.ball not in BALLS:
            raise UnknownNameError("ball", self.ball, BALLS)
        if not (math.isfinite(self.physics_dt) and 0.0 < self.physics_dt <= 0.002):
            raise ConfigError(f"physics_dt must be in (0, 0.002] s, got {self.physics_dt!r}")
        ratio = self.control_dt / self.physics_dt
        if not (math.isfinite(ratio) and ratio >= 1.0 and abs(ratio - round(ratio)) < 1e-9):
            raise ConfigError(
                f"control_dt must be a whole multiple ≥ 1 of physics_dt={self.physics_dt}, got {self.control_dt!r}")

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(self.control_dt / self.physics_dt)


def _quat_mul(a: FloatArray, b: FloatArray) -> FloatArray:
    out = np.empty(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


class Simulation:
    """A MuJoCo NAO scene with sensors, rate-limited servos and ground-truth accessors.

    Args:
        config: simulation settings.
        scene_path: a scene file; default the generated scene for ``config.ball``.
    """

    def __init__(self, config: SimConfig | None = None, scene_path: Path | None = None) -> None:
        self.config = config or SimConfig()
        self.ball = get_ball(self.config.ball)
        path = Path(scene_path) if scene_path is not None else model_file(SCENE_FILES[self.config.ball])
        if not path.is_file():
            raise ModelError(f"scene file {path} does not exist")
        try:
            self.model = mujoco.MjModel.from_xml_path(str(path))
        except ValueError as exc:
            raise ModelError(f"cannot load scene {path}: {exc}") from exc
        self.model.opt.timestep = self.config.physics_dt
        self.data = mujoco.MjData(self.model)
        self._rng = np.random.default_rng(self.config.seed)
        self._joint_qpos = np.array([self.model.joint(n).qposadr[0] for n in nd.JOINT_NAMES])
        self._joint_dof = np.array([self.model.joint(n).dofadr[0] for n in nd.JOINT_NAMES])
        self._actuators = np.array([self.model.actuator(n).id for n in nd.ACTUATED_JOINT_NAMES])
        self._max_speed = np.array([j.velocity for j in nd.ACTUATED_JOINTS])
        self._sensor = {name: (self.model.sensor(name).adr[0], self.model.sensor(name).dim[0])
                        for name in ("gyro", "accelerometer", "imu_orientation", *FSR_NAMES)}
        self._torso = self.model.body("torso").id
        self._ball_qpos = self.model.joint("ball_root").qposadr[0]
        self._ball_dof = self.model.joint("ball_root").dofadr[0]
        self._sole_sites = {"left": self.model.site("l_sole").id, "right": self.model.site("r_sole").id}
        # The reading's sensors gathered in one index: gyro 3, accelerometer 3, quaternion 4, FSRs.
        self._reading_sensors = np.concatenate([np.arange(*self._span(n))
                                                for n in ("gyro", "accelerometer", "imu_orientation")]
                                               + [[self._sensor[n][0]] for n in FSR_NAMES])
        self._noise_scale: tuple[NoiseConfig, FloatArray] | None = None
        self.target = np.zeros(len(nd.ACTUATED_JOINT_NAMES))
        #: mjtWarning names by index, looked up once (the session reads the counters every tick).
        self._warning_names = [mujoco.mjtWarning(i).name for i in range(len(self.data.warning))]
        self.reset()

    # ---------------------------------------------------------------- state

    def reset(self, keyframe: str = "stand") -> SensorReading:
        """Reset to a keyframe (``stand``); servo targets hold the keyframe's ctrl."""
        try:
            key = self.model.keyframe(keyframe)
        except KeyError:
            names = [self.model.key(i).name for i in range(self.model.nkey)]
            raise UnknownNameError("keyframe", keyframe, names) from None
        mujoco.mj_resetDataKeyframe(self.model, self.data, key.id)
        mujoco.mj_forward(self.model, self.data)
        self._rng = np.random.default_rng(self.config.seed)
        self.target = self.data.ctrl[self._actuators].copy()
        return self.read_sensors()

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def _span(self, name: str) -> tuple[int, int]:
        adr, dim = self._sensor[name]
        return int(adr), int(adr + dim)

    def _noise_scales(self, noise: NoiseConfig) -> FloatArray:
        """Standard deviation of each draw of a reading, in draw order: joint positions, joint
        velocities, (the orientation's axis 3 and angle 1 when it is noisy,) gyro, accelerometer, FSRs."""
        if self._noise_scale is None or self._noise_scale[0] is not noise:
            n = len(nd.JOINT_NAMES)
            orientation = [1.0, 1.0, 1.0, noise.orientation] if noise.orientation > 0.0 else []
            scale = np.array([noise.joint_position] * n + [noise.joint_velocity] * n + orientation
                             + [noise.gyro] * 3 + [noise.accelerometer] * 3 + [noise.fsr] * len(FSR_NAMES))
            self._noise_scale = (noise, scale)
        return self._noise_scale[1]

    def read_sensors(self) -> SensorReading:
        """The sensor reading now, with the configured noise.

        All of a reading's noise is one draw of standard normals scaled per entry: the same numbers,
        in the same order, as one ``normal(0, σ, size)`` per sensor (numpy's normal is loc + σ·z)."""
        noise = self.config.noise
        scale = self._noise_scales(noise)
        z = scale * self._rng.standard_normal(len(scale))
        n = len(nd.JOINT_NAMES)
        q = self.data.qpos[self._joint_qpos] + z[:n]
        dq = self.data.qvel[self._joint_dof] + z[n:2 * n]
        sensors = self.data.sensordata[self._reading_sensors]
        quat = sensors[6:10]
        k = 2 * n
        if noise.orientation > 0.0:
            dquat = np.empty(4)
            mujoco.mju_axisAngle2Quat(dquat, z[k:k + 3] + 1e-12, float(z[k + 3]))
            quat = _quat_mul(quat, dquat)
            k += 4
        return SensorReading(
            time=self.time,
            joint_positions=q,
            joint_velocities=dq,
            gyro=sensors[0:3] + z[k:k + 3],
            accelerometer=sensors[3:6] + z[k + 3:k + 6],
            imu_orientation=quat / math.sqrt(float(quat @ quat)),
            fsr=np.maximum(sensors[10:] + z[k + 6:], 0.0),
        )

    # ---------------------------------------------------------------- stepping

    def step(self, command: FloatArray) -> SensorReading:
        """Apply 25 servo targets [rad] for one control tick; return the next reading.

        Non-finite targets are replaced by the previous target (nothing inside the loop raises).
        """
        command = np.asarray(command, dtype=float)
        if command.shape != self.target.shape:
            raise ConfigError(f"command must have {self.target.size} entries (ACTUATED_JOINT_NAMES), "
                              f"got shape {command.shape}")
        goal = np.where(np.isfinite(command), command, self.target)
        lo, hi = self.model.actuator_ctrlrange[self._actuators].T
        goal = clip(goal, lo, hi)
        substeps = self.config.substeps
        opt = self.model.opt
        ctrl = self.data.ctrl
        target = self.target.copy()  # stepped in place below; self.target is never aliased out
        if self.config.servo_rate_limit:
            max_step = self._max_speed * opt.timestep
            low_step = -max_step
            step = np.empty_like(target)
        # Only the last substep's sensors are read: the others skip MuJoCo's sensor stage (its
        # accelerometer and touch sensors cost a post-constraint RNE pass, ~10 % of a step). The
        # sensors only report, so the physics is bit-identical. A caller's own flags are kept.
        flags = opt.disableflags
        try:
            for k in range(substeps):
                if self.config.servo_rate_limit:  # target += clip(goal − target, ±max_step), in place
                    np.subtract(goal, target, out=step)
                    np.maximum(step, low_step, out=step)
                    np.minimum(step, max_step, out=step)
                    target += step
                else:
                    target[:] = goal
                ctrl[self._actuators] = target
                opt.disableflags = flags if k == substeps - 1 else flags | _SENSOR_BIT
                mujoco.mj_step(self.model, self.data)
        finally:
            opt.disableflags = flags
            self.target = target
        return self.read_sensors()

    def place_obstacle(self, x: float, y: float, radius: float, height: float = 0.3) -> None:
        """Stand the obstacle cylinder (an opponent's leg) on the floor at world (x, y) [m] and
        let it collide."""
        values = (x, y, radius, height)
        if not all(math.isfinite(v) for v in values) or radius <= 0.0 or height <= 0.0:
            raise ConfigError(f"obstacle needs finite x, y and radius, height > 0 [m], got {values}")
        g = self.model.geom("obstacle").id
        self.model.geom_size[g, :2] = (radius, 0.5 * height)
        self.model.geom_pos[g] = (x, y, 0.5 * height)
        self.model.geom_rbound[g] = math.hypot(radius, 0.5 * height)
        self.model.geom_aabb[g] = (0.0, 0.0, 0.0, radius, radius, 0.5 * height)
        self.model.geom_contype[g] = self.model.geom_conaffinity[g] = 1
        mujoco.mj_forward(self.model, self.data)

    def set_torso_force(self, force: FloatArray) -> None:
        """External force [N] (world) on the torso's CoM, held until changed (pushes)."""
        force = np.asarray(force, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise ConfigError(f"torso force must be three finite numbers [N], got {force!r}")
        self.data.xfrc_applied[self._torso, :3] = force

    # ---------------------------------------------------------------- ground truth

    def com(self) -> FloatArray:
        """Whole-body CoM of the robot in the world [m]."""
        return self.data.subtree_com[self._torso].copy()

    def torso_pose(self) -> tuple[FloatArray, FloatArray]:
        """Torso rotation (3×3) and position in the world."""
        return self.data.xmat[self._torso].reshape(3, 3).copy(), self.data.xpos[self._torso].copy()

    def sole_pose(self, side: str) -> tuple[FloatArray, FloatArray]:
        """Sole rotation (3×3) and position of ``"left"``/``"right"`` in the world."""
        if side not in self._sole_sites:
            raise UnknownNameError("foot", side, self._sole_sites)
        sid = self._sole_sites[side]
        return self.data.site_xmat[sid].reshape(3, 3).copy(), self.data.site_xpos[sid].copy()

    def soles_on_ground(self) -> list[str]:
        """Soles whose lowest footprint point is within GROUND_CONTACT_HEIGHT of the floor."""
        feet = []
        for side in ("left", "right"):
            rot, pos = self.sole_pose(side)
            if pos[2] - 0.5 * nd.FOOT_THICKNESS * (1 - rot[2, 2]) < GROUND_CONTACT_HEIGHT and rot[2, 2] > 0.9:
                feet.append(side)
        return feet

    def support_polygon(self) -> SupportPolygon | None:
        """Convex hull of the footprints of the soles on the ground (world xy), or None."""
        feet = self.soles_on_ground()
        if not feet:
            return None
        pts = np.vstack([transform_footprint(side, *self.sole_pose(side)) for side in feet])
        return SupportPolygon.from_points(pts)

    def com_margin(self) -> float:
        """Signed distance of the CoM's ground projection inside the support polygon [m]."""
        polygon = self.support_polygon()
        return -math.inf if polygon is None else polygon.signed_distance(self.com()[:2])

    def fallen(self) -> bool:
        """True when the torso is low or strongly tilted."""
        rot, pos = self.torso_pose()
        return bool(pos[2] < FALL_TORSO_HEIGHT or rot[2, 2] < math.cos(FALL_TILT))

    def ball_position(self) -> FloatArray:
        """Ball centre in the world [m]."""
        return self.data.qpos[self._ball_qpos:self._ball_qpos + 3].copy()

    def ball_velocity(self) -> FloatArray:
        """Ball linear velocity in the world [m/s]."""
        return self.data.qvel[self._ball_dof:self._ball_dof + 3].copy()

    def set_ball(self, position: FloatArray, velocity: FloatArray | None = None, rolling: bool = False) -> None:
        """Place the ball (centre [m], world) with an optional linear velocity [m/s]; with
        ``rolling`` it also spins at ω = ẑ × v / r, so it rolls without slipping from the start."""
        position = np.asarray(position, dtype=float)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise ConfigError(f"ball position must be 3 finite numbers, got {position!r}")
        self.data.qpos[self._ball_qpos:self._ball_qpos + 3] = position
        self.data.qpos[self._ball_qpos + 3:self._ball_qpos + 7] = (1.0, 0.0, 0.0, 0.0)
        self.data.qvel[self._ball_dof:self._ball_dof + 6] = 0.0
        if velocity is not None:
            self.data.qvel[self._ball_dof:self._ball_dof + 3] = velocity
            if rolling:
                radius = float(self.model.geom_size[self.model.geom("ball").id][0])
                spin = np.cross([0.0, 0.0, 1.0], np.asarray(velocity, dtype=float)) / radius
                self.data.qvel[self._ball_dof + 3:self._ball_dof + 6] = spin
        mujoco.mj_forward(self.model, self.data)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far (name → count), only those that occurred."""
        numbers = self.data.warning.number  # one array read (iterating the structs costs ~0.5 ms)
        return {self._warning_names[i]: int(numbers[i]) for i in np.flatnonzero(numbers)}

    def apply_torso_impulse(self, impulse: FloatArray) -> None:
        """Add a linear impulse [N·s] to the torso (an instantaneous push)."""
        dof = self.model.joint("root").dofadr[0]
        mass = self.model.body_subtreemass[self._torso]
        self.data.qvel[dof:dof + 3] += np.asarray(impulse, dtype=float) / mass
