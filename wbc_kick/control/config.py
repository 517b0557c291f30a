"""Configuration of the kick controller: frozen dataclasses with defaults, validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from wbc_kick.errors import ConfigError
from wbc_kick.reach.retraction import DEFAULT_DELTA


def _check_positive(obj: object, names: tuple[str, ...], allow_zero: bool = False) -> None:
    for name in names:
        value = getattr(obj, name)
        ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
        if not ok:
            raise ConfigError(f"{type(obj).__name__}.{name} must be a finite number {'≥' if allow_zero else '>'} 0, "
                              f"got {value!r}")


#: Valid values of :attr:`KickConfig.kinematics`.
KINEMATICS_BACKENDS = ("compiled", "pinocchio")

@dataclass(frozen=True)
class TaskWeights:
    """Weights of the QP's cost terms (dimensionless multipliers of squared errors in m, rad)."""

    foot: float = 200.0  # kicking-foot (toe) position tracking, per m²
    # While retracting, the toe row's error is clipped to the retraction step (4 mm at 0.4 m/s): at
    # ``foot`` 200 it pulls with 2 · 200 · 0.004 = 1.6 per m, too weak against the sole's tilt, the
    # CoM and posture rows, and kicks across the body stopped a median 8.2 cm short of p_r (session
    # 19, benchmarks/retraction_reach.py). At 1000 (8 per m) the toe gets closer and their balls roll
    # farther (development seed 8: the across kicks 1.98 m → 3.09 m); ``KickConfig.across_lean``
    # keeps the longer swing's push from tipping the robot over.
    foot_retraction: float = 1000.0  # the toe's tracking while it retracts, per m² (200 before session 20)
    foot_execution: float = 2000.0  # the same during execution (the path must be followed fast)
    foot_tilt: float = 20.0  # sole parallel to the ground, per rad²
    # With the toe's old retraction weight (200: a pull of 1.6 per m) the sole tilted at most ~0.01 rad
    # against foot_tilt 20, and in kicks across the body the kicking ankle's roll sat at its limit 8 cm
    # short of p_r (benchmarks/retraction_reach.py). Lower (the variant --foot-retraction 200
    # --across-lean 0 --foot-tilt-retraction 0.5, with its own kick model) the sole rolls out instead;
    # a turned-in retraction, near the support foot, keeps foot_tilt.
    foot_tilt_retraction: float = 20.0  # the sole's tilt while retracting, per rad² (20: flat, as foot_tilt)
    foot_yaw: float = 1.0  # toe along the kick direction, per rad²
    torso: float = 5.0  # torso inclination (the stabiliser's target), per rad²
    com: float = 200.0  # CoM ground projection towards its phase target, per m²
    com_height: float = 50.0  # CoM height kept at its stand value, per m²
    retraction: float = 200.0  # f_δ ascent trust term (same scale as ``foot``)
    yaw_momentum: float = 20.0  # the tick's vertical angular momentum, per (kg·m²/s)² (see KickConfig.arm_abduction)
    posture_legs: float = 1e-4
    posture_wrapup: float = 0.05  # legs towards the stance, then the stand posture in wrap-up, per rad²
    posture_upper: float = 0.5  # arms and head towards the stance posture, per rad²
    posture_cell: float = 0.02  # legs towards the target cell's stage-1 joint solution, per rad²
    regularisation: float = 1e-4  # ‖Δu‖², per rad²
    # ‖Δu − Δu_last‖² while retracting, per rad² (Δu_last: the last tick's step): damps the QP's
    # two-tick zig-zag. Where the toe's clipped error points where the legs' free joints barely move
    # it (an ankle roll at its limit), the best step was one of up to max_step and the next tick's
    # its reverse: in 3 of the benchmark's 4 kicks the kicking leg's hip pitch, knee and ankle pitch
    # swung ±0.05–0.066 rad (±3.8°) every tick through the end of the retraction (up to 161
    # reversals a kick). At 0.03 none is left (tests/control/test_step_change.py). Not in the
    # execution: there it resisted the swing's acceleration, and 20 VI.C kicks rolled 2.14 m
    # (median) instead of 2.46 m (session 24).
    step_change: float = 0.03

    def __post_init__(self) -> None:
        _check_positive(self, tuple(f.name for f in fields(self)))


@dataclass(frozen=True)
class StabilizerConfig:
    """Body-inclination P-control (paper §V), gains after NaoTH's.

    The measured CoM (encoders + IMU attitude) is compared with the CoM target (over the
    support polygon); its angular offset φ seen from the sole [deg] beyond a dead band drives the
    torso inclination: θ = clamp(k ⊙ (φ − dead band), ±limit); and a PD on the offset e [m]
    moves the QP's CoM target: Δc = clamp(−k_com (e − dead band) − k_d ė + Δc_cop, ±com_limit), where
    Δc_cop = −k_cop ∫ (CoP − target) dt integrates the support sole's FSR centre of pressure
    (standing still it is the real CoM's ground point, which sees the mass errors the encoders cannot).
    """

    enabled: bool = True
    gains: tuple[float, float] = (-0.3, -0.2)  # pitch from x offset, roll from y offset [deg/deg]
    thresholds_deg: tuple[float, float] = (2.0, 3.0)
    limit_deg: float = 30.0
    com_gain: float = 0.5  # CoM-target correction per m of offset beyond the dead band [m/m]
    com_damping: float = 0.05  # CoM-target correction per m/s of offset rate [s]
    com_dead_band: float = 0.005  # [m]
    com_limit: float = 0.03  # [m]
    cop_gain: float = 1.0  # CoP-error integral gain [1/s]

    def __post_init__(self) -> None:
        _check_positive(self, ("limit_deg", "com_limit"))
        _check_positive(self, ("com_gain", "com_damping", "com_dead_band", "cop_gain"), allow_zero=True)
        if any(t < 0 or not math.isfinite(t) for t in self.thresholds_deg):
            raise ConfigError(f"stabiliser thresholds must be ≥ 0 deg, got {self.thresholds_deg}")
        if not all(math.isfinite(g) for g in self.gains):
            raise ConfigError(f"stabiliser gains must be finite, got {self.gains}")


@dataclass(frozen=True)
class KickConfig:
    """The kick controller's settings.

    Attributes:
        delta: δ of f_δ (paper: 1 − 1e-3).
        g_hat_min: break off when ĝ(p_r) is below this (the kick would miss its direction).
        precision_max_deg: with a kick model, break off (``low_precision``) when the swing about to
            start has a predicted |direction error| above this [deg]
            (:attr:`~wbc_kick.reach.aim.AimedKick.error_deg`: the predicted miss and σ̂); inf
            (default): never. The break-off comes before the ball is touched, so its effect on a
            kick set can be read off the set's rows (benchmarks/precision_breakoff.py).
        com_margin: the CoM rows keep the CoM this far inside the support polygon [m].
        capture_point_margin: the QP's capture-point rows keep ξ = c + ċ/ω this far inside the
            support polygon [m] (dynamic balance, :func:`~wbc_kick.control.limits.capture_point_constraint`).
        com_margin_lost: break off when the measured CoM is this far outside the polygon [m].
        lift_height: kicking sole lift in preparation [m].
        clearance: lowest kicking-sole height above the floor in single support [m].
        shift_time, lift_time, hold_time: preparation timing [s] (NaoTH: 500 ms hold).
        retraction_speed: foot speed towards p_r [m/s].
        retraction_min_time, retraction_max_time: [s].
        execution_speed: foot target speed along the path at power 1 [m/s] (NaoTH: ≈ 1.8 on the
            real robot). 2.0 is the strongest we measured within the direction bar: the commanded
            joints then run at their velocity limits and the simulated servos at their torque
            limits (real toe 2.1 m/s at contact, ball 2.3 m/s); 2.5–3.0 add < 0.2 m/s of ball speed
            and 3–6° of direction error (the toe does not get faster, benchmarks/power_sweep.py).
        execution_acceleration: the toe target's speed ramps up at this rate [m/s²] (execution and
            the return in wrap-up).
        power: 0..1, scales the execution speed (within the joint velocity limits).
        toe_lift: the toe centre meets the ball this far above its centre [m] (below the toe's
            half height, 15 mm, the ball still meets the toe's vertical side); the sole then
            clears the floor by r_b − 15 mm + toe_lift.
        arm_abduction: how much further out than the stand posture both shoulders roll during
            the kick [rad] (the stance's posture reference; done, they come back in). Hanging as
            they stand (0), the hands are hit by the swinging thigh before the ball in 171 of the 197
            kicked kicks of the nominal set (session 8); those leave 2.9° off against 1.7° for the
            other 26. 0.3 rad keeps them clear. Alone it lets the support foot turn in cross-body
            swings of a ball far in front of the kicking foot (they miss or fall); the default
            ``weights.yaw_momentum`` 20 (2 before) holds it. The committed kick model is trained
            with these defaults; hands hanging is the variant ``arm_abduction=0`` with
            ``yaw_momentum=2``, ``max_foot_yaw_in=0.1``, ``far_reach_yaw=0``, ``turned_in_swing=False`` and
            benchmarks/results/kick_model_hands_hanging.json.
        max_foot_yaw: largest toe-yaw target [rad]. The toe is round, so the kick's direction
            comes from where it meets the ball (eq 2), not from the foot's yaw; a yawed foot swings
            its heel (or toe) into the support leg, outside the space the grid was verified for.
            A p_f in a cell stage 1 reached only turned in takes that cell's yaw instead
            (:mod:`~wbc_kick.control.foot_yaw`, with ``turned_in_cells``).
        max_foot_yaw_in: the same limit for a toe turned towards the support foot (kicks across
            the body) [rad], while p_f lies within ``max_foot_yaw_in_lateral`` [m] of the support
            sole's x axis (farther out, ``max_foot_yaw``); there the heel swings away from the
            support foot, where a straighter foot sweeps its inner side over the support foot's toe.
            The fallen kicks of the nominal sets were balls in front of the support foot kicked
            31–43° across with the sole at 0.1 rad: 1 of seed 0's 200, 7 of seed 1's 300, 6 of a third
            draw's 300 (seed 2). 0.4 rad everywhere kicked seed 1's seven but tipped over three
            balls outside the kicking foot kicked across (seed 0, session 10); 0.4 rad within 0.09 m
            kicked seeds 0 and 1's eight (rerun alone) and then, on seed 2 drawn afresh, all 300
            with none fallen (median error 2.71° → 2.62°, p90 8.7° → 8.3°; session 11).
        far_reach_yaw: a kick across the body whose p_f lies more than ``far_reach_lateral`` [m]
            from the support sole's x axis (a ball outside the kicking foot) turns the toe OUT by
            this much [rad; 0: off]: the foot then reaches about 5 cm farther out, where a straight
            foot stalled, the knee straight and the ankle roll at its limit, and swept sideways into
            the ball (:mod:`~wbc_kick.control.foot_yaw`). Chosen on a development draw of 200 kicks
            (``nominal_set.py --seed 7``, disjoint from the evaluation draws): 0.5 rad beyond 0.15 m
            took its direction error from 2.88° / 9.57° (median / p90) to 2.89° / 7.53°, its largest
            from 32° to 13.5°, with the committed kick model unchanged and no fall (0.3 rad: 3.09° / 8.06°;
            0.5 rad beyond 0.13 m: 3.50° / 8.97°, beyond 0.17 m: 2.69° / 7.53° but a largest error of 23.7°).
        aim_in_planning: with a kick model, plan the retraction for the hit line the model says
            reaches the request (:mod:`~wbc_kick.control.aimed_planning`), not for the request's own
            line; the aim at the execution's start then corrects from a toe already on that line.
            On by default since session 15: on the development draw ``nominal_set.py --seed 7`` (the
            kick model of session 14) it took the direction error from 2.12° / 6.36° (median / p90)
            to 1.74° / 6.16°, and with the aim's wider limits (:data:`~wbc_kick.reach.aim.MAX_EXTRA_OFFSET`,
            :data:`~wbc_kick.reach.aim.MIN_SUPPORT_CLEARANCE`) to 1.41° / 4.85°, none fallen. In session
            11 (its model, the sole not yet turned out far out) it had cut seed 2's median from 2.62° to
            2.25° but raised its p90 from 8.3° to 10.3°.
        turned_in_cells: plan in the grids' turned-in cells too (in front of the support foot's
            toe, reached only with the sole turned in; off by default), for every request, and
            choose the foot with them (the variant rows benchmarks/results/*_turned_in.*).
        turned_in_swing: without ``turned_in_cells``, a request reachable without the turned-in
            cells plans without needing them (``turned_in_fallback`` kicks the others), but its
            retraction and swing may pass them: a
            ball in front of the kicking foot kicked outward needs its toe to come from the inside,
            past the support foot's toe, where only a turned-in foot clears it. On the development
            draw (``nominal_set.py --seed 7``, the kick model of the time) the direction error went
            from 2.08° / 6.89° (median / p90) to 1.96° / 6.36°, none fell; the requests reachable only
            through those cells, which ``turned_in_cells`` kicks too, left 7.6° off at the median and 2
            of their 29 fell. Only a swing whose sole turns in (:func:`~wbc_kick.control.foot_yaw.turns_in`)
            passes them (session 18): an outward kick's sole, 0.1 rad out, put its heel on the support
            foot's toe there, and the three nominal falls of session 17 were such kicks.
        turned_in_fallback: with ``turned_in_swing`` and without ``turned_in_cells``, a request
            that no foot reaches without the turned-in cells (``foot="auto"``; with a fixed foot: that
            foot) is kicked in them, as ``turned_in_cells`` would (slower across the body, its
            follow-through cut, see ``turned_in_power``), instead of breaking off ``unreachable``; every
            request reachable without them plans, and kicks, exactly as without this option. The
            result says which kicks needed them (``turned_in_needed``).
        turned_in_power: with ``turned_in_cells`` (or in a ``turned_in_fallback`` kick), a swing across the body
            to a p_f in a turned-in cell (:func:`~wbc_kick.control.execution.execution_route`) runs at this
            share of the execution speed (on top of ``power``; 1: full speed). The turned-in sole passes within
            millimetres of the support foot's toe (stage 2 verified those cells standing, with no margin), and
            the real foot, 2–4 cm behind and 8 mm below its command at full speed, hits that toe: the hit
            knocked the support foot off the floor (230–250 N, 70 ms before the ball), or the foot, jammed
            against the support foot, pushed the support sole over its outer edge. 4 of the nominal set's 200
            kicks fell so (seed 0), 3 of the 73 turned-in kicks of a development draw (seed 9), 2 of 64 of
            another (seed 10). 0.7 with ``turned_in_follow_through``: none fell (one of the four, 4 of seed 9's
            and 2 of seed 10's were missed instead, the foot stopped by the support foot); the development draw
            ``nominal_set.py --seed 8`` kicked 99 of 100 (100 at full speed), 1.64° / 9.13° off (median / p90;
            1.59° / 9.27°), and the map still kicks 116 of 126. 0.8 still fell; 0.5 missed more.
        turned_in_follow_through: with ``turned_in_cells`` (or in a ``turned_in_fallback`` kick), such a
            swing cuts its follow-through back until its end is near a turned-in cell, as with an
            obstacle: past p_f, v_h runs in front of the support foot's toe into cells a straight foot
            reaches but this turned-in one does not, and the full follow-through pushed the foot onto
            the support foot (leg-on-leg impulses of 10–50 N·s after contact, the support sole rolling
            10° before it fell).
        approach_distance: the execution route reaches p_f along v_h over up to this distance [m]
            (from a reachable point behind p_f), wherever the retraction ended.
        follow_through: how far past p_f the foot pushes along v_h [m].
        across_lean: during the execution of a kick across the body, the CoM target moves this far
            towards the kicking foot [m] at 45° across, in proportion to the across component of v_h
            (0 straight or outward). The swing towards the support side pushes the body over the support
            sole's outer edge as the leg is stopped; leaning against it first, the longer run-up of
            ``TaskWeights.foot_retraction`` 1000 kicked development seed 7 without a fall (6 of 200
            fell without the lean). 0: none (the default before session 20).
        execution_dwell: time the target stays at the end of the path before wrap-up [s].
        execution_timeout: [s].
        wrapup_speed: [m/s].
        wrapup_settle_time: the foot holds still this long when wrap-up begins [s].
        retraction_mode: "climb" (default: the paper's per-cycle local optimisation as a
            hill-climb of f_δ over the grid cells around the toe, :func:`~wbc_kick.reach.retraction.climb_step`;
            it ends on p_r), "ascent" (f_δ gradient ascent inside the QP; with f_δ's distance in
            metres its gradient behind the target is 10⁻³ and the ascent stalls about 1 cm behind
            the start) or "argmax" (track the grid argmax p_r).
        ascent_tolerance: when the climb or ascent stalls with ĝ(toe) more than this below ĝ(p_r), the
            retraction tracks the argmax for the rest of the phase.
        hold_retraction: stay in retraction (experiments VI.A/B).
        servo_feedforward: lead the servo targets by the servos' static sag in single support
            (:mod:`wbc_kick.control.feedforward`). On by default since the full retraction: the swing from
            p_r otherwise runs the real toe 6 mm beside the planned line (default kick at 2 m/s:
            direction error 7.6° without, −1.0° with it).
        max_qp_failures: consecutive failed solves before breaking off.
        replan_distance: the tick keeps its kick plan while the ball estimate stays this close to the
            position it was planned for [m] (:mod:`~wbc_kick.control.plan_memo`); 0: replan every tick.
        cell_posture: in retraction, the legs' posture reference is the stage-1 joint solution of
            the grid cell ahead of the toe (weight ``weights.posture_cell``), and the foot's yaw, the
            CoM height and the torso attitude that solution's (:mod:`wbc_kick.control.cell_posture`),
            so the QP reaches cells with the posture the IK found. The stage-2 generator verifies
            the grid with it on. Off for kicks: on the accuracy map the strong kick fell 5 times with
            it (27 with it also in the wrap-up) and 0 times without it (99 of 126 kicked either way
            within 7; ``wbc-kick experiment map``, session 4).
        planar: the paper's 2-D case (foot height = ball radius).
        kinematics: where the tick's kinematics come from (:mod:`~wbc_kick.control.kinematics_backend`):
            "compiled" (the Pinocchio model's tree compiled to C, and with it the tick QP's build,
            :mod:`~wbc_kick.control.compiled_build`: the same numbers; Pinocchio and numpy where no C
            compiler runs) or "pinocchio" (Pinocchio and numpy).
    """

    delta: float = DEFAULT_DELTA
    g_hat_min: float = 0.9
    precision_max_deg: float = math.inf
    com_margin: float = 0.015
    capture_point_margin: float = 0.005
    com_margin_lost: float = 0.005
    lift_height: float = 0.04
    clearance: float = 0.006
    shift_time: float = 0.8
    lift_time: float = 0.4
    hold_time: float = 0.5
    retraction_speed: float = 0.4
    retraction_min_time: float = 0.4
    retraction_max_time: float = 2.5
    execution_speed: float = 2.0
    execution_acceleration: float = 25.0
    power: float = 1.0
    toe_lift: float = 0.005
    arm_abduction: float = 0.3
    max_foot_yaw: float = 0.1
    max_foot_yaw_in: float = 0.4
    max_foot_yaw_in_lateral: float = 0.09
    far_reach_yaw: float = 0.5
    far_reach_lateral: float = 0.15
    aim_in_planning: bool = True
    turned_in_cells: bool = False
    turned_in_swing: bool = True
    turned_in_fallback: bool = True
    turned_in_power: float = 0.7
    turned_in_follow_through: bool = True
    approach_distance: float = 0.05
    follow_through: float = 0.06
    across_lean: float = 0.02
    execution_dwell: float = 0.1
    execution_timeout: float = 0.6
    wrapup_speed: float = 0.25
    wrapup_settle_time: float = 0.3
    retraction_mode: str = "climb"
    ascent_tolerance: float = 0.01
    hold_retraction: bool = False
    servo_feedforward: bool = True
    max_qp_failures: int = 5
    replan_distance: float = 0.001
    cell_posture: bool = False
    planar: bool = True
    kinematics: str = "compiled"
    weights: TaskWeights = field(default_factory=TaskWeights)
    stabilizer: StabilizerConfig = field(default_factory=StabilizerConfig)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.delta) and 0.0 <= self.delta <= 1.0):
            raise ConfigError(f"delta must be within [0, 1], got {self.delta!r}")
        if not (math.isfinite(self.g_hat_min) and 0.0 <= self.g_hat_min <= 1.0):
            raise ConfigError(f"g_hat_min must be within [0, 1], got {self.g_hat_min!r}")
        if math.isnan(self.precision_max_deg) or self.precision_max_deg <= 0.0:
            raise ConfigError(f"precision_max_deg must be > 0 deg (inf: never break off), "
                              f"got {self.precision_max_deg!r}")
        for name in ("power", "turned_in_power"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 < value <= 1.0):
                raise ConfigError(f"{name} must be within (0, 1], got {value!r}")
        if self.retraction_mode not in ("climb", "ascent", "argmax"):
            raise ConfigError(f"retraction_mode must be 'climb', 'ascent' or 'argmax', got {self.retraction_mode!r}")
        if self.kinematics not in KINEMATICS_BACKENDS:
            raise ConfigError(f"kinematics must be one of {', '.join(KINEMATICS_BACKENDS)}, got {self.kinematics!r}")
        if not (math.isfinite(self.toe_lift) and 0.0 <= self.toe_lift < 0.015):
            raise ConfigError(f"toe_lift must be within [0, 0.015) m (the toe's half height), got {self.toe_lift!r}")
        for name in ("arm_abduction", "far_reach_yaw"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 0.8):
                raise ConfigError(f"{name} must be within [0, 0.8] rad, got {value!r}")
        if self.max_qp_failures < 1:
            raise ConfigError(f"max_qp_failures must be ≥ 1, got {self.max_qp_failures}")
        _check_positive(self, ("com_margin", "lift_height", "shift_time", "lift_time", "retraction_speed",
                               "retraction_max_time", "execution_speed", "execution_acceleration", "execution_timeout",
                               "wrapup_speed"))
        _check_positive(self, ("max_foot_yaw", "max_foot_yaw_in", "capture_point_margin", "approach_distance",
                               "com_margin_lost", "clearance", "hold_time", "retraction_min_time", "follow_through",
                               "execution_dwell", "wrapup_settle_time", "replan_distance", "far_reach_lateral",
                               "across_lean"),
                       allow_zero=True)

    @property
    def plans_in_turned_in_cells(self) -> bool:
        """Whether a kick may plan its p_f in the turned-in cells: always (``turned_in_cells``), or
        where the request needs them (``turned_in_fallback``, with ``turned_in_swing``)."""
        return self.turned_in_cells or (self.turned_in_swing and self.turned_in_fallback)

    def variant(self) -> dict[str, Any]:
        """The settings the command line's kick variants set (``--turned-in``, ``--arm-abduction``,
        ``--yaw-momentum``, ``--foot-tilt-retraction``, ``--foot-retraction``, ``--across-lean``,
        ``--max-foot-yaw-in``, ``--max-foot-yaw-in-lateral``, ``--far-reach-yaw``, ``--no-aim-in-planning``),
        as result files record them."""
        return {"turned_in_cells": self.turned_in_cells, "turned_in_swing": self.turned_in_swing,
                "turned_in_fallback": self.turned_in_fallback,
                "arm_abduction_rad": self.arm_abduction,
                "yaw_momentum_weight": self.weights.yaw_momentum,
                "foot_tilt_retraction_weight": self.weights.foot_tilt_retraction,
                "foot_retraction_weight": self.weights.foot_retraction, "across_lean_m": self.across_lean,
                "max_foot_yaw_in_rad": self.max_foot_yaw_in,
                "max_foot_yaw_in_lateral_m": self.max_foot_yaw_in_lateral, "far_reach_yaw_rad": self.far_reach_yaw,
                "aim_in_planning": self.aim_in_planning, "turned_in_power": self.turned_in_power,
                "turned_in_follow_through": self.turned_in_follow_through}
