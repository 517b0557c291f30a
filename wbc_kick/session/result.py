"""The result record of a kick: the dictionary of ``wbc-kick kick --json`` (stable keys)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from wbc_kick.control.phase import TickRecord, stage_medians_us
from wbc_kick.geometry import direction_degrees
from wbc_kick.reach.kick_model import FEATURES, swing_features
from wbc_kick.session.metrics import ball_outcome
from wbc_kick.stats import percentiles

if TYPE_CHECKING:
    from wbc_kick.session.kick_session import KickSession


def kick_result(session: KickSession) -> dict[str, Any]:
    """The result dictionary of a session (stable keys; the README lists them)."""
    c = session.controller
    records = c.records
    outcome_ball = ball_outcome(np.asarray(session.trace_t) if session.trace_t else np.zeros(1),
                                np.asarray(session.trace_ball) if session.trace_ball else session.initial_ball[None],
                                np.asarray(session.trace_speed) if session.trace_speed else np.zeros(1),
                                session.direction_deg)
    reason: str | None
    if session.physics_warnings:  # the physics went wrong: nothing else in the record can be trusted
        outcome, reason = "error", "physics_warning"
    elif not session.acquired:
        outcome, reason = "aborted", "ball_lost"
    elif session.fell:
        outcome, reason = "fell", c.abort_reason
    elif c.abort_reason is not None:
        outcome, reason = "aborted", c.abort_reason
    elif outcome_ball.kicked:
        outcome, reason = "kicked", None
    else:  # it swung and the ball did not go: its own outcome, not a break-off
        outcome, reason = "missed", None
    tick_us = np.array([r.controller_time_s for r in records]) * 1e6 if records else np.zeros(1)
    retraction = [r for r in records if r.phase == "retraction"]
    last_ret = retraction[-1] if retraction else None
    gaps = np.array([r.fdelta_gap for r in retraction if math.isfinite(r.fdelta_gap)])
    wall = sum(r.controller_time_s for r in records)
    return {
        "outcome": outcome,
        "abort_reason": reason,
        "fell": session.fell,
        "physics_warnings": dict(session.physics_warnings),
        "foot": session.foot,
        "formulation": session.setup.formulation,
        "seed": session.setup.seed,
        "phases": c.phases,
        "g_hat": None if last_ret is None else _round(last_ret.g_hat),
        "retraction_point_m": None if last_ret is None else _vec(last_ret.retraction_point),
        "ball_initial_m": _vec(session.initial_ball),
        "direction_requested_deg": _round(session.direction_deg),
        "direction_actual_deg": _round(outcome_ball.direction_actual_deg),
        "direction_error_deg": _round(outcome_ball.direction_error_deg),
        "ball_distance_m": _round(outcome_ball.distance_m),
        "lateral_deviation_max_m": _round(outcome_ball.lateral_deviation_max_m),
        "rolled_2m": outcome_ball.rolled_horizon,
        "ball_speed_mps": _round(outcome_ball.speed_after_contact_mps),
        "foot_speed_at_contact_mps": _round(session.foot_speed_at_contact()),
        "turned_in_needed": c.turned_in_needed,
        **_retraction_distances(session),
        **_swing_result(session),
        "com_margin_min_m": _round(session.com_margin_min) if math.isfinite(session.com_margin_min) else None,
        "capture_point_margin_min_m": _round(session.capture_point_margin_min),
        "qp_failures": c.qp_failures,
        "qp_inaccurate": sum(r.status == "inaccurate" for r in records),
        "controller_error": c.error_message,
        "controller_tick_errors": c.tick_errors,
        "kinematics": c.kinematics.backend,
        "kinematics_note": c.kinematics.note,
        "tick_us": percentiles(tick_us, digits=1),
        "tick_stages_us_p50": _stage_cell(records),
        "realtime_factor": _round(session.realtime_factor, 2),
        "fdelta_gap_median": _round(float(np.median(gaps))) if gaps.size else None,
        "controller_time_s": _round(wall),
        "duration_s": _round(session.sim.time),
        "mismatch": session.setup.mismatch if isinstance(session.setup.mismatch, str) else "custom",
        "stabilizer": session.setup.config.stabilizer.enabled,
        "vision": session.setup.vision,
        "obstacle_clearance_m": None if session.obstacle is None else _round(session.obstacle_clearance),
        **_vision_result(session),
    }


def _retraction_distances(session: KickSession) -> dict[str, float | None]:
    """|p_f − toe| and |toe − p_r| when execution started, and |p_f − p_r| [m] (p_f: the point the
    grid holds the toe at contact, the p_h of f_δ); None before execution."""
    c = session.controller
    toe, plan = c.execution_start_toe, c.plan
    if toe is None or plan is None:
        return {"retraction_distance_m": None, "retraction_point_distance_m": None, "retraction_point_error_m": None}
    p_f, p_r = plan.geometry.foot_target, plan.retraction.point
    return {"retraction_distance_m": _round(float(np.linalg.norm(p_f - toe))),
            "retraction_point_distance_m": _round(float(np.linalg.norm(p_f - p_r))),
            "retraction_point_error_m": _round(float(np.linalg.norm(toe - p_r)))}


def _swing_result(session: KickSession) -> dict[str, Any]:
    """The kick model's part: which model aimed (None: none), the commanded direction θ_c, the
    predicted ball direction, precision σ̂ and |direction error| [deg], and the swing's features
    (what the model reads)."""
    c = session.controller
    model = session.kick_model
    record: dict[str, Any] = {"kick_model": None if model is None else model.identity,
                              "direction_commanded_deg": None, "direction_predicted_deg": None,
                              "precision_predicted_deg": None, "error_predicted_deg": None,
                              "swing_features": None}
    if c.execution_start_toe is None or c.plan is None:
        return record
    geometry = c.swing if c.swing is not None else c.plan.geometry
    features = swing_features(c.execution_start_toe, geometry, c.foot)
    record["direction_commanded_deg"] = _round(direction_degrees(geometry.hit_direction))
    record["swing_features"] = {name: _round(float(v)) for name, v in zip(FEATURES, features, strict=True)}
    if c.aim is not None:
        record["direction_predicted_deg"] = _round(c.aim.predicted_deg)
        record["precision_predicted_deg"] = _round(c.aim.precision_deg)
        record["error_predicted_deg"] = _round(c.aim.error_deg)
    return record


def _vision_result(session: KickSession) -> dict[str, Any]:
    if session.camera is None:
        return {}
    errors = np.asarray(session.estimate_errors)
    return {
        "ball_estimate_error_m": {"median": _round(float(np.median(errors))), "max": _round(float(errors.max()))}
        if errors.size else None,
        "frames_processed": session.camera.frames_processed,
        "detections_missed": session.camera.detections_missed,
        "vision_errors": session.camera.stats.errors,
        "vision_last_error": session.camera.last_error,
    }


def _round(value: float, digits: int = 6) -> float | None:
    return None if value is None or not math.isfinite(value) else round(float(value), digits)


def _vec(v: Any) -> list[float] | None:
    arr = np.asarray(v, dtype=float)
    return None if not np.all(np.isfinite(arr)) else [round(float(x), 6) for x in arr]


def _stage_cell(records: list[TickRecord]) -> dict[str, float] | None:
    """The median wall time [µs] of each stage of the controller tick, to 0.1 µs."""
    medians = stage_medians_us([r.stage_times_s for r in records])
    return None if medians is None else {stage: round(v, 1) for stage, v in medians.items()}
