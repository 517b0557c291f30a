"""The contract every registered formulation keeps, on the same recorded tick problems.

In the style of qpsolvers' per-solver tests: one test body over ``formulations.names()``, a
tolerance table per formulation, and messages that name the formulation and the tick. The tick
problems are recorded once per module from short closed-loop kicks with the default formulation
(ticks of preparation, retraction and execution); the reference optimum of each is computed
independently with SciPy's SLSQP, and the reference progress of the toe with OSQP (the default
formulation) on the same problems.

Every formulation, QP or not, must do the tick's job: on the recorded ticks its Δu moves the toe
towards the tick's toe target (the linearised toe error ‖e − J_toe Δu‖ < ‖e‖), and outside
retraction (where the grid formulation tracks p_r instead of the hill-climbed cell) by at least
``progress_factor`` of the reference progress. A name without a row in :data:`TOLERANCES` gets the
strict :data:`DEFAULT_TOLERANCE`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from scipy.optimize import LinearConstraint, minimize

import formulations
from wbc_kick.control.formulation import STATUSES, Formulation, TickSolution
from wbc_kick.control.limits import INF
from wbc_kick.control.qp import TickProblem
from wbc_kick.errors import FormulationUnavailableError, UnknownNameError
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

#: The closed-loop kicks the problems come from (default set-up, and a turned kick).
SCENARIOS = (KickSetup(), KickSetup(direction_deg=-30.0))
#: Ticks kept per scenario and phase (evenly spread over the phase, in tick order).
TICKS_PER_PHASE = {"preparation": 5, "retraction": 10, "execution": 5, "wrap-up": 3}
#: A kick is stepped at most this long [ticks] (recording stops in wrap-up).
MAX_TICKS = 400


@dataclass(frozen=True)
class Tolerance:
    """What a formulation must meet on every recorded tick.

    Attributes:
        joint_limits: largest violation of the joint position/velocity rows [rad].
        com_polygon: largest violation of the CoM support-polygon rows [m].
        cost_gap: largest ½xᵀHx + cᵀx above the reference optimum; None where the formulation
            solves another problem than the QP (not compared).
        determinism: largest difference [rad] between two replays of the same ticks (after reset);
            rounding only (SIMD kernels may sum in an address-dependent order).
        enforces_constraints: the QP's rows are constraints of this formulation (an infeasible
            tick must then fail; otherwise its violation must be reported).
        max_failures: ticks allowed to end without status "solved".
        progress_factor: outside retraction, the least share of the reference (OSQP) toe progress
            the formulation's Δu must make on every tick with reference progress.
        progress_misses: ticks allowed where the toe error does not shrink though the reference's does.
    """

    joint_limits: float = 1e-7
    com_polygon: float = 1e-7
    cost_gap: float | None = 1e-9
    determinism: float = 1e-12
    enforces_constraints: bool = True
    max_failures: int = 0
    progress_factor: float = 0.9
    progress_misses: int = 0


TOLERANCES: dict[str, Tolerance] = {
    # First-order/interior methods stop at their tolerances: rows met to ~eps, the cost to ~eps
    # (H has weak directions, λ_min ≈ 5e-4, where a small cost difference is a large Δx).
    "osqp": Tolerance(joint_limits=5e-5, com_polygon=5e-5, cost_gap=1e-5),
    "osqp-admm": Tolerance(joint_limits=5e-5, com_polygon=5e-5, cost_gap=1e-5),
    # ProxQP differs between replays by up to ~1e-13 rad (seen), amplified by its iterations; its
    # cost stops up to 6e-5 above the optimum on retraction ticks (seen).
    "qpsolvers-proxqp": Tolerance(joint_limits=1e-6, com_polygon=1e-6, cost_gap=1e-4, determinism=1e-9),
    "qpsolvers-daqp": Tolerance(),
    "qpsolvers-quadprog": Tolerance(),
    "qpsolvers-clarabel": Tolerance(joint_limits=1e-7, com_polygon=1e-7, cost_gap=5e-8),
    "daqp": Tolerance(),
    # DLS: joint rows by clipping; the CoM rows are not enforced, only bounded by the tasks. The
    # uniform scaling into the joint step keeps the direction and cuts the length (3.2 of the
    # reference's 17.6 mm; in execution 0.028 of 0.60 mm = 0.047 seen once the arms swing against
    # the kicking leg (yaw-momentum term): the slowest joint's step scales the whole move);
    # clipping at the joint limits turns the move: near the back of the grid in retraction, and on
    # ticks of < 0.3 mm reference progress, the toe moves away from its target (5 of 14 ticks seen).
    "grid": Tolerance(joint_limits=1e-12, com_polygon=0.01, cost_gap=None, enforces_constraints=False,
                      progress_factor=0.03, progress_misses=5),
    # Nonlinear versions of the tick (their own problem): rows met to solver tolerance, cost not compared.
    # Its toe moves by the exact kinematics; the linearised progress is ≥ 0.72 of the reference (seen),
    # but 0.39 on an execution tick of 0.13 mm reference progress, the toe at its target (session 20).
    "casadi": Tolerance(joint_limits=1e-6, com_polygon=1e-4, cost_gap=None, determinism=1e-9, progress_factor=0.3),
    # PlaCo weighs its own soft tasks (no yaw-momentum term): in wrap-up, with the legs drawn to a
    # grid cell's stage-1 posture, its toe moved 0.48 of the reference's 2.68 mm (0.18, seen once).
    "placo": Tolerance(joint_limits=1e-6, com_polygon=1e-3, cost_gap=None, determinism=1e-9,
                       enforces_constraints=False, progress_factor=0.15),
}
#: What a formulation without a row must meet: the strict defaults.
DEFAULT_TOLERANCE = Tolerance()
#: Reference toe progress [m] below which a tick does not count for the progress check (the toe is
#: at its target, moving under 1 cm/s; the tick's job is then the other tasks). At 0.05 mm, casadi's
#: exact-kinematics step made 0.013 of a wrap-up tick's 0.057 mm (session 16's recorded kick).
MIN_PROGRESS = 1e-4


# ------------------------------------------------------------------ recorded problems


def _record(setup: KickSetup) -> list[tuple[str, TickProblem]]:
    """(phase, problem) of every tick of one kick up to its wrap-up, solved by the default formulation."""
    session = KickSession(setup)
    controller = session.controller
    solve = controller.formulation.solve
    recorded: list[tuple[str, TickProblem]] = []

    def recording_solve(problem: TickProblem) -> TickSolution:
        recorded.append((controller.phase.value, problem))
        return solve(problem)

    controller.formulation.solve = recording_solve  # type: ignore[method-assign]
    wrap_up_ticks = 0
    for _ in range(MAX_TICKS):
        if session.finished or wrap_up_ticks > 2 * TICKS_PER_PHASE["wrap-up"]:
            break
        session.step()
        wrap_up_ticks += controller.phase.value in ("wrap-up", "done")
    return recorded


def _pick(recorded: list[tuple[str, TickProblem]]) -> list[tuple[str, TickProblem]]:
    """Up to ``TICKS_PER_PHASE`` ticks per phase, evenly spread, in tick order."""
    chosen: list[int] = []
    for phase, count in TICKS_PER_PHASE.items():
        indices = [i for i, (p, _) in enumerate(recorded) if p == phase]
        if indices:
            spread = np.linspace(0, len(indices) - 1, min(count, len(indices))).round().astype(int)
            chosen.extend(indices[k] for k in sorted(set(spread.tolist())))
    return [recorded[i] for i in sorted(chosen)]


def _reference_cost(problem: TickProblem) -> float:
    """The QP's optimum by SLSQP (independent of every formulation); NaN if SLSQP does not converge."""
    finite = (problem.lower > -INF) | (problem.upper < INF)
    rows = LinearConstraint(problem.A[finite], np.where(problem.lower[finite] > -INF, problem.lower[finite], -np.inf),
                            np.where(problem.upper[finite] < INF, problem.upper[finite], np.inf))
    result = minimize(problem.cost, np.zeros(problem.n), jac=lambda x: problem.H @ x + problem.c, method="SLSQP",
                      constraints=[rows], options={"ftol": 1e-15, "maxiter": 500})
    ok = result.success and problem.violation(result.x) <= 1e-10
    return float(problem.cost(result.x)) if ok else math.nan


@dataclass(frozen=True)
class Scenario:
    """The recorded ticks, one group per kick (a formulation is reset between groups)."""

    kicks: tuple[tuple[tuple[str, TickProblem], ...], ...]
    reference_costs: dict[int, float]
    reference_progress: dict[int, float]

    @property
    def ticks(self) -> list[tuple[str, TickProblem]]:
        return [tick for kick in self.kicks for tick in kick]


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    kicks = tuple(tuple(_pick(_record(setup))) for setup in SCENARIOS)
    costs = {id(problem): _reference_cost(problem) for kick in kicks for _, problem in kick}
    reference = formulations.create("osqp")
    progress: dict[int, float] = {}
    for kick in kicks:
        reference.reset()
        for _, problem in kick:
            solution = reference.solve(problem)
            progress[id(problem)] = toe_progress(problem, solution.x) if solution.ok else math.nan
    return Scenario(kicks, costs, progress)


def toe_progress(problem: TickProblem, x: np.ndarray) -> float:
    """How much Δu = ``x`` shortens the toe's distance to the tick's toe target [m] (linearised:
    ‖e‖ − ‖e − J_toe x‖, e = target − toe); NaN without a context or a finite target."""
    context = problem.context
    if context is None or not np.all(np.isfinite(context.toe_target)):
        return math.nan
    error = np.asarray(context.toe_target, dtype=float) - context.kinematics.toe
    return float(np.linalg.norm(error) - np.linalg.norm(error - context.kinematics.J_toe @ x))


def _create(name: str) -> Formulation:
    """A registered formulation; one that cannot be created fails the test (its dependencies are
    hard dependencies of the package)."""
    try:
        return formulations.create(name)
    except FormulationUnavailableError as exc:
        pytest.fail(f"registered formulation {name!r} is unavailable: {exc}")


def _replay(formulation: Formulation, scenario: Scenario) -> list[TickSolution]:
    """Solve every recorded tick in order, resetting between kicks (as the controller does)."""
    solutions: list[TickSolution] = []
    for kick in scenario.kicks:
        formulation.reset()
        solutions.extend(formulation.solve(problem) for _, problem in kick)
    return solutions


# ------------------------------------------------------------------ tests


def test_recorded_ticks_cover_the_kick_phases(scenario: Scenario) -> None:
    phases = [phase for phase, _ in scenario.ticks]
    assert len(phases) >= 24, f"only {len(phases)} ticks recorded: {phases}"
    for phase in ("preparation", "retraction", "execution"):
        assert phase in phases, f"no {phase} tick recorded (phases: {sorted(set(phases))})"
    valid = [c for c in scenario.reference_costs.values() if math.isfinite(c)]
    assert len(valid) >= 0.9 * len(phases), "SLSQP reference failed on more than 10 % of the ticks"


def check_contract(formulation: Formulation, tol: Tolerance, scenario: Scenario) -> None:
    """Replay the recorded ticks twice through ``formulation`` and assert the contract ``tol``
    (raises AssertionError naming the formulation and the tick)."""
    name = formulation.name
    first = _replay(formulation, scenario)
    second = _replay(formulation, scenario)
    failures = []
    misses = []
    for k, ((phase, problem), a, b) in enumerate(zip(scenario.ticks, first, second, strict=True)):
        where = f"{name}, tick {k} ({phase})"
        assert a.status in STATUSES, f"{where}: unknown status {a.status!r}"
        assert a.x.shape == (problem.n,) and np.all(np.isfinite(a.x)), f"{where}: non-finite command"
        assert a.build_time_s >= 0 and a.solve_time_s >= 0, f"{where}: negative timing"
        assert a.iterations is None or a.iterations >= 0, f"{where}: negative iteration count {a.iterations}"
        if not a.ok:
            failures.append(f"tick {k} ({phase}): {a.status} {a.message}")
            continue
        joint = problem.block_violation(a.x, "joint_limits")
        assert joint <= tol.joint_limits, f"{where}: joint-limit violation {joint:.3g} rad > {tol.joint_limits:g}"
        com = problem.block_violation(a.x, "com_polygon")
        assert com <= tol.com_polygon, f"{where}: CoM-polygon violation {com:.3g} m > {tol.com_polygon:g}"
        assert a.constraint_violation == pytest.approx(problem.violation(a.x), abs=1e-12), \
            f"{where}: reported violation {a.constraint_violation:.3g} is not the recomputed one"
        difference = float(np.max(np.abs(a.x - b.x)))
        assert difference <= tol.determinism, f"{where}: replay differs by {difference:.3g} rad"
        reference = scenario.reference_costs[id(problem)]
        if tol.cost_gap is not None and math.isfinite(reference):
            gap = problem.cost(a.x) - reference
            assert gap <= tol.cost_gap, f"{where}: cost {gap:.3g} above the optimum (allowed {tol.cost_gap:g})"
        wanted = scenario.reference_progress[id(problem)]
        if math.isfinite(wanted) and wanted > MIN_PROGRESS:
            made = toe_progress(problem, a.x)
            if made <= 0.0:
                misses.append(f"tick {k} ({phase}): toe error grows by {-made * 1e3:.3g} mm "
                              f"(reference shrinks it by {wanted * 1e3:.3g} mm)")
            elif phase != "retraction":
                assert made >= tol.progress_factor * wanted, \
                    (f"{where}: toe progress {made * 1e3:.3g} mm < {tol.progress_factor:g} × the reference "
                     f"{wanted * 1e3:.3g} mm")
    assert len(failures) <= tol.max_failures, f"{name}: {len(failures)} failed ticks: {failures[:5]}"
    assert len(misses) <= tol.progress_misses, f"{name}: the toe does not move towards its target: {misses[:5]}"
    progressed = [p for p in scenario.reference_progress.values() if math.isfinite(p) and p > MIN_PROGRESS]
    assert len(progressed) >= 10, "too few recorded ticks move the toe to check progress"


@pytest.mark.parametrize("name", formulations.names())
def test_formulation_contract(name: str, scenario: Scenario) -> None:
    formulation = _create(name)
    assert formulation.name == name, f"{name}: instance calls itself {formulation.name!r}"
    check_contract(formulation, TOLERANCES.get(name, DEFAULT_TOLERANCE), scenario)


class _IgnoresTheCost:
    """A fake formulation that keeps every row but ignores H and c: Δu = 0 (``mode="zero"``) or the
    feasible point nearest a fixed arbitrary Δu (``mode="feasible"``, by OSQP)."""

    def __init__(self, mode: str) -> None:
        self.name = f"fake-{mode}"
        self.mode = mode
        self._osqp = formulations.create("osqp", eps_abs=1e-9, eps_rel=1e-9)

    def reset(self) -> None:
        self._osqp.reset()

    def solve(self, problem: TickProblem) -> TickSolution:
        if self.mode == "zero":  # Δu = 0, moved just inside the joint rows where u sits on a bound
            rows = problem.row_blocks["joint_limits"]
            x = np.clip(np.zeros(problem.n), problem.lower[rows], problem.upper[rows])
            return TickSolution(x, "solved", 0.0, 0.0, None, problem.violation(x), problem.violation(x))
        arbitrary = 0.5 * problem.x_scale * np.cos(np.arange(problem.n))
        return self._osqp.solve(replace(problem, H=2.0 * np.eye(problem.n), c=-2.0 * arbitrary, context=None))


@pytest.mark.parametrize("mode", ["zero", "feasible"])
def test_a_formulation_that_ignores_the_cost_fails_the_contract(mode: str, scenario: Scenario) -> None:
    fake = _IgnoresTheCost(mode)
    loose = replace(DEFAULT_TOLERANCE, cost_gap=None, joint_limits=1e-6, com_polygon=1e-4)
    with pytest.raises(AssertionError, match="toe"):
        check_contract(fake, loose, scenario)
    with pytest.raises(AssertionError):  # and with the strict defaults of an unlisted name
        check_contract(fake, DEFAULT_TOLERANCE, scenario)


def test_an_unavailable_registered_formulation_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(formulations.REGISTRY, "broken", "formulations.no_such_module:create")
    with pytest.raises(pytest.fail.Exception, match="broken"):
        _create("broken")


def _toe_lifted(problem: TickProblem, height: float) -> TickProblem:
    """``problem`` with the toe required ``height`` [m] above where it is, in its rows and its context."""
    rows = problem.row_blocks["clearance"]
    lower = problem.lower.copy()
    lower[rows] = height
    context = problem.context
    if context is not None:
        context = replace(context, toe_height_min=float(context.kinematics.toe[2]) + height)
    return replace(problem, lower=lower, context=context)


@pytest.mark.parametrize("name", formulations.names())
def test_failing_tick_returns_a_status_and_the_next_tick_solves(name: str, scenario: Scenario) -> None:
    formulation = _create(name)
    tol = TOLERANCES.get(name, DEFAULT_TOLERANCE)
    phase, valid = next(t for t in scenario.ticks if t[0] == "retraction")
    assert formulation.solve(valid).ok, f"{name}: the {phase} tick does not solve"

    nan_cost = replace(valid, c=np.full(valid.n, np.nan), context=None)
    broken = formulation.solve(nan_cost)
    assert not broken.ok, f"{name}: a NaN cost vector gave status 'solved'"
    assert np.array_equal(broken.x, np.zeros(valid.n)), f"{name}: a failed tick must command Δu = 0"

    # The toe 1 m higher within one tick: no Δu within the joint steps reaches it.
    unreachable = _toe_lifted(valid, 1.0)
    result = formulation.solve(unreachable)
    if tol.enforces_constraints:
        assert result.status in ("infeasible", "max_iter", "error"), \
            f"{name}: an infeasible tick gave status {result.status!r}"
    else:
        assert result.constraint_violation >= 0.5, \
            f"{name}: the violated clearance row is reported as {result.constraint_violation:.3g} m"

    again = formulation.solve(valid)
    assert again.ok, f"{name}: after a failed tick the next valid tick gave {again.status!r} ({again.message})"


def test_unknown_formulation_name_lists_the_valid_names() -> None:
    with pytest.raises(UnknownNameError) as excinfo:
        formulations.create("no-such-solver")
    message = str(excinfo.value)
    assert "no-such-solver" in message
    for name in formulations.names():
        assert name in message, f"the error does not list {name!r}: {message}"


def test_unknown_daqp_setting_is_a_config_error() -> None:
    from wbc_kick.errors import ConfigError

    with pytest.raises(ConfigError, match="iter_limit"):
        formulations.create("daqp", iter_limt=10)


@pytest.mark.parametrize("name", ["qpsolvers-proxqp", "qpsolvers-clarabel"])
def test_missing_backend_is_unavailable_with_how_to_install(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    import qpsolvers
    backend = name.removeprefix("qpsolvers-")
    monkeypatch.setattr(qpsolvers, "available_solvers", [s for s in qpsolvers.available_solvers if s != backend])
    with pytest.raises(FormulationUnavailableError, match=f"pip install 'qpsolvers\\[{backend}\\]'"):
        formulations.create(name)
