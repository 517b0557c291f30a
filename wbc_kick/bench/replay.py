"""Replay: recorded tick problems solved by every formulation, interleaved, with per-tick statistics."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.bench.setup import (
    ACTIVE_TOLERANCE,
    MAX_KICK_TICKS,
    RECORDING_FORMULATION,
    WRAP_UP_TICKS,
    KickScenario,
    _safe_solve,
    rotated,
)
from wbc_kick.control.formulation import Formulation, TickSolution
from wbc_kick.control.limits import INF
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.tick import TickContext
from wbc_kick.reach.retraction import f_delta, g_hat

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


def median_iterations(iterations: Sequence[int | None]) -> float | None:
    """Median of the reported iteration counts; None where the solver reports none."""
    counts = [i for i in iterations if i is not None]
    return float(np.median(counts)) if counts else None


@dataclass
class TickStats:
    """Per-tick samples of one formulation over the replay (lists of equal length, or NaN)."""

    tick_s: list[float] = field(default_factory=list)
    build_s: list[float] = field(default_factory=list)
    solve_s: list[float] = field(default_factory=list)
    iterations: list[int | None] = field(default_factory=list)
    phases: list[str] = field(default_factory=list)
    statuses: list[str] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)
    foot_error_m: list[float] = field(default_factory=list)
    fdelta_gap: list[float] = field(default_factory=list)
    g_hat: list[float] = field(default_factory=list)
    com_violation_m: list[float] = field(default_factory=list)
    joint_violation_rad: list[float] = field(default_factory=list)
    velocity_violation_rad: list[float] = field(default_factory=list)
    active: list[int] = field(default_factory=list)

    def iterations_by_phase(self) -> dict[str, float | None]:
        """Median iterations per kick phase of the replayed ticks (None where none are reported)."""
        return {phase: median_iterations([i for i, p in zip(self.iterations, self.phases, strict=True) if p == phase])
                for phase in dict.fromkeys(self.phases)}

    def add(self, tick: RecordedTick, solution: TickSolution, wall_s: float, active: int) -> None:
        problem, x = tick.problem, solution.x
        self.tick_s.append(wall_s)
        self.build_s.append(solution.build_time_s)
        self.solve_s.append(solution.solve_time_s)
        self.iterations.append(solution.iterations)
        self.phases.append(tick.phase)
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
            for name in rotated(names, counter):
                solution, wall = _safe_solve(instances[name], tick.problem)
                if getattr(instances[name], "timed_inside", False):  # a peer that times its own calls
                    wall = solution.build_time_s + solution.solve_time_s
                stats[name].add(tick, solution, wall, active)
            counter += 1
            advance(len(names))
    return stats
