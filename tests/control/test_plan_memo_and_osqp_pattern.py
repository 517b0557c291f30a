"""The tick's plan memo (``KickConfig.replan_distance``) and the OSQP workspace's growing sparsity pattern."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import minimize

import formulations
from wbc_kick.control.config import KickConfig
from wbc_kick.control.plan_memo import PlanMemo
from wbc_kick.control.qp import TickProblem
from wbc_kick.errors import ConfigError, InvalidRequestError
from wbc_kick.model.nao_data import ACTUATED_JOINT_NAMES
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup


class _Planner:
    """Counts the plans it makes; a plan is the request's ball position."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, request, grid):
        self.calls += 1
        return tuple(request.ball_position)


def _request(x: float, direction: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> tuple:
    """(position, direction, foot) of a request, as the controller passes them to the memo."""
    return np.array([x, 0.1, 0.05]), np.array(direction), "left"


def test_the_plan_is_kept_while_the_ball_stays_within_the_tolerance():
    memo, make, grid = PlanMemo(0.001), _Planner(), object()
    first = memo.plan(*_request(0.16), grid, make)
    assert memo.plan(*_request(0.1609), grid, make) == first  # 0.9 mm: kept
    assert make.calls == 1 and memo.reused == 1
    assert memo.plan(*_request(0.1612), grid, make) != first  # 1.2 mm from where it was planned
    assert make.calls == 2


def test_a_new_direction_or_another_grid_replans():
    memo, make, grid = PlanMemo(0.001), _Planner(), object()
    memo.plan(*_request(0.16), grid, make)
    memo.plan(*_request(0.16, (1.0, 0.1, 0.0)), grid, make)
    memo.plan(*_request(0.16, (1.0, 0.1, 0.0)), object(), make)
    assert make.calls == 3 and memo.reused == 0


def test_each_planner_keeps_its_own_plan_of_a_grid():
    """The controller's reach check (the reference planner) and its plan (the aimed one) may plan in
    the same grid: neither is handed the other's plan, and a bound method counts as its function."""

    class _Two:
        def __init__(self) -> None:
            self.calls = {"reference": 0, "aimed": 0}

        def reference(self, request, grid):
            self.calls["reference"] += 1
            return "reference"

        def aimed(self, request, grid):
            self.calls["aimed"] += 1
            return "aimed"

    memo, planner, grid = PlanMemo(0.001), _Two(), object()
    for _ in range(2):  # each bound-method access is a new object: still the same planner
        assert memo.plan(*_request(0.16), grid, planner.reference) == "reference"
        assert memo.plan(*_request(0.16), grid, planner.aimed) == "aimed"
    assert planner.calls == {"reference": 1, "aimed": 1} and memo.reused == 2


def test_a_kept_plan_still_refuses_a_ball_below_the_ground():
    memo, make, grid = PlanMemo(0.001), _Planner(), object()
    memo.plan(np.array([0.16, 0.1, 0.0003]), np.array([1.0, 0.0, 0.0]), "left", grid, make)
    with pytest.raises(InvalidRequestError, match="below the ground"):  # 0.5 mm away, but z < 0
        memo.plan(np.array([0.16, 0.1, -0.0002]), np.array([1.0, 0.0, 0.0]), "left", grid, make)
    assert make.calls == 1


def test_tolerance_zero_replans_every_tick():
    memo, make, grid = PlanMemo(0.0), _Planner(), object()
    for _ in range(3):
        memo.plan(*_request(0.16), grid, make)
    assert make.calls == 3


def test_replan_distance_is_validated():
    with pytest.raises(ConfigError, match="replan_distance"):
        KickConfig(replan_distance=-0.001)


def _problem(A: np.ndarray, seed: int) -> TickProblem:
    rng = np.random.default_rng(seed)
    n = A.shape[1]
    M = rng.normal(size=(n, n))
    H = M @ M.T + n * np.eye(n)
    return TickProblem(H, rng.normal(size=n), A, -np.ones(A.shape[0]), np.ones(A.shape[0]),
                       {"rows": slice(0, A.shape[0])}, ("cost",), np.ones(n))


def _reference(problem: TickProblem) -> np.ndarray:
    constraints = [{"type": "ineq", "fun": lambda x: problem.upper - problem.A @ x},
                   {"type": "ineq", "fun": lambda x: problem.A @ x - problem.lower}]
    result = minimize(problem.cost, np.zeros(problem.n), jac=lambda x: problem.H @ x + problem.c,
                      constraints=constraints, method="SLSQP", options={"ftol": 1e-12, "maxiter": 500})
    return np.asarray(result.x)


def test_osqp_sets_up_again_when_a_new_entry_becomes_non_zero():
    """Tick 1 stores A's diagonal only; tick 2 has an off-diagonal entry too: the workspace is set
    up again with the union, and both ticks match a dense reference solve."""
    n = 6
    A1 = np.diag(np.full(n, 3.0))
    A2 = A1.copy()
    A2[0, n - 1] = 2.0
    osqp = formulations.create("osqp", reuse_active_set=False, eps_abs=1e-8, eps_rel=1e-8)
    for tick, (A, seed) in enumerate([(A1, 1), (A2, 2), (A1, 3)], start=1):
        problem = _problem(A, seed)
        solution = osqp.solve(problem)
        assert solution.status == "solved"
        np.testing.assert_allclose(solution.x, _reference(problem), atol=1e-5)
        assert osqp.setups == (1 if tick == 1 else 2)  # tick 3's zeros fit the grown pattern


def test_osqp_stores_a_used_rows_whole_structure_at_once():
    """With ``TickProblem.structure`` allowing A[0, n−1], the entry turning non-zero on tick 2 is
    already stored (no second set-up); A[1, 0], outside the structure, still sets up again. Every
    tick matches a dense reference solve."""
    n = 6
    structure = np.eye(n, dtype=bool)
    structure[0, n - 1] = True
    A1 = np.diag(np.full(n, 3.0))
    A2 = A1.copy()
    A2[0, n - 1] = 2.0
    A3 = A2.copy()
    A3[1, 0] = -1.0
    osqp = formulations.create("osqp", reuse_active_set=False, eps_abs=1e-8, eps_rel=1e-8)
    for tick, (A, seed) in enumerate([(A1, 1), (A2, 2), (A3, 3)], start=1):
        problem = replace(_problem(A, seed), structure=structure)
        solution = osqp.solve(problem)
        assert solution.status == "solved"
        np.testing.assert_allclose(solution.x, _reference(problem), atol=1e-5)
        assert osqp.setups == (1 if tick < 3 else 2)


def test_the_tick_qp_declares_every_entry_its_rows_reach():
    """Over a kick's ticks, no entry of A is non-zero outside the tick QP's structure, and the
    structure's polygon rows hold every joint while the toe's rows leave the arms and head out."""
    session = KickSession(KickSetup(vision="truth"))
    seen = []
    solve = session.controller.formulation.solve

    def spy(problem: TickProblem) -> object:
        seen.append(problem)
        return solve(problem)

    session.controller.formulation.solve = spy  # type: ignore[method-assign]
    assert session.run()["outcome"] == "kicked"
    structure = seen[0].structure
    assert structure is not None and len(seen) > 500
    assert not any(((p.A != 0) & ~structure).any() for p in seen)
    blocks = seen[0].row_blocks
    assert structure[blocks["com_polygon"]].all()
    toe = structure[blocks["reachable_space"]]
    legs = ("Hip", "Knee", "Ankle")
    arms_and_head = [i for i, name in enumerate(ACTUATED_JOINT_NAMES) if not name[1:].startswith(legs)]
    assert not toe[:, arms_and_head].any() and toe.any(axis=0).sum() == 11
    assert (structure[blocks["clearance"]] == toe).all()
