"""The ``casadi`` (IPOPT, exact kinematics) and ``placo`` formulations on recorded ticks and in a kick."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import formulations
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.tick import tick_kinematics
from wbc_kick.errors import ConfigError
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.session.kick_session import KickSession, run_kick
from wbc_kick.session.setup import KickSetup

NAMES = ("casadi", "placo")
#: CoM below the shrunk polygon's edge allowed after the step [m]: IPOPT's constraint tolerance on
#: the exact CoM; PlaCo's rows are linearised, so its exact CoM may cross by the second-order term.
COM_TOLERANCE = {"casadi": 1e-6, "placo": 2e-4}
#: Joint bounds are met to this [rad] (IPOPT stays interior; PlaCo's QP is exact).
BOUND_TOLERANCE = 1e-7


def _record_problems() -> list[tuple[str, TickProblem]]:
    """(phase, problem) of a default kick's ticks: the foot lift of preparation and early retraction."""
    session = KickSession(KickSetup())
    controller = session.controller
    recorded: list[tuple[str, TickProblem]] = []
    build = controller.build_problem

    def capture(*args: Any) -> TickProblem:
        problem = build(*args)
        recorded.append((controller.phase.value, problem))
        return problem

    controller.build_problem = capture  # type: ignore[method-assign,assignment]
    while sum(phase == "retraction" for phase, _ in recorded) < 6 and not session.finished:
        session.step()
    lift = [(ph, p) for ph, p in recorded if ph == "preparation" and _toe_error(p, np.zeros(p.n)) > 5e-4]
    retraction = [(ph, p) for ph, p in recorded if ph == "retraction"]
    return lift[::max(1, len(lift) // 3)][:3] + retraction[1:5]


_KIN = NaoKinematics()


def _toe_error(problem: TickProblem, x: np.ndarray) -> float:
    context = problem.context
    tk = tick_kinematics(_KIN, context.kinematics.u + x, context.kinematics.support)
    return float(np.linalg.norm(context.toe_target - tk.toe))


def _com_margin(problem: TickProblem, x: np.ndarray) -> float:
    """Signed distance of the exact CoM after the step to the shrunk polygon's edges [m]."""
    context = problem.context
    tk = tick_kinematics(_KIN, context.kinematics.u + x, context.kinematics.support)
    return context.polygon.signed_distance(tk.com[:2]) - context.com_margin


@pytest.fixture(scope="module")
def problems() -> list[tuple[str, TickProblem]]:
    recorded = _record_problems()
    assert {phase for phase, _ in recorded} == {"preparation", "retraction"}
    return recorded


@pytest.fixture(scope="module")
def solvers() -> dict[str, Any]:
    return {name: formulations.create(name) for name in NAMES}


@pytest.mark.parametrize("name", NAMES)
def test_steps_are_finite_bounded_and_move_the_toe(name: str, problems: list[tuple[str, TickProblem]],
                                                    solvers: dict[str, Any]) -> None:
    formulation = solvers[name]
    formulation.reset()
    for phase, problem in problems:
        solution = formulation.solve(problem)
        assert solution.status == "solved", (phase, solution.message)
        x = solution.x
        assert x.shape == (problem.n,) and np.all(np.isfinite(x))
        G, lower, upper = problem.rows("joint_limits")
        assert np.all(G @ x >= lower - BOUND_TOLERANCE) and np.all(G @ x <= upper + BOUND_TOLERANCE), phase
        before, after = _toe_error(problem, np.zeros(problem.n)), _toe_error(problem, x)
        assert after < before, (phase, before, after)
        assert _com_margin(problem, x) >= -COM_TOLERANCE[name], phase


@pytest.mark.parametrize("name", NAMES)
def test_same_problem_gives_the_same_step(name: str, problems: list[tuple[str, TickProblem]],
                                          solvers: dict[str, Any]) -> None:
    formulation = solvers[name]
    fresh = formulations.create(name)
    for _, problem in problems[-2:]:
        formulation.reset()
        first = formulation.solve(problem).x
        formulation.reset()
        second = formulation.solve(problem).x
        np.testing.assert_array_equal(first, second)
        np.testing.assert_array_equal(first, fresh.solve(problem).x)
        fresh.reset()


def test_casadi_reports_ipopt_iterations_within_the_cap(problems: list[tuple[str, TickProblem]]) -> None:
    formulation = formulations.create("casadi", max_iter=30)
    iterations = [formulation.solve(problem).iterations for _, problem in problems]
    assert all(1 <= it <= 30 for it in iterations), iterations
    capped = formulations.create("casadi", max_iter=1).solve(problems[-1][1])
    assert capped.status == "max_iter" and capped.iterations == 1


def test_placo_keeps_the_hip_yaw_pitch_pair_equal(problems: list[tuple[str, TickProblem]],
                                                  solvers: dict[str, Any]) -> None:
    formulation = solvers["placo"]
    for _, problem in problems:
        formulation.solve(problem)
        assert formulation.last_hip_gap < 1e-9


@pytest.mark.parametrize("name", NAMES)
def test_missing_context_is_a_status_not_an_exception(name: str, problems: list[tuple[str, TickProblem]]) -> None:
    problem = problems[0][1]
    bare = TickProblem(problem.H, problem.c, problem.A, problem.lower, problem.upper, problem.row_blocks,
                       problem.objectives, problem.x_scale, context=None)
    solution = formulations.create(name).solve(bare)
    assert solution.status == "error" and np.all(solution.x == 0)


@pytest.mark.parametrize(("name", "settings"), [("casadi", {"max_iter": 0}), ("casadi", {"warm_start": "dual"}),
                                                 ("placo", {"dt": -0.01}), ("placo", {"dt": math.nan})])
def test_bad_settings_are_config_errors(name: str, settings: dict[str, Any]) -> None:
    with pytest.raises(ConfigError, match=next(iter(settings))):
        formulations.create(name, **settings)


RESULT_KEYS = {"outcome", "abort_reason", "fell", "foot", "formulation", "seed", "phases", "g_hat",
               "retraction_point_m", "ball_initial_m", "direction_requested_deg", "direction_actual_deg",
               "direction_error_deg", "ball_distance_m", "lateral_deviation_max_m", "ball_speed_mps",
               "com_margin_min_m", "qp_failures", "tick_us", "realtime_factor", "fdelta_gap_median",
               "controller_time_s", "duration_s", "mismatch", "stabilizer"}


def _numbers(value: Any) -> list[float]:
    if isinstance(value, dict):
        return [n for v in value.values() for n in _numbers(v)]
    if isinstance(value, (list, tuple)):
        return [n for v in value for n in _numbers(v)]
    return [float(value)] if isinstance(value, (int, float)) and not isinstance(value, bool) else []


@pytest.mark.parametrize("name", NAMES)
def test_closed_loop_kick_completes(name: str) -> None:
    result = run_kick(KickSetup(formulation=name))
    assert RESULT_KEYS <= set(result)
    assert result["formulation"] == name
    assert result["outcome"] == "kicked", (result["outcome"], result["abort_reason"])
    assert abs(result["direction_error_deg"]) <= 10.0 and result["qp_failures"] == 0, result
    assert not any(math.isnan(n) for n in _numbers(result))
