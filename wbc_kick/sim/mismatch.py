"""Model mismatch: the simulated robot differs from the controller's model, seeded and configurable.

Applied to the MuJoCo model only; the controller keeps the nominal Pinocchio model. This is
what makes the stabiliser matter, as on the real robot (paper Fig. 7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import mujoco
import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError, UnknownNameError


@dataclass(frozen=True)
class MismatchConfig:
    """Relative standard deviations of the perturbations (Gaussian, seeded).

    Attributes:
        mass: per-link mass scale std (e.g. 0.1 = ±10 %).
        com_offset: per-link CoM offset std [m].
        servo_gain: per-actuator kp/kv scale std.
        friction: floor sliding-friction scale std.
        damping: per-joint passive damping scale std.
        payload: an unmodelled mass fixed to the torso [kg] (a carried object, a battery the
            model lacks), at ``payload_offset``.
        payload_offset: where the payload sits in the torso frame [m].
    """

    mass: float = 0.0
    com_offset: float = 0.0
    servo_gain: float = 0.0
    friction: float = 0.0
    damping: float = 0.0
    payload: float = 0.0
    payload_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if len(self.payload_offset) != 3 or not all(math.isfinite(v) and abs(v) <= 0.2 for v in self.payload_offset):
            raise ConfigError(f"mismatch payload_offset must be three finite numbers within ±0.2 m, "
                              f"got {self.payload_offset!r}")
        for f in fields(self):
            if f.name == "payload_offset":
                continue
            value = getattr(self, f.name)
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ConfigError(f"mismatch {f.name} must be within [0, 1], got {value!r}")

    def scaled(self, factor: float) -> MismatchConfig:
        """The random perturbations' spreads × ``factor`` (each capped at 1); the payload is kept."""
        spreads = ("mass", "com_offset", "servo_gain", "friction", "damping")
        changes: dict[str, Any] = {name: min(1.0, getattr(self, name) * factor) for name in spreads}
        return replace(self, **changes)


MISMATCH_PRESETS: dict[str, MismatchConfig] = {
    "none": MismatchConfig(),
    "default": MismatchConfig(mass=0.05, com_offset=0.003, servo_gain=0.1, friction=0.05, damping=0.1),
    "severe": MismatchConfig(mass=0.2, com_offset=0.01, servo_gain=0.3, friction=0.25, damping=0.4),
}


def mismatch_preset(name: str, **override: Any) -> MismatchConfig:
    """A named preset with optional field overrides."""
    try:
        preset = MISMATCH_PRESETS[name]
    except KeyError:
        raise UnknownNameError("mismatch preset", name, MISMATCH_PRESETS) from None
    try:
        return replace(preset, **override)
    except TypeError as exc:
        valid = ", ".join(f.name for f in fields(MismatchConfig))
        raise ConfigError(f"unknown mismatch field in {sorted(override)}; valid fields: {valid}") from exc


def apply_mismatch(model: mujoco.MjModel, config: MismatchConfig, seed: int) -> None:
    """Perturb ``model`` in place (robot bodies, actuators, joints, floor); the ball is untouched."""
    rng = np.random.default_rng(seed)
    robot_bodies = [b for b in range(1, model.nbody) if model.body(b).name != "ball"]
    for b in robot_bodies:
        scale = max(0.5, 1.0 + config.mass * rng.standard_normal())
        model.body_mass[b] *= scale
        model.body_inertia[b] *= scale
        model.body_ipos[b] += config.com_offset * rng.standard_normal(3)
    for a in range(model.nu):
        scale = max(0.3, 1.0 + config.servo_gain * rng.standard_normal())
        model.actuator_gainprm[a, 0] *= scale
        model.actuator_biasprm[a, 1] *= scale  # position actuator: bias = −kp q − kv q̇
        model.actuator_biasprm[a, 2] *= scale
    robot_dofs = [d for d in range(model.nv) if model.body(model.dof_bodyid[d]).name != "ball"]
    for d in robot_dofs:
        model.dof_damping[d] *= max(0.0, 1.0 + config.damping * rng.standard_normal())
    if config.payload > 0.0:
        _add_payload(model, config.payload, np.asarray(config.payload_offset, dtype=float))
    floor = model.geom("floor").id
    model.geom_friction[floor, 0] *= max(0.3, 1.0 + config.friction * rng.standard_normal())
    # Masses and CoMs feed constants MuJoCo derives at compile time (subtree masses, the inverse
    # weights that scale contact softness); left stale, a perturbed robot rocks and falls standing.
    mujoco.mj_setConst(model, mujoco.MjData(model))


def _add_payload(model: mujoco.MjModel, mass: float, offset: FloatArray) -> None:
    """Fix a point mass [kg] to the torso at ``offset`` [m] (torso frame): the torso's mass, CoM and
    (parallel-axis, principal-axis diagonal) inertia change; the controller's model does not."""
    torso = model.body("torso").id
    m0, c0 = float(model.body_mass[torso]), model.body_ipos[torso].copy()
    total = m0 + mass
    com = (m0 * c0 + mass * offset) / total
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, model.body_iquat[torso])
    axes = rotation.reshape(3, 3)  # principal axes in the body frame (columns)
    inertia = np.diag(model.body_inertia[torso].copy())
    for m, p in ((m0, c0 - com), (mass, offset - com)):
        r = axes.T @ p
        inertia = inertia + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
    model.body_mass[torso] = total
    model.body_ipos[torso] = com
    model.body_inertia[torso] = np.diag(inertia)
