"""Formulation benchmark: every registered formulation on the same ticks and the same kicks.

Two measurements, both interleaved in one process so that machine load hits every formulation
alike (the order of the formulations rotates from one tick / kick to the next):

* **replay**: the tick problems of a few closed-loop kicks are recorded once with ``osqp``
  (a window of ticks per kick covering the end of preparation, retraction, execution and the
  start of wrap-up), then each formulation solves the same problems in the same order (reset
  between kicks, so warm starts are as in the loop). Per formulation: wall time of ``solve``
  (tick), its build and solve parts, iterations, toe tracking, the f_δ gap, constraint
  violations and failures.
* **closed loop**: the same fixed kicks (:data:`SCENARIO_SETS`) run with each formulation:
  success rate, direction error, lateral deviation, and at the end of retraction the gap
  f_δ(p_r) − f_δ(toe) against the grid argmax p_r and ĝ(toe).

Scaling: the argmax time vs the grid resolution (the committed grid resampled to 20/10/5 mm),
the replay tick time vs the number of constraints active at the recorded solution, and (when
the ``casadi`` formulation is available) its tick time vs its IPOPT iteration cap.

Unavailable formulations are reported with the reason (and how to install them); a failing
tick is counted, never raised.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from wbc_kick.bench.closed_loop import KickOutcome, closed_loop
from wbc_kick.bench.native import (
    PLACO_NATIVE,
    PlacoNative,
    record_inputs,
    whole_tick,
    whole_tick_rows,
    whole_tick_variant,
)
from wbc_kick.bench.replay import TickStats, median_iterations, record_kick, replay
from wbc_kick.bench.scaling import active_constraint_scaling, argmax_scaling, casadi_scaling
from wbc_kick.bench.setup import (
    CASADI_ITERATION_CAPS,
    GRID_RESOLUTIONS_MM,
    RECORDING_FORMULATION,
    BenchConfig,
    create_formulations,
    machine_info,
)
from wbc_kick.control.formulation import USABLE
from wbc_kick.stats import finite_max, finite_median, percentiles_us

# ------------------------------------------------------------------ summary


def summary_row(name: str, stats: TickStats | None, kicks: Sequence[KickOutcome], reason: str | None) -> dict[str, Any]:
    """The report row of one formulation (None where nothing was measured)."""
    row: dict[str, Any] = {"formulation": name, "available": reason is None, "reason": reason}
    tick = percentiles_us(stats.tick_s if stats else [])
    build = percentiles_us(stats.build_s if stats else [])
    solve = percentiles_us(stats.solve_s if stats else [])
    statuses = Counter(stats.statuses) if stats else Counter()
    kicked = [k for k in kicks if k.kicked]
    directions = [abs(k.direction_error_deg) for k in kicked if k.direction_error_deg is not None]
    lateral = [k.lateral_deviation_m for k in kicked if k.lateral_deviation_m is not None]
    gaps_end = [k.fdelta_gap_end for k in kicks if k.fdelta_gap_end is not None]
    g_end = [k.g_hat_end for k in kicks if k.g_hat_end is not None]
    replay_gap = finite_median(stats.fdelta_gap) if stats else None
    row.update({
        "ticks": len(stats.tick_s) if stats else 0,
        "tick_us_p50": tick["p50"], "tick_us_p90": tick["p90"], "tick_us_p99": tick["p99"], "tick_us_max": tick["max"],
        "build_us_p50": build["p50"], "build_us_p99": build["p99"],
        "solve_us_p50": solve["p50"], "solve_us_p99": solve["p99"],
        "iterations_p50": median_iterations(stats.iterations) if stats else None,
        "iterations_p50_by_phase": stats.iterations_by_phase() if stats else {},
        "foot_error_m_median": finite_median(stats.foot_error_m) if stats else None,
        "fdelta_gap": replay_gap,
        "fdelta_gap_closed_loop": finite_median(gaps_end) if gaps_end else None,
        "g_hat_reached": finite_median(g_end) if g_end else (finite_median(stats.g_hat) if stats else None),
        "com_violation_max_m": finite_max(stats.com_violation_m) if stats else None,
        "joint_limit_violation_max_rad": finite_max(stats.joint_violation_rad) if stats else None,
        "velocity_limit_violation_max_rad": finite_max(stats.velocity_violation_rad) if stats else None,
        "inaccurate": statuses.get("inaccurate", 0) if stats else None,
        "failures": sum(n for s, n in statuses.items() if s not in USABLE) if stats else None,
        "failure_statuses": {s: n for s, n in statuses.items() if s not in USABLE},
        "failure_messages": sorted(set(stats.messages))[:5] if stats else [],
        "kicks": len(kicks),
        "kick_success_rate": len(kicked) / len(kicks) if kicks else None,
        "direction_error_deg_median": float(np.median(directions)) if directions else None,
        "lateral_deviation_m_median": float(np.median(lateral)) if lateral else None,
        "closed_loop_qp_failures": sum(k.qp_failures for k in kicks) if kicks else None,
        "closed_loop_tick_us_p50": finite_median([k.tick_us_p50 for k in kicks if k.tick_us_p50 is not None]),
        "kick_outcomes": [asdict(k) for k in kicks],
    })
    return row


@dataclass(frozen=True)
class BenchReport:
    """Everything a run measured (JSON-ready via :meth:`to_dict`)."""

    machine: dict[str, Any]
    config: dict[str, Any]
    rows: list[dict[str, Any]]
    scaling: dict[str, Any]
    tick_samples_us: dict[str, list[float]]
    wall_time_s: float
    #: One row per formulation: its whole controller tick on replayed closed-loop kicks.
    whole_tick: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"machine": self.machine, "config": self.config, "wall_time_s": self.wall_time_s,
                "rows": self.rows, "whole_tick": self.whole_tick, "scaling": self.scaling}

    def row(self, name: str) -> dict[str, Any] | None:
        return next((r for r in self.rows if r["formulation"] == name), None)


def run_benchmark(config: BenchConfig) -> BenchReport:
    """Record, replay, run the closed loop and the scalings (see the module doc)."""
    from tqdm import tqdm

    started = time.perf_counter()
    instances, unavailable = create_formulations(config.names)
    formulation_names = list(instances)
    try:  # the peer: placo used natively, on the same recorded ticks
        instances[PLACO_NATIVE] = PlacoNative()  # type: ignore[assignment]
    except ImportError as exc:
        unavailable[PLACO_NATIVE] = f"placo is not installed: {exc}"
    scenarios = config.kick_scenarios
    closed_names = [n for n in instances if n != PLACO_NATIVE] if config.kicks > 0 else []
    caps = CASADI_ITERATION_CAPS if config.scaling and "casadi" in instances else ()
    total = len(scenarios) + len(scenarios) * config.ticks * len(instances) + len(scenarios) * len(closed_names) + \
        (len(GRID_RESOLUTIONS_MM) if config.scaling else 0) + len(caps)
    with tqdm(total=total, desc="bench", unit="solve", disable=not config.progress, leave=False) as bar:
        bar.set_postfix_str("recording")
        recorded = []
        for scenario in scenarios:
            recorded.append(record_kick(scenario, config.ticks))
            bar.update(1)
        bar.total = bar.total - len(scenarios) * config.ticks * len(instances) + \
            sum(len(kick) for kick in recorded) * len(instances)
        bar.set_postfix_str("replay")
        stats = replay(instances, recorded, bar.update)
        bar.set_postfix_str("closed loop")
        outcomes = closed_loop(closed_names, scenarios[: config.kicks], bar.update)
        bar.set_postfix_str("whole tick")
        inputs = [record_inputs(scenario, RECORDING_FORMULATION) for scenario in scenarios]
        whole_names = [*formulation_names, *([whole_tick_variant("osqp")] if "osqp" in formulation_names else [])]
        bar.total = bar.total + sum(len(k.inputs) for k in inputs) * len(whole_names)  # one pass per row
        whole, whole_peer, whole_stages = whole_tick(whole_names, inputs, bar.update, instances.get(PLACO_NATIVE))
        scaling: dict[str, Any] = {"tick_vs_active_constraints": active_constraint_scaling(stats)}
        if config.scaling:
            bar.set_postfix_str("argmax scaling")
            scaling["argmax_vs_resolution"] = argmax_scaling(config.argmax_queries)
            bar.update(len(GRID_RESOLUTIONS_MM))
            bar.set_postfix_str("casadi scaling")
            scaling["casadi_vs_iteration_cap"] = casadi_scaling(recorded, caps, bar.update) if caps else \
                f"casadi scaling skipped: {unavailable.get('casadi', 'casadi not selected')}"
    names = [*config.names, PLACO_NATIVE]
    rows = [summary_row(name, stats.get(name), outcomes.get(name, []), unavailable.get(name)) for name in names]
    whole_rows = whole_tick_rows(whole, whole_peer, whole_stages)
    config_dict = {**asdict(config), "formulations": list(config.names), "recording_formulation": RECORDING_FORMULATION,
                   "recorded_ticks": [len(kick) for kick in recorded],
                   "recorded_phases": dict(Counter(t.phase for kick in recorded for t in kick)),
                   "kick_scenarios": [s.label for s in scenarios[: config.kicks]]}
    samples = {name: [t * 1e6 for t in s.tick_s] for name, s in stats.items()}
    return BenchReport(machine_info(), config_dict, rows, scaling, samples, time.perf_counter() - started,
                       whole_rows)
