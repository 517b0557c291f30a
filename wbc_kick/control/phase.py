"""The kick's phases, what a phase asks of one tick's QP, and the record each tick leaves."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.model.support import SupportPolygon
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.retraction import f_delta_at

if TYPE_CHECKING:
    from wbc_kick.control.formulation import TickSolution
    from wbc_kick.control.tick import TickKinematics
    from wbc_kick.reach.planner import KickPlan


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
        foot_tilt: the sole-tilt weight of this tick (0: the configured ``TaskWeights.foot_tilt``).
        toe_step: the per-tick clip of the toe move [m].
        ascent_gradient: ∇f_δ at the toe when the retraction ascends f_δ, else None.
        ascent_step: the ascent's step per tick [m].
        grid: the reachable grid the toe must stay in, or None.
        toe_height_min: lowest toe height [m] (−1: none).
        posture_legs: the legs' posture weight of this tick [1/rad²] (0: the configured default).
        posture_reference: the posture [rad] (25) this tick pulls towards (None: the one-leg stance).
        com_height: the CoM height to keep [m] (None: the stand's).
        torso_attitude: the torso attitude (3×3) the stabiliser's inclination applies on (None: upright).
        step_change: the weight of ‖Δu − Δu_last‖² this tick [1/rad²] (0: none; the retraction's is
            ``TaskWeights.step_change``).
    """

    toe: FloatArray
    com_xy: FloatArray
    polygon: SupportPolygon
    foot_yaw: float = 0.0
    foot_weight: float = 0.0
    foot_tilt: float = 0.0
    toe_step: float = 0.01
    ascent_gradient: FloatArray | None = None
    ascent_step: float = 0.0
    grid: ReachableGrid | None = None
    toe_height_min: float = -1.0
    posture_legs: float = 0.0
    posture_reference: FloatArray | None = None
    com_height: float | None = None
    torso_attitude: FloatArray | None = None
    step_change: float = 0.0


#: The stages of a controller tick, in order, timed in every :class:`TickRecord` (``stage_times_s``):
#: the measured CoM from the encoders and IMU; the tick's kinematics; the phase's targets (planning,
#: the retraction's climb, the routes); the stabiliser and the balance check; the QP's build; the
#: formulation's solve; the servo command (feed-forward). The record itself is not timed.
TICK_STAGES = ("sensing", "kinematics", "targets", "stabiliser", "build", "solve", "command")


def stage_medians_us(stage_times: Sequence[tuple[float, ...]]) -> dict[str, float] | None:
    """Stage name → median [µs] over the ticks that timed every stage of :data:`TICK_STAGES`
    (``TickRecord.stage_times_s``); None without such ticks."""
    timed = np.array([t for t in stage_times if len(t) == len(TICK_STAGES)])
    if not len(timed):
        return None
    return {stage: float(v) * 1e6 for stage, v in zip(TICK_STAGES, np.median(timed, axis=0), strict=True)}


@dataclass
class TickRecord:
    """One tick's record (what the session stores and the benchmark reads); times in s, points in m.

    ``stage_times_s``: the wall time of each of :data:`TICK_STAGES` [s]; they add up to
    ``controller_time_s``."""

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
    stage_times_s: tuple[float, ...] = ()


def tick_record(t: float, phase: Phase, tk: TickKinematics, targets: Targets, com_measured: FloatArray,
                solution: TickSolution, plan: KickPlan | None, delta: float, marks: list[float]) -> TickRecord:
    """The record of the tick at ``t`` [s]; ``marks``: the clock at the start of each of
    :data:`TICK_STAGES` (the last one, the command, ends now). The f_δ gap is f_δ(p_r) − f_δ(toe)
    in the retraction (NaN elsewhere)."""
    now = time.perf_counter()
    gap = math.nan
    if plan is not None and phase is Phase.RETRACTION:
        geometry = plan.geometry
        gap = plan.retraction.f_delta - f_delta_at(tk.toe, geometry.foot_target, geometry.hit_direction, delta)
    return TickRecord(
        time=t, phase=phase.value, status=solution.status, build_time_s=solution.build_time_s,
        solve_time_s=solution.solve_time_s, iterations=solution.iterations, toe=tk.toe, toe_target=targets.toe,
        com_model=tk.com, com_measured=com_measured,
        retraction_point=plan.retraction.point if plan is not None else np.full(3, np.nan),
        g_hat=plan.retraction.g_hat if plan is not None else math.nan, fdelta_gap=gap,
        violation=solution.constraint_violation, controller_time_s=now - marks[0],
        stage_times_s=tuple([b - a for a, b in zip(marks, [*marks[1:], now], strict=True)]))
