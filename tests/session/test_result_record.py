"""The result record tells what happened: a swing that misses, a bug while building the request,
camera-observer errors and near-miss solves each show in the result JSON."""

from __future__ import annotations

import json
from dataclasses import replace
from types import SimpleNamespace

import numpy as np

from formulations.daqp_direct import EXIT_FLAGS
from formulations.grid_dls import GridDlsFormulation
from formulations.osqp_qp import _STATUS as OSQP_STATUS
from formulations.qpsolvers_qp import _clarabel_status, _daqp_status
from wbc_kick.control.formulation import TickSolution
from wbc_kick.control.qp import Objective, assemble
from wbc_kick.errors import InvalidRequestError
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup


def _step(session: KickSession, ticks: int) -> None:
    for _ in range(ticks):
        if session.finished:
            break
        session.step()


def test_a_swing_that_misses_is_its_own_outcome():
    # The robot is shown a ball in front of its foot; the real one lies 38 cm to the right of it.
    session = KickSession(KickSetup(ball_xy=(0.17, 0.08), vision="truth"))
    session.move_ball((0.17, -0.30))
    truth = session.observer

    class Phantom:
        def observe(self, reading, support):
            seen = truth.observe(reading, support)
            return replace(seen, position=np.asarray(seen.position) + np.array([0.0, 0.38, 0.0]))

    session.observer = Phantom()
    result = session.run()
    assert "execution" in [p["name"] for p in result["phases"]], result["phases"]
    assert result["outcome"] == "missed" and result["abort_reason"] is None, {k: result[k] for k in (
        "outcome", "abort_reason", "ball_distance_m", "ball_speed_mps", "direction_actual_deg", "ball_initial_m")}
    assert not result["fell"] and result["ball_distance_m"] < 0.05
    json.dumps(result, allow_nan=False)


def test_a_bug_while_building_the_request_is_a_recorded_error_not_unreachable():
    session = KickSession(KickSetup(vision="truth"))

    def broken(request, grid):
        raise ZeroDivisionError("a bug in the planner")

    session.controller._plan = broken  # type: ignore[method-assign]
    _step(session, 200)  # nothing raises inside the loop
    result = session.result()
    assert result["outcome"] == "aborted" and result["abort_reason"] == "error", result["abort_reason"]
    assert result["controller_error"] == "ZeroDivisionError: a bug in the planner"
    json.dumps(result, allow_nan=False)


def test_an_impossible_request_is_still_unreachable():
    session = KickSession(KickSetup(vision="truth"))

    def invalid(request, grid):
        raise InvalidRequestError("ball below the ground")

    session.controller._plan = invalid  # type: ignore[method-assign]
    _step(session, 5)
    result = session.result()
    assert result["abort_reason"] == "unreachable" and result["controller_error"] is None


def test_camera_observer_errors_reach_the_result():
    session = KickSession(KickSetup(vision="camera"))
    assert session.camera is not None
    calls = {"n": 0}
    observe = session.camera._observe

    def flaky(reading, support):
        calls["n"] += 1
        if calls["n"] % 3 == 0:
            raise RuntimeError(f"renderer lost (call {calls['n']})")
        return observe(reading, support)

    session.camera._observe = flaky  # type: ignore[method-assign]
    _step(session, 30)
    result = session.result()
    assert calls["n"] >= 9
    assert result["vision_errors"] == calls["n"] // 3
    assert result["vision_last_error"] == f"RuntimeError: renderer lost (call {3 * (calls['n'] // 3)})"
    json.dumps(result, allow_nan=False)
    session.close()


def test_truth_and_clean_camera_results_have_no_errors():
    result = KickSession(KickSetup(vision="truth")).result()
    assert "vision_errors" not in result and result["qp_inaccurate"] == 0 and result["controller_error"] is None


def test_near_miss_solves_are_counted_in_qp_inaccurate():
    session = KickSession(KickSetup(vision="truth"))
    controller = session.controller
    solve = controller.formulation.solve
    marked = {"n": 0}

    def near_miss(problem):
        solution = solve(problem)
        if solution.status == "solved" and marked["n"] < 7:
            marked["n"] += 1
            return replace(solution, status="inaccurate")
        return solution

    controller.formulation.solve = near_miss  # type: ignore[method-assign]
    _step(session, 20)
    result = session.result()
    assert marked["n"] == 7
    assert result["qp_inaccurate"] == 7 and result["qp_failures"] == 0  # used, and counted apart


def test_solver_near_misses_map_to_inaccurate_and_unreported_iterations_to_none():
    assert OSQP_STATUS["solved inaccurate"] == "inaccurate" and OSQP_STATUS["solved"] == "solved"
    assert EXIT_FLAGS[2] == "inaccurate" and EXIT_FLAGS[1] == "solved"  # daqp "soft optimal" / "optimal"
    assert _clarabel_status(SimpleNamespace(extras={"status": "AlmostSolved"})) == ("inaccurate", None, "AlmostSolved")
    assert _clarabel_status(SimpleNamespace(extras={"status": "Solved"}))[:2] == ("solved", None)
    assert _daqp_status(SimpleNamespace(found=True))[:2] == ("solved", None)
    problem = assemble([Objective("x", 2.0 * np.eye(3), -np.ones(3))], [], 3, x_scale=np.ones(3))
    solution = GridDlsFormulation().solve(problem)
    assert solution.ok and solution.iterations is None
    assert TickSolution(np.zeros(3), "inaccurate", 0.0, 0.0, None, 0.0, 0.0).ok


def test_every_tick_records_where_its_time_went():
    """stage_times_s: one wall time per TICK_STAGES entry, adding up to the tick's controller time;
    the solve stage holds the formulation's own build and solve times; the result reports the
    stages' medians."""
    from wbc_kick.control.phase import TICK_STAGES

    session = KickSession(KickSetup())
    _step(session, 40)
    records = session.controller.records
    assert len(records) == 40
    for record in records:
        assert len(record.stage_times_s) == len(TICK_STAGES)
        assert all(s >= 0.0 for s in record.stage_times_s)
        assert abs(sum(record.stage_times_s) - record.controller_time_s) < 1e-9
    solve = TICK_STAGES.index("solve")
    assert all(r.stage_times_s[solve] >= r.build_time_s + r.solve_time_s for r in records)
    stages = session.result()["tick_stages_us_p50"]
    assert list(stages) == list(TICK_STAGES) and all(v > 0.0 for v in stages.values())
