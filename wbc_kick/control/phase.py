"""The kick's phases, what a phase asks of one tick's QP, and the record each tick leaves."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from wbc_kick.arrays import FloatArray
from wbc_kick.model.support import SupportPolygon
from wbc_kick.reach.grid import ReachableGrid


class Phase(StrEnum):
    """The paper's four phases (§II.A), and done."""

    PREPARATION = "preparation"
    RETRACTION = "retraction"
    EXECUTION = "execution"
    WRAP_UP = "wrap-up"
    DONE = "done"


#: The phases a break-off can leave (into wrap-up).
BREAKABLE = (Phase.PREPARATION, Phase.RETRACTION, Phase.EXECUTION)


@dataclass
class Targets:
    """What the current phase asks of the QP at this tick (all in Σ_sup).

    Attributes:
        toe: toe target [m].
        com_xy: CoM ground-projection target [m].
        polygon: the support polygon the CoM rows keep the CoM in.
        foot_yaw: toe yaw target [rad].
        foot_weight: toe weight of this tick (0: the configured default).
        toe_step: the per-tick clip of the toe move [m].
        ascent_gradient: ∇f_δ at the toe when the retraction ascends f_δ, else None.
        ascent_step: the ascent's step per tick [m].
        grid: the reachable grid the toe must stay in, or None.
        toe_height_min: lowest toe height [m] (−1: none).
        posture_legs: the legs' posture weight of this tick [1/rad²] (0: the configured default).
        posture_reference: the posture [rad] (25) this tick pulls towards (None: the one-leg stance).
        com_height: the CoM height to keep [m] (None: the stand's).
        torso_attitude: the torso attitude (3×3) the stabiliser's inclination applies on (None: upright).
    """

    toe: FloatArray
    com_xy: FloatArray
    polygon: SupportPolygon
    foot_yaw: float = 0.0
    foot_weight: float = 0.0
    toe_step: float = 0.01
    ascent_gradient: FloatArray | None = None
    ascent_step: float = 0.0
    grid: ReachableGrid | None = None
    toe_height_min: float = -1.0
    posture_legs: float = 0.0
    posture_reference: FloatArray | None = None
    com_height: float | None = None
    torso_attitude: FloatArray | None = None


@dataclass
class TickRecord:
    """One tick's record (what the session stores and the benchmark reads); times in s, points in m."""

    time: float
    phase: str
    status: str
    build_time_s: float
    solve_time_s: float
    iterations: int | None
    toe: FloatArray
    toe_target: FloatArray
    com_model: FloatArray
    com_measured: FloatArray
    retraction_point: FloatArray
    g_hat: float
    fdelta_gap: float
    violation: float
    controller_time_s: float
