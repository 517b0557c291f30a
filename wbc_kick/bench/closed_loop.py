"""Closed loop: the same fixed kicks run with each formulation, interleaved kick by kick."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wbc_kick.bench.setup import MAX_KICK_TICKS, KickScenario, rotated
from wbc_kick.reach.retraction import g_hat

# ------------------------------------------------------------------ closed loop


@dataclass(frozen=True)
class KickOutcome:
    """One closed-loop kick of one formulation."""

    scenario: str
    outcome: str
    abort_reason: str | None
    direction_error_deg: float | None
    lateral_deviation_m: float | None
    qp_failures: int
    fdelta_gap_end: float | None
    g_hat_end: float | None
    tick_us_p50: float | None
    error: str | None = None

    @property
    def kicked(self) -> bool:
        return self.outcome == "kicked"


def _finite_or_none(value: Any) -> float | None:
    return None if value is None or not math.isfinite(float(value)) else float(value)


def run_closed_loop_kick(scenario: KickScenario, formulation: str) -> KickOutcome:
    """One kick to its end (stopped early once the controller is done and the ball never moved)."""
    from wbc_kick.session.kick_session import KickSession

    try:
        session = KickSession(scenario.setup(formulation))
        controller = session.controller
        for _ in range(MAX_KICK_TICKS + 1000):
            ball_moved = bool(session.trace_speed) and max(session.trace_speed) > 0.05
            if session.finished or (not controller.active and not ball_moved):
                break
            session.step()
        result = session.result()
    except Exception as exc:  # a crashing kick is a failed kick in the table
        return KickOutcome(scenario.label, "error", None, None, None, 0, None, None, None,
                           f"{type(exc).__name__}: {exc}")
    retraction = [r for r in controller.records if r.phase == "retraction"]
    gap = alignment = None
    if retraction and controller.plan is not None:
        last = retraction[-1]
        geometry = controller.plan.geometry
        gap = _finite_or_none(last.fdelta_gap)
        alignment = _finite_or_none(g_hat(last.toe, geometry.foot_target, geometry.hit_direction))
    ticks = [r.controller_time_s for r in controller.records]
    return KickOutcome(
        scenario=scenario.label, outcome=str(result["outcome"]), abort_reason=result["abort_reason"],
        direction_error_deg=_finite_or_none(result["direction_error_deg"]),
        lateral_deviation_m=_finite_or_none(result["lateral_deviation_max_m"]),
        qp_failures=int(result["qp_failures"]), fdelta_gap_end=gap, g_hat_end=alignment,
        tick_us_p50=float(np.median(ticks)) * 1e6 if ticks else None)


def closed_loop(names: Sequence[str], scenarios: Sequence[KickScenario],
                advance: Callable[[int], object] = lambda n: None) -> dict[str, list[KickOutcome]]:
    """Every formulation on every kick, interleaved kick by kick."""
    outcomes: dict[str, list[KickOutcome]] = {name: [] for name in names}
    for k, scenario in enumerate(scenarios):
        for name in rotated(list(names), k):
            outcomes[name].append(run_closed_loop_kick(scenario, name))
            advance(1)
    return outcomes
