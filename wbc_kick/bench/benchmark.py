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

import datetime
import importlib.metadata
import math
import os
import platform
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import formulations
from wbc_kick.arrays import FloatArray
from wbc_kick.control.formulation import Formulation, TickSolution
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.tasks import INF, TickContext
from wbc_kick.errors import ConfigError, UnknownNameError, WbcKickError
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.retraction import DEFAULT_DELTA, f_delta, g_hat, retraction_point
from wbc_kick.stats import percentiles

#: Formulation that records the replayed ticks (and whose solution defines the active rows).
RECORDING_FORMULATION = "osqp"
#: A row counts as active at the recorded solution within this of a finite bound [rad or m].
ACTIVE_TOLERANCE = 1e-5
#: Replay window: ticks kept after the last execution tick of a kick.
WRAP_UP_TICKS = 10
#: Most ticks of one closed-loop kick (the session's own limit is 16 s of simulation).
MAX_KICK_TICKS = 1600
#: Grid resolutions of the argmax scaling [mm].
GRID_RESOLUTIONS_MM = (20.0, 10.0, 5.0)
#: IPOPT iteration caps of the casadi scaling.
CASADI_ITERATION_CAPS = (3, 5, 10, 20, 40)
#: Packages whose versions go into the report header (distribution names).
PACKAGES = ("numpy", "scipy", "pin", "mujoco", "osqp", "qpsolvers", "proxsuite", "daqp", "quadprog", "clarabel",
            "casadi", "placo", "matplotlib", "wbc-kick")


# ------------------------------------------------------------------ set-up


@dataclass(frozen=True)
class KickScenario:
    """One kick of a scenario set: ball x, y [m] in Σ_sup, direction [deg], kicking foot."""

    ball_xy: tuple[float, float]
    direction_deg: float
    foot: str = "left"

    def setup(self, formulation: str) -> Any:
        """The :class:`~wbc_kick.session.kick_session.KickSetup` of this kick with ``formulation``."""
        from wbc_kick.session.kick_session import KickSetup

        return KickSetup(ball_xy=self.ball_xy, direction_deg=self.direction_deg, foot=self.foot,
                         formulation=formulation)

    @property
    def label(self) -> str:
        return f"{self.foot} ({self.ball_xy[0]:.2f}, {self.ball_xy[1]:.2f}) {self.direction_deg:+.0f}°"


#: Named fixed sets of kicks over balls and directions (a run takes the first ``kicks``).
SCENARIO_SETS: dict[str, tuple[KickScenario, ...]] = {
    "standard": (
        KickScenario((0.16, 0.10), 0.0), KickScenario((0.16, 0.10), -30.0), KickScenario((0.15, 0.12), -15.0),
        KickScenario((0.16, 0.10), 20.0), KickScenario((0.18, 0.09), 10.0), KickScenario((0.14, 0.09), -40.0),
        KickScenario((0.16, -0.10), 0.0, "right"), KickScenario((0.16, -0.10), 20.0, "right"),
    ),
    "straight": (KickScenario((0.16, 0.10), 0.0), KickScenario((0.15, 0.11), 0.0), KickScenario((0.17, 0.09), 0.0),
                 KickScenario((0.16, -0.10), 0.0, "right")),
    "turned": (KickScenario((0.16, 0.10), -30.0), KickScenario((0.16, 0.10), 30.0), KickScenario((0.15, 0.12), -45.0),
               KickScenario((0.16, -0.10), 30.0, "right")),
}


@dataclass(frozen=True)
class BenchConfig:
    """What to benchmark.

    Attributes:
        formulations: registered names (empty: all of them).
        scenarios: a key of :data:`SCENARIO_SETS`.
        ticks: replayed ticks per recorded kick (≥ 1).
        kicks: kicks of the set used, for recording and for the closed loop (0: record one kick,
            run no closed loop).
        scaling: also measure the scalings (argmax vs resolution, casadi vs iteration cap).
        argmax_queries: timed argmax calls per resolution (≥ 1).
        progress: show a tqdm progress bar (stderr).
    """

    formulations: tuple[str, ...] = ()
    scenarios: str = "standard"
    ticks: int = 200
    kicks: int = 4
    scaling: bool = True
    argmax_queries: int = 300
    progress: bool = True

    def __post_init__(self) -> None:
        for name in self.formulations:
            if name not in formulations.REGISTRY:
                raise UnknownNameError("formulation", name, formulations.REGISTRY)
        if self.scenarios not in SCENARIO_SETS:
            raise UnknownNameError("scenario set", self.scenarios, SCENARIO_SETS)
        available = len(SCENARIO_SETS[self.scenarios])
        if not (isinstance(self.kicks, int) and 0 <= self.kicks <= available):
            raise ConfigError(f"kicks must be an integer in [0, {available}] for scenario set "
                              f"{self.scenarios!r}, got {self.kicks!r}")
        for name in ("ticks", "argmax_queries"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ConfigError(f"{name} must be an integer ≥ 1, got {value!r}")

    @property
    def names(self) -> tuple[str, ...]:
        return self.formulations or tuple(formulations.names())

    @property
    def kick_scenarios(self) -> tuple[KickScenario, ...]:
        return SCENARIO_SETS[self.scenarios][: max(self.kicks, 1)]


def machine_info() -> dict[str, Any]:
    """CPU model, cores, Python and package versions (the report header)."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions: dict[str, str | None] = {}
    for package in PACKAGES:
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            versions[package] = None
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"cpu": cpu, "cores": os.cpu_count(), "usable_cores": usable, "python": platform.python_version(),
            "platform": platform.platform(), "packages": versions,
            "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
            "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")}


def create_formulations(names: Iterable[str]) -> tuple[dict[str, Formulation], dict[str, str]]:
    """(name → instance of each available formulation, name → why each other one is unavailable)."""
    created: dict[str, Formulation] = {}
    unavailable: dict[str, str] = {}
    for name in names:
        try:
            created[name] = formulations.create(name)
        except WbcKickError as exc:  # FormulationUnavailableError names how to install it
            unavailable[name] = str(exc)
        except Exception as exc:  # a broken factory is reported like a missing one
            unavailable[name] = f"{type(exc).__name__}: {exc}"
    return created, unavailable


def _safe_solve(formulation: Formulation, problem: TickProblem) -> tuple[TickSolution, float]:
    """(solution, wall time [s]) of one solve; an exception becomes an "error" tick."""
    start = time.perf_counter()
    try:
        solution = formulation.solve(problem)
    except Exception as exc:  # the contract says never raise; the benchmark counts it instead
        solution = TickSolution(np.zeros(problem.n), "error", 0.0, 0.0, 0, math.inf, math.inf,
                                f"raised {type(exc).__name__}: {exc}")
    return solution, time.perf_counter() - start


def _rotated(names: Sequence[str], k: int) -> list[str]:
    """``names`` rotated by k (interleaving without a fixed first/last formulation)."""
    if not names:
        return []
    k %= len(names)
    return [*names[k:], *names[:k]]


# ------------------------------------------------------------------ recording


@dataclass(frozen=True, eq=False)
class RecordedTick:
    """One tick of a recorded kick: the phase, the problem and the recording formulation's Δu."""

    phase: str
    problem: TickProblem
    x: FloatArray


def record_kick(scenario: KickScenario, ticks: int) -> list[RecordedTick]:
    """Run ``scenario`` with the recording formulation; keep a window of at most ``ticks`` ticks
    that ends :data:`WRAP_UP_TICKS` after the last execution (else retraction) tick."""
    from wbc_kick.session.kick_session import KickSession

    session = KickSession(scenario.setup(RECORDING_FORMULATION))
    controller = session.controller
    solve = controller.formulation.solve
    recorded: list[RecordedTick] = []

    def recording_solve(problem: TickProblem) -> TickSolution:
        solution = solve(problem)
        recorded.append(RecordedTick(controller.phase.value, problem, solution.x.copy()))
        return solution

    controller.formulation.solve = recording_solve  # type: ignore[method-assign]
    for _ in range(MAX_KICK_TICKS):
        if session.finished or not controller.active:
            break
        session.step()
    active = [tick for tick in recorded if tick.phase != "done"]
    key = [i for i, t in enumerate(active) if t.phase == "execution"] or \
        [i for i, t in enumerate(active) if t.phase == "retraction"]
    end = min(len(active), (key[-1] + 1 + WRAP_UP_TICKS) if key else len(active))
    return active[max(0, end - ticks): end]


def active_rows(problem: TickProblem, x: FloatArray, tolerance: float = ACTIVE_TOLERANCE) -> int:
    """Rows of l ≤ A x ≤ u within ``tolerance`` of a finite bound at x."""
    ax = problem.A @ x
    at_lower = (problem.lower > -INF) & (ax - problem.lower <= tolerance)
    at_upper = (problem.upper < INF) & (problem.upper - ax <= tolerance)
    return int(np.count_nonzero(at_lower | at_upper))


# ------------------------------------------------------------------ replay


@dataclass
class TickStats:
    """Per-tick samples of one formulation over the replay (lists of equal length, or NaN)."""

    tick_s: list[float] = field(default_factory=list)
    build_s: list[float] = field(default_factory=list)
    solve_s: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    statuses: list[str] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)
    foot_error_m: list[float] = field(default_factory=list)
    fdelta_gap: list[float] = field(default_factory=list)
    g_hat: list[float] = field(default_factory=list)
    com_violation_m: list[float] = field(default_factory=list)
    joint_violation_rad: list[float] = field(default_factory=list)
    velocity_violation_rad: list[float] = field(default_factory=list)
    active: list[int] = field(default_factory=list)

    def add(self, tick: RecordedTick, solution: TickSolution, wall_s: float, active: int) -> None:
        problem, x = tick.problem, solution.x
        self.tick_s.append(wall_s)
        self.build_s.append(solution.build_time_s)
        self.solve_s.append(solution.solve_time_s)
        self.iterations.append(solution.iterations)
        self.statuses.append(solution.status)
        if not solution.ok:
            self.messages.append(solution.message)
        self.active.append(active)
        self.com_violation_m.append(problem.block_violation(x, "com_polygon")
                                    if "com_polygon" in problem.row_blocks else 0.0)
        context = problem.context
        foot_error = gap = alignment = joint = velocity = math.nan
        if isinstance(context, TickContext):
            tk = context.kinematics
            toe = tk.toe + tk.J_toe @ x  # the toe after the step, to first order
            u = tk.u + x
            joint = float(max(0.0, np.max(context.joint_lower - u), np.max(u - context.joint_upper)))
            velocity = float(max(0.0, np.max(np.abs(x) - context.max_step)))
            planned = bool(np.all(np.isfinite(context.foot_target)) and np.all(np.isfinite(context.hit_direction)))
            if tick.phase == "retraction" and planned and np.all(np.isfinite(context.retraction_point)):
                p_f, v_h = context.foot_target, context.hit_direction
                best = float(f_delta(context.retraction_point, p_f, v_h, context.delta))
                gap = best - float(f_delta(toe, p_f, v_h, context.delta))
                alignment = float(g_hat(toe, p_f, v_h))
            elif tick.phase != "retraction":
                foot_error = float(np.linalg.norm(toe - context.toe_target))
        self.foot_error_m.append(foot_error)
        self.fdelta_gap.append(gap)
        self.g_hat.append(alignment)
        self.joint_violation_rad.append(joint)
        self.velocity_violation_rad.append(velocity)


def replay(instances: dict[str, Formulation], kicks: Sequence[Sequence[RecordedTick]],
           advance: Callable[[int], object] = lambda n: None) -> dict[str, TickStats]:
    """Every formulation on every recorded tick, interleaved tick by tick, reset between kicks."""
    stats = {name: TickStats() for name in instances}
    names = list(instances)
    counter = 0
    for kick in kicks:
        for formulation in instances.values():
            formulation.reset()
        for tick in kick:
            active = active_rows(tick.problem, tick.x)
            for name in _rotated(names, counter):
                solution, wall = _safe_solve(instances[name], tick.problem)
                stats[name].add(tick, solution, wall, active)
            counter += 1
            advance(len(names))
    return stats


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
        for name in _rotated(list(names), k):
            outcomes[name].append(run_closed_loop_kick(scenario, name))
            advance(1)
    return outcomes


# ------------------------------------------------------------------ scaling


def resample_grid(grid: ReachableGrid, resolution: float) -> ReachableGrid:
    """``grid`` at another ``resolution`` [m], an integer multiple or fraction of its own.

    Coarser: a cell is reachable if any fine cell inside it is (the box is padded to whole
    blocks). Finer: every sub-cell takes its cell's occupancy. The box keeps its lower corner.
    """
    ratio = resolution / grid.resolution
    corner = grid.origin - 0.5 * grid.resolution
    if ratio >= 1.0 and abs(ratio - round(ratio)) < 1e-9:
        factor = round(ratio)
        padded_shape = [-(-n // factor) * factor for n in grid.shape]
        padded = np.zeros(padded_shape, dtype=bool)
        padded[: grid.shape[0], : grid.shape[1], : grid.shape[2]] = grid.occupancy
        nx, ny, nz = (n // factor for n in padded_shape)
        occupancy = np.asarray(padded.reshape(nx, factor, ny, factor, nz, factor).any(axis=(1, 3, 5)), dtype=bool)
    elif ratio < 1.0 and abs(1.0 / ratio - round(1.0 / ratio)) < 1e-9:
        factor = round(1.0 / ratio)
        occupancy = np.repeat(np.repeat(np.repeat(grid.occupancy, factor, 0), factor, 1), factor, 2)
    else:
        raise ConfigError(f"resolution {resolution * 1e3:g} mm is not an integer multiple or fraction of the "
                          f"grid's {grid.resolution * 1e3:g} mm")
    meta = {**grid.meta, "resampled_from_m": grid.resolution}
    return ReachableGrid(occupancy, corner + 0.5 * resolution, resolution, grid.stage, grid.foot, grid.model_hash,
                         grid.generator_version, meta=meta)


def _percentiles_us(samples_s: Sequence[float]) -> dict[str, float | None]:
    return percentiles(samples_s, scale=1e6)


def argmax_scaling(queries: int, resolutions_mm: Sequence[float] = GRID_RESOLUTIONS_MM,
                   seed: int = 0) -> list[dict[str, Any]]:
    """Time of ``retraction_point`` (eq 7) per grid resolution, planar and 3-D, on the same requests.

    The requests are toe targets at reachable cells of the committed grid (plus noise) with
    directions within ±60° of ahead; ``fdelta_loss_median`` is f_δ at the finest grid's argmax
    minus f_δ at this grid's (what the coarser grid costs the kick).
    """
    from wbc_kick.reach.planner import load_grids

    base = load_grids()["left"]
    rng = np.random.default_rng(seed)
    points = base.reachable_points
    targets = points[rng.integers(0, len(points), queries)] + rng.normal(0.0, 0.003, (queries, 3))
    angles = rng.uniform(-math.pi / 3, math.pi / 3, queries)
    directions = np.stack([np.cos(angles), np.sin(angles), np.zeros(queries)], axis=1)
    grids = {mm: resample_grid(base, mm * 1e-3) for mm in resolutions_mm}
    finest = grids[min(resolutions_mm)]
    best = [float(retraction_point(finest, p, v, DEFAULT_DELTA, float(p[2])).f_delta)
            for p, v in zip(targets, directions, strict=True)]
    rows = []
    for mm, grid in grids.items():
        _ = grid.quadratic_features, grid.z_slices  # one-off caches, not part of a query
        for planar in (True, False):
            times, values = [], []
            for p, v in zip(targets, directions, strict=True):
                height = float(p[2]) if planar else None
                start = time.perf_counter()
                result = retraction_point(grid, p, v, DEFAULT_DELTA, height)
                times.append(time.perf_counter() - start)
                values.append(result.f_delta)
            row: dict[str, Any] = {"resolution_mm": mm, "planar": planar, "cells": grid.reachable_count,
                                   "queries": queries}
            row.update({f"argmax_us_{k}": v for k, v in _percentiles_us(times).items()})
            if planar:
                losses = np.array(best) - np.array(values)
                finite = losses[np.isfinite(losses)]
                row["fdelta_loss_median"] = float(np.median(finite)) if finite.size else None
            rows.append(row)
    return rows


def active_constraint_scaling(stats: dict[str, TickStats]) -> list[dict[str, Any]]:
    """Replay tick time [µs] per formulation and number of active rows at the recorded solution."""
    rows = []
    for name, s in stats.items():
        active = np.asarray(s.active)
        ticks = np.asarray(s.tick_s)
        for count in sorted(set(active.tolist())):
            chosen = ticks[active == count]
            rows.append({"formulation": name, "active_rows": int(count), "ticks": int(chosen.size),
                         "tick_us_p50": float(np.median(chosen)) * 1e6,
                         "tick_us_p90": float(np.percentile(chosen, 90)) * 1e6})
    return rows


def casadi_scaling(kicks: Sequence[Sequence[RecordedTick]], caps: Sequence[int] = CASADI_ITERATION_CAPS,
                   advance: Callable[[int], object] = lambda n: None) -> list[dict[str, Any]] | str:
    """casadi tick time and status per IPOPT iteration cap on the replayed ticks (or why not)."""
    rows = []
    for cap in caps:
        try:
            formulation = formulations.create("casadi", max_iter=cap)
        except Exception as exc:  # unavailable, or a formulation without this setting
            return f"casadi scaling skipped: {exc}"
        stats = replay({"casadi": formulation}, kicks)["casadi"]
        advance(1)
        statuses = Counter(stats.statuses)
        rows.append({"max_iter": cap, "ticks": len(stats.tick_s), **{f"tick_us_{k}": v for k, v in
                                                                     _percentiles_us(stats.tick_s).items()},
                     "iterations_p50": float(np.median(stats.iterations)), "solved": statuses.get("solved", 0),
                     "max_iter_reached": statuses.get("max_iter", 0),
                     "fdelta_gap_median": _nanmedian(stats.fdelta_gap)})
    return rows


# ------------------------------------------------------------------ summary


def _nanmedian(values: Sequence[float]) -> float | None:
    array = np.asarray(values, dtype=float)
    array = array[np.isfinite(array)]
    return float(np.median(array)) if array.size else None


def _nanmax(values: Sequence[float]) -> float | None:
    array = np.asarray(values, dtype=float)
    array = array[np.isfinite(array)]
    return float(np.max(array)) if array.size else None


def summary_row(name: str, stats: TickStats | None, kicks: Sequence[KickOutcome], reason: str | None) -> dict[str, Any]:
    """The report row of one formulation (None where nothing was measured)."""
    row: dict[str, Any] = {"formulation": name, "available": reason is None, "reason": reason}
    tick = _percentiles_us(stats.tick_s if stats else [])
    build = _percentiles_us(stats.build_s if stats else [])
    solve = _percentiles_us(stats.solve_s if stats else [])
    statuses = Counter(stats.statuses) if stats else Counter()
    kicked = [k for k in kicks if k.kicked]
    directions = [abs(k.direction_error_deg) for k in kicked if k.direction_error_deg is not None]
    lateral = [k.lateral_deviation_m for k in kicked if k.lateral_deviation_m is not None]
    gaps_end = [k.fdelta_gap_end for k in kicks if k.fdelta_gap_end is not None]
    g_end = [k.g_hat_end for k in kicks if k.g_hat_end is not None]
    replay_gap = _nanmedian(stats.fdelta_gap) if stats else None
    row.update({
        "ticks": len(stats.tick_s) if stats else 0,
        "tick_us_p50": tick["p50"], "tick_us_p90": tick["p90"], "tick_us_p99": tick["p99"], "tick_us_max": tick["max"],
        "build_us_p50": build["p50"], "build_us_p99": build["p99"],
        "solve_us_p50": solve["p50"], "solve_us_p99": solve["p99"],
        "iterations_p50": float(np.median(stats.iterations)) if stats and stats.iterations else None,
        "foot_error_m_median": _nanmedian(stats.foot_error_m) if stats else None,
        "fdelta_gap": replay_gap,
        "fdelta_gap_closed_loop": _nanmedian(gaps_end) if gaps_end else None,
        "g_hat_reached": _nanmedian(g_end) if g_end else (_nanmedian(stats.g_hat) if stats else None),
        "com_violation_max_m": _nanmax(stats.com_violation_m) if stats else None,
        "joint_limit_violation_max_rad": _nanmax(stats.joint_violation_rad) if stats else None,
        "velocity_limit_violation_max_rad": _nanmax(stats.velocity_violation_rad) if stats else None,
        "failures": sum(n for s, n in statuses.items() if s != "solved") if stats else None,
        "failure_statuses": {s: n for s, n in statuses.items() if s != "solved"},
        "failure_messages": sorted(set(stats.messages))[:5] if stats else [],
        "kicks": len(kicks),
        "kick_success_rate": len(kicked) / len(kicks) if kicks else None,
        "direction_error_deg_median": float(np.median(directions)) if directions else None,
        "lateral_deviation_m_median": float(np.median(lateral)) if lateral else None,
        "closed_loop_qp_failures": sum(k.qp_failures for k in kicks) if kicks else None,
        "closed_loop_tick_us_p50": _nanmedian([k.tick_us_p50 for k in kicks if k.tick_us_p50 is not None]),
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

    def to_dict(self) -> dict[str, Any]:
        return {"machine": self.machine, "config": self.config, "wall_time_s": self.wall_time_s,
                "rows": self.rows, "scaling": self.scaling}

    def row(self, name: str) -> dict[str, Any] | None:
        return next((r for r in self.rows if r["formulation"] == name), None)


def run_benchmark(config: BenchConfig) -> BenchReport:
    """Record, replay, run the closed loop and the scalings (see the module doc)."""
    from tqdm import tqdm

    started = time.perf_counter()
    instances, unavailable = create_formulations(config.names)
    scenarios = config.kick_scenarios
    closed_names = list(instances) if config.kicks > 0 else []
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
        scaling: dict[str, Any] = {"tick_vs_active_constraints": active_constraint_scaling(stats)}
        if config.scaling:
            bar.set_postfix_str("argmax scaling")
            scaling["argmax_vs_resolution"] = argmax_scaling(config.argmax_queries)
            bar.update(len(GRID_RESOLUTIONS_MM))
            bar.set_postfix_str("casadi scaling")
            scaling["casadi_vs_iteration_cap"] = casadi_scaling(recorded, caps, bar.update) if caps else \
                f"casadi scaling skipped: {unavailable.get('casadi', 'casadi not selected')}"
    rows = [summary_row(name, stats.get(name), outcomes.get(name, []), unavailable.get(name)) for name in config.names]
    config_dict = {**asdict(config), "formulations": list(config.names), "recording_formulation": RECORDING_FORMULATION,
                   "recorded_ticks": [len(kick) for kick in recorded],
                   "recorded_phases": dict(Counter(t.phase for kick in recorded for t in kick)),
                   "kick_scenarios": [s.label for s in scenarios[: config.kicks]]}
    samples = {name: [t * 1e6 for t in s.tick_s] for name, s in stats.items()}
    return BenchReport(machine_info(), config_dict, rows, scaling, samples, time.perf_counter() - started)


# ------------------------------------------------------------------ output


def _fmt(value: Any, digits: int = 1, scale: float = 1.0) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    if isinstance(value, (int, float)):
        return f"{value * scale:.{digits}f}"
    return str(value)


def _exp(value: Any) -> str:
    return "–" if value is None or not math.isfinite(float(value)) else f"{float(value):.1e}"


MAIN_COLUMNS = ("formulation", "tick p50 [µs]", "p90", "p99", "max", "build p50", "solve p50", "iter p50",
                "foot err [mm]", "f_δ gap", "f_δ gap end", "ĝ end", "CoM viol [mm]", "joint viol [rad]",
                "vel viol [rad]", "failures", "kicks ok", "dir err [°]", "lateral [m]")


def _main_cells(row: dict[str, Any]) -> list[str]:
    if not row["available"]:
        return [row["formulation"], f"unavailable: {row['reason']}", *(["–"] * (len(MAIN_COLUMNS) - 2))]
    kicks = f"{round(row['kick_success_rate'] * row['kicks'])}/{row['kicks']}" if row["kicks"] else "–"
    return [row["formulation"], _fmt(row["tick_us_p50"]), _fmt(row["tick_us_p90"]), _fmt(row["tick_us_p99"]),
            _fmt(row["tick_us_max"], 0), _fmt(row["build_us_p50"]), _fmt(row["solve_us_p50"]),
            _fmt(row["iterations_p50"], 0), _fmt(row["foot_error_m_median"], 2, 1e3), _fmt(row["fdelta_gap"], 4),
            _fmt(row["fdelta_gap_closed_loop"], 4), _fmt(row["g_hat_reached"], 4),
            _fmt(row["com_violation_max_m"], 2, 1e3),
            _exp(row["joint_limit_violation_max_rad"]), _exp(row["velocity_limit_violation_max_rad"]),
            str(row["failures"]), kicks, _fmt(row["direction_error_deg_median"]),
            _fmt(row["lateral_deviation_m_median"], 3)]


def _table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines.extend("| " + " | ".join(cells) + " |" for cells in rows)
    return lines


def main_table(report: BenchReport) -> str:
    """The per-formulation Markdown table."""
    return "\n".join(_table(MAIN_COLUMNS, (_main_cells(r) for r in report.rows)))


def to_markdown(report: BenchReport) -> str:
    """The whole report as Markdown: header (machine, set-up), main table, scaling tables."""
    m, c = report.machine, report.config
    packages = ", ".join(f"{k} {v}" for k, v in m["packages"].items() if v is not None)
    lines = [
        "# Formulation benchmark", "",
        f"- command: `{m.get('command', '')}`",
        f"- date: {m.get('date', '')}",
        f"- machine: {m['cpu']}, {m['cores']} cores ({m['usable_cores']} usable), Python {m['python']}, "
        f"{m['platform']}",
        f"- packages: {packages}",
        f"- replay: {sum(c['recorded_ticks'])} ticks recorded with {c['recording_formulation']} "
        f"(phases {c['recorded_phases']}), interleaved; closed loop: {c['kicks']} kicks of set "
        f"'{c['scenarios']}' ({'; '.join(c['kick_scenarios']) or 'none'})",
        f"- wall time {report.wall_time_s:.0f} s", "",
        "Replay (same recorded ticks for all): tick = wall time of `solve()` (build + solve + the formulation's "
        "own checks); foot err = ‖toe + J Δu − target‖ outside retraction; f_δ gap = median over retraction "
        "ticks of f_δ(p_r) − f_δ(toe + J Δu) against the grid argmax p_r; violations: largest. Closed loop: "
        "f_δ gap end and ĝ end at the toe of the last retraction tick (median over kicks; ĝ from the replay "
        "if no kicks), kicks ok, and |direction error| and lateral deviation medians over the kicked kicks.", "",
        main_table(report), "",
    ]
    argmax = report.scaling.get("argmax_vs_resolution")
    if argmax:
        lines += ["## Argmax time vs grid resolution", ""]
        lines += _table(("resolution [mm]", "search", "cells", "p50 [µs]", "p99 [µs]", "f_δ loss vs finest"),
                        ([_fmt(r["resolution_mm"], 0), "planar" if r["planar"] else "3-D", str(r["cells"]),
                          _fmt(r["argmax_us_p50"]), _fmt(r["argmax_us_p99"]),
                          _exp(r.get("fdelta_loss_median")) if r["planar"] else "–"] for r in argmax))
        lines.append("")
    active = report.scaling.get("tick_vs_active_constraints")
    if active:
        counts = sorted({r["active_rows"] for r in active})
        names = [r["formulation"] for r in report.rows if r["available"]]
        lookup = {(r["formulation"], r["active_rows"]): r for r in active}
        lines += ["## Tick p50 [µs] vs active constraints (at the recorded solution)", ""]
        header = ["formulation", *(f"{k} ({lookup.get((names[0], k), {}).get('ticks', 0)} ticks)" for k in counts)] \
            if names else ["formulation"]
        lines += _table(header, ([n, *(_fmt(lookup[(n, k)]["tick_us_p50"]) if (n, k) in lookup else "–"
                                       for k in counts)] for n in names))
        lines.append("")
    casadi = report.scaling.get("casadi_vs_iteration_cap")
    if isinstance(casadi, list):
        lines += ["## casadi (IPOPT) tick time vs iteration cap", ""]
        lines += _table(("max_iter", "p50 [µs]", "p99 [µs]", "iterations p50", "solved", "cap reached", "f_δ gap"),
                        ([str(r["max_iter"]), _fmt(r["tick_us_p50"]), _fmt(r["tick_us_p99"]),
                          _fmt(r["iterations_p50"], 0), str(r["solved"]), str(r["max_iter_reached"]),
                          _fmt(r["fdelta_gap_median"], 4)] for r in casadi))
        lines.append("")
    elif casadi:
        lines += [f"casadi scaling: {casadi}", ""]
    return "\n".join(lines)


def latency_figure(report: BenchReport) -> Any:
    """Histogram of the replay tick times, one panel per formulation (log-x, p50/p99 marked)."""
    from matplotlib.figure import Figure

    names = [n for n, s in report.tick_samples_us.items() if s]
    columns = min(3, max(1, len(names)))
    rows = max(1, math.ceil(len(names) / columns))
    figure = Figure(figsize=(4.2 * columns, 2.6 * rows), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False)
    everything = np.concatenate([report.tick_samples_us[n] for n in names]) if names else np.ones(1)
    bins = np.geomspace(max(everything.min() * 0.8, 0.1), everything.max() * 1.25, 60)
    for k, ax in enumerate(axes.flat):
        if k >= len(names):
            ax.set_axis_off()
            continue
        samples = np.asarray(report.tick_samples_us[names[k]])
        ax.hist(samples, bins=bins, color="tab:blue", alpha=0.8)
        for q, style in ((50, "-"), (99, "--")):
            ax.axvline(float(np.percentile(samples, q)), color="k", linestyle=style, linewidth=1,
                       label=f"p{q} {np.percentile(samples, q):.0f} µs")
        ax.set_xscale("log")
        ax.set_title(names[k], fontsize=10)
        ax.set_xlabel("tick [µs]")
        ax.set_ylabel("ticks")
        ax.legend(fontsize=7, loc="upper right")
    if not names:
        axes[0, 0].text(0.5, 0.5, "no formulation available", ha="center", va="center")
    figure.suptitle("Replay tick time per formulation (same recorded ticks)", fontsize=11)
    return figure


def save_report(report: BenchReport, json_path: Path | None = None, markdown_path: Path | None = None,
                plot_path: Path | None = None) -> list[Path]:
    """Write the requested outputs; returns the paths written."""
    import json

    written = []
    for path, text in ((json_path, None), (markdown_path, to_markdown(report))):
        if path is None:
            continue
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        content = json.dumps(report.to_dict(), indent=2) + "\n" if text is None else text + "\n"
        path.write_text(content, encoding="utf-8")
        written.append(path)
    if plot_path is not None:
        plot_path = Path(plot_path)
        plot_path.parent.mkdir(parents=True, exist_ok=True)
        latency_figure(report).savefig(plot_path, dpi=120)
        written.append(plot_path)
    return written


def tick_ratios(report: BenchReport, peers: Sequence[str] = ("osqp", "placo")) -> dict[str, dict[str, float]]:
    """formulation → peer → tick p50 / the peer's tick p50 (for the available peers)."""
    ratios: dict[str, dict[str, float]] = {}
    for row in report.rows:
        if row["tick_us_p50"] is None:
            continue
        ratios[row["formulation"]] = {}
        for peer in peers:
            other = report.row(peer)
            if other is not None and other["tick_us_p50"]:
                ratios[row["formulation"]][peer] = row["tick_us_p50"] / other["tick_us_p50"]
    return ratios
