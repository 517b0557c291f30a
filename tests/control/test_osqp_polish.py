"""The OSQP formulation's polish: the exact optimum on ADMM's active set, taken only where optimal."""

from __future__ import annotations

import numpy as np
import pytest

import formulations
from formulations import osqp_qp
from formulations.osqp_qp import OsqpFormulation, polished
from wbc_kick.control.qp import TickProblem


def _problem(seed: int, n: int = 8, m: int = 12) -> TickProblem:
    """A strictly convex QP whose unconstrained optimum lies outside some of its rows."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(n, n))
    A = rng.normal(size=(m, n))
    lower, upper = -rng.uniform(0.2, 1.0, m), rng.uniform(0.2, 1.0, m)
    return TickProblem(M @ M.T + np.eye(n), 5.0 * rng.normal(size=n), A, lower, upper,
                       {"rows": slice(0, m)}, ("cost",), np.ones(n))


@pytest.mark.parametrize("seed", range(6))
def test_polish_from_a_loose_admm_iterate_is_the_exact_optimum(seed: int) -> None:
    """From ADMM stopped at 1e-3 (or, where its active set is not yet the optimal one, at 1e-5),
    the polish gives daqp's active-set solution to rounding, and the formulation returns it."""
    problem = _problem(seed)
    exact = formulations.create("daqp").solve(problem).x
    assert (np.abs(problem.A @ exact - problem.upper) < 1e-9).any() or (
        np.abs(problem.A @ exact - problem.lower) < 1e-9).any()  # some row is active
    osqp = OsqpFormulation()
    solution = osqp.solve(problem)
    assert solution.status == "solved" and osqp.polished + osqp.refined == 1
    np.testing.assert_allclose(solution.x, exact, atol=1e-10)
    loose = OsqpFormulation(polish=False, eps_abs=1e-3, eps_rel=1e-3).solve(problem).x
    assert np.linalg.norm(loose - exact) > 1e3 * np.linalg.norm(solution.x - exact)  # the polish did it


def test_a_wrong_active_set_is_refused() -> None:
    """An iterate whose multipliers claim rows the optimum does not hold (or miss one it holds)
    gives None: the polished point is then infeasible or has a multiplier of the wrong sign."""
    problem = _problem(3)
    exact = formulations.create("daqp").solve(problem).x
    active = (np.abs(problem.A @ exact - problem.upper) < 1e-9) | (np.abs(problem.A @ exact - problem.lower) < 1e-9)
    y_none = np.zeros(problem.m)  # no row active: the unconstrained optimum, outside some row
    assert polished(problem, exact, y_none) is None
    y_wrong = np.where(active, 0.0, 1e3)  # every inactive row claimed at its upper bound
    assert polished(problem, exact, y_wrong) is None


def test_a_failed_polish_refines_admm_and_polishes_again(monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the first polish is refused, ADMM goes on to 1e-5 and the second polish is used; where
    that is refused too, the 1e-5 ADMM solution is (within ADMM's tolerance of the optimum)."""
    problem = _problem(1)
    exact = formulations.create("daqp").solve(problem).x
    calls: list[int] = []
    real = osqp_qp.polished

    def first_refused(*args: object) -> np.ndarray | None:
        calls.append(1)
        return None if len(calls) == 1 else real(*args)  # type: ignore[arg-type]

    monkeypatch.setattr(osqp_qp, "polished", first_refused)
    osqp = OsqpFormulation()
    solution = osqp.solve(problem)
    assert len(calls) == 2 and osqp.refined == 1 and osqp.polished == 0
    np.testing.assert_allclose(solution.x, exact, atol=1e-10)
    assert osqp.settings["eps_abs"] == 1e-3  # the loose tolerance is back for the next tick

    monkeypatch.setattr(osqp_qp, "polished", lambda *args: None)
    solution = OsqpFormulation().solve(problem)
    assert solution.status == "solved"
    assert 1e-12 < np.abs(solution.x - exact).max() < 1e-3
