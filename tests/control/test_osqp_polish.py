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
    osqp = OsqpFormulation(reuse_active_set=False)  # ADMM, not the active set grown from no row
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
    osqp = OsqpFormulation(reuse_active_set=False)
    solution = osqp.solve(problem)
    assert len(calls) == 2 and osqp.refined == 1 and osqp.polished == 0
    np.testing.assert_allclose(solution.x, exact, atol=1e-10)
    assert osqp.settings["eps_abs"] == 1e-3  # the loose tolerance is back for the next tick

    monkeypatch.setattr(osqp_qp, "polished", lambda *args: None)
    solution = OsqpFormulation(reuse_active_set=False).solve(problem)
    assert solution.status == "solved"
    assert 1e-12 < np.abs(solution.x - exact).max() < 1e-3


def _nearby(problem: TickProblem, seed: int, scale: float) -> TickProblem:
    """``problem`` with its linear term moved by ``scale`` (the next tick of a slowly changing QP)."""
    rng = np.random.default_rng(100 + seed)
    return TickProblem(problem.H, problem.c + scale * rng.normal(size=problem.n), problem.A, problem.lower,
                       problem.upper, problem.row_blocks, problem.objectives, problem.x_scale)


@pytest.mark.parametrize("seed", range(6))
def test_the_next_tick_is_solved_on_the_last_active_set_without_admm(seed: int) -> None:
    """A tick close to the last one is solved on the last tick's active set (``reused``, no ADMM:
    the polish counters stay), and the answer is daqp's exact optimum; with the reuse off, ADMM and
    its polish run on every tick and give the same optimum."""
    first, second = _problem(seed), _nearby(_problem(seed), seed, 1e-3)
    osqp, admm = OsqpFormulation(), formulations.create("osqp-admm")
    counts = []
    for problem in (first, second):
        exact = formulations.create("daqp").solve(problem).x
        np.testing.assert_allclose(osqp.solve(problem).x, exact, atol=1e-10)
        np.testing.assert_allclose(admm.solve(problem).x, exact, atol=1e-10)
        counts.append((osqp.reused, osqp.polished + osqp.refined))
    assert counts[1] == (counts[0][0] + 1, counts[0][1])  # the second tick: reused, no ADMM
    assert admm.reused == 0 and admm.polished + admm.refined == 2


def test_a_changed_active_set_is_corrected_or_left_to_admm() -> None:
    """A tick whose optimum holds three rows other than the last tick's: the last set alone is
    refused (None), and so are two corrections (each changes one row); three reach the exact optimum.
    A tick farther off, whose optimum the corrections do not reach, runs ADMM and its polish, and is
    exact too."""
    problem = _problem(3)
    osqp = OsqpFormulation()
    osqp.solve(problem)
    last = osqp._last
    assert last is not None
    moved = _nearby(problem, 3, 0.5)
    exact = formulations.create("daqp").solve(moved).x
    held = (np.abs(moved.A @ exact - moved.upper) < 1e-9) | (np.abs(moved.A @ exact - moved.lower) < 1e-9)
    assert int((held != last.active).sum()) == 3
    assert osqp_qp.optimum_on(moved, last.active, last.upper) is None
    assert osqp_qp.optimum_on(moved, last.active, last.upper, changes=2) is None
    found = osqp_qp.optimum_on(moved, last.active, last.upper, changes=3)
    assert found is not None and found.violation <= osqp_qp.POLISH_VIOLATION
    np.testing.assert_allclose(found.x, exact, atol=1e-10)

    problem = _problem(1)
    osqp = OsqpFormulation()
    osqp.solve(problem)
    assert (osqp.reused, osqp._solver) == (1, None)  # its first tick: from no active row, no ADMM
    far = _nearby(problem, 1, 20.0)  # six rows change, and the corrections wander: ten do not get there
    assert osqp_qp.optimum_on(far, osqp._last.active, osqp._last.upper, osqp_qp.ACTIVE_SET_CHANGES) is None
    np.testing.assert_allclose(osqp.solve(far).x, formulations.create("daqp").solve(far).x, atol=1e-10)
    assert osqp.reused == 1 and osqp.polished + osqp.refined == 1


@pytest.mark.parametrize("seed", range(6))
def test_the_first_tick_grows_its_active_set_from_no_row(seed: int) -> None:
    """A kick's first tick (no workspace yet) is solved on the active set the corrections grow from
    no active row where they reach the optimum within ACTIVE_SET_CHANGES, without setting ADMM up;
    where they do not (seeds 3 and 4: more rows change), ADMM is set up and runs. Both are exact."""
    problem = _problem(seed)
    osqp = OsqpFormulation()
    solution = osqp.solve(problem)
    np.testing.assert_allclose(solution.x, formulations.create("daqp").solve(problem).x, atol=1e-10)
    grown = osqp_qp.optimum_on(problem, np.zeros(problem.m, bool), np.zeros(problem.m, bool),
                               osqp_qp.ACTIVE_SET_CHANGES)
    if seed in (3, 4):
        assert grown is None and osqp.reused == 0 and osqp.setups == 1 and osqp.polished + osqp.refined == 1
    else:
        assert grown is not None and osqp.reused == 1 and osqp.setups == 0 and osqp._solver is None
