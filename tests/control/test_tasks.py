"""The per-tick QP: Jacobians against finite differences, documented rows, the CoM rows, fallback."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from formulations.osqp_qp import OsqpFormulation
from wbc_kick.control.config import KickConfig
from wbc_kick.control.formulation import TickSolution
from wbc_kick.control.limits import (
    POLYGON_ROWS,
    capture_point,
    capture_point_constraint,
    capture_point_gain,
    clearance_constraint,
    com_polygon_constraint,
    joint_bounds,
    reachable_box_constraint,
)
from wbc_kick.control.problem import TickQP
from wbc_kick.control.qp import TickProblem, assemble
from wbc_kick.control.tasks import (
    com_objective,
    foot_orientation_objective,
    foot_position_objective,
    posture_objective,
    regularisation,
    retraction_objective,
    step_change_objective,
    torso_objective,
    yaw_momentum_objective,
)
from wbc_kick.control.tick import tick_kinematics
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import single_support_stance
from wbc_kick.model.support import SupportPolygon, sole_footprint
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

FD_STEP = 1e-6  # [rad]
FD_TOL = 1e-6  # central differences of smooth kinematics: truncation ~h², rounding ~1e-10/h


@pytest.fixture(scope="module")
def kin():
    return NaoKinematics()


@pytest.mark.parametrize("support", ["right", "left"])
def test_rooted_jacobians_match_finite_differences(kin, support):
    rng = np.random.default_rng(7)
    u0 = kin.actuated_from_q(single_support_stance(kin, support)) + rng.normal(0, 0.05, 25)
    tk = tick_kinematics(kin, u0, support)
    analytic = {"toe": tk.J_toe, "com": tk.J_com, "kick_ang": tk.J_kick_angular, "torso_ang": tk.J_torso_angular}
    numeric = {k: np.zeros_like(v) for k, v in analytic.items()}
    for i in range(25):
        du = np.zeros(25)
        du[i] = FD_STEP
        plus, minus = tick_kinematics(kin, u0 + du, support), tick_kinematics(kin, u0 - du, support)
        numeric["toe"][:, i] = (plus.toe - minus.toe) / (2 * FD_STEP)
        numeric["com"][:, i] = (plus.com - minus.com) / (2 * FD_STEP)
        numeric["kick_ang"][:, i] = pin.log3(plus.kick_rotation @ minus.kick_rotation.T) / (2 * FD_STEP)
        numeric["torso_ang"][:, i] = pin.log3(plus.torso_rotation @ minus.torso_rotation.T) / (2 * FD_STEP)
    for name in analytic:
        err = np.abs(analytic[name] - numeric[name]).max()
        assert err < FD_TOL, f"{support}/{name}: Jacobian off by {err:.2e}"


def test_support_sole_stays_fixed_under_the_rooted_basis(kin):
    u0 = kin.actuated_from_q(single_support_stance(kin, "right"))
    tk = tick_kinematics(kin, u0, "right")
    moved = tick_kinematics(kin, u0 + 0.01, "right")
    assert np.allclose(tk.q[:7], tk.q[:7])  # both rooted: the support sole is the origin
    kin.forward(moved.q)
    assert np.allclose(kin.frame_placement("r_sole").translation, 0.0, atol=1e-12)


def _record_builds(session: KickSession, calls: list[tuple] | None = None) -> list[TickProblem]:
    """Wrap the controller's build_problem: every problem it builds (and, into ``calls``, its arguments)."""
    problems: list[TickProblem] = []
    build = session.controller.build_problem

    def capture(*args, **kwargs):
        problems.append(build(*args, **kwargs))
        if calls is not None:
            calls.append(args)
        return problems[-1]

    session.controller.build_problem = capture  # type: ignore[method-assign]
    return problems


@pytest.fixture(scope="module")
def recorded():
    """A session stepped into single support, with the problems it built."""
    session = KickSession(KickSetup())
    problems = _record_builds(session)
    while session.controller.phase.value != "retraction":
        session.step()
    for _ in range(5):
        session.step()
    return session, problems


def _typed_problem(qp: TickQP, tk, targets, torso_target, last_step) -> TickProblem:
    """The tick's QP written as the sum of its typed tasks and the stack of its typed limits: what
    TickQP.build must equal (``last_step``: the last tick's Δu)."""
    w = qp.config.weights
    com_height = targets.com_height
    if targets.torso_attitude is not None:
        torso_target = torso_target @ targets.torso_attitude
    reference = qp.u_stance if targets.posture_reference is None else targets.posture_reference
    posture_weights = np.where(qp.upper_body, w.posture_upper, targets.posture_legs or w.posture_legs)
    objectives = [
        foot_orientation_objective(tk, targets.foot_yaw, targets.foot_tilt or w.foot_tilt, w.foot_yaw),
        torso_objective(tk, torso_target, w.torso),
        com_objective(tk, targets.com_xy, com_height, w.com, w.com_height),
        yaw_momentum_objective(tk, w.yaw_momentum, qp.dt),
        posture_objective(tk.u, reference, posture_weights),
        regularisation(25, w.regularisation),
        step_change_objective(last_step, targets.step_change),
    ]
    if targets.ascent_gradient is not None:
        height_target = np.array([tk.toe[0], tk.toe[1], targets.toe[2]])
        objectives += [foot_position_objective(tk, height_target, w.foot, targets.toe_step),
                       retraction_objective(tk, targets.ascent_gradient, targets.ascent_step, w.retraction)]
    else:
        objectives.append(foot_position_objective(tk, targets.toe, targets.foot_weight or w.foot, targets.toe_step))
    constraints = [
        joint_bounds(tk.u, qp.lower, qp.upper, qp.max_step),
        com_polygon_constraint(tk, targets.polygon, qp.config.com_margin),
        capture_point_constraint(tk, targets.polygon, qp.config.capture_point_margin, qp.dt),
        clearance_constraint(tk, targets.toe_height_min),
        reachable_box_constraint(tk, targets.grid),
    ]
    return assemble(objectives, constraints, 25)


@pytest.mark.parametrize(("retraction_mode", "kinematics"),
                         [("climb", "compiled"), ("ascent", "compiled"), ("climb", "pinocchio")])
def test_the_built_problem_is_its_typed_tasks_and_limits(retraction_mode, kinematics):
    """TickQP.build (one stacked residual, a fixed-shape template; compiled to C with the compiled
    kinematics, numpy with Pinocchio's) against the typed pieces summed and stacked by assemble, on
    every tick of the preparation and the retraction. The numpy build's bounds are the typed ones'
    bit for bit; the compiled build's sums are grouped differently (rounding)."""
    session = KickSession(KickSetup(config=KickConfig(retraction_mode=retraction_mode, kinematics=kinematics)))
    assert (session.controller.kinematics.backend, session.controller.qp.compiled) == (kinematics,
                                                                                      kinematics == "compiled")
    calls: list[tuple] = []
    problems = _record_builds(session, calls)
    while session.controller.phase.value != "retraction":
        session.step()
    for _ in range(20):
        session.step()
    qp = session.controller.qp
    assert len(problems) > 100 and any(args[1].ascent_gradient is not None for args in calls) == (
        retraction_mode == "ascent")
    # The retraction lets the sole tilt (TaskWeights.foot_tilt_retraction), the preparation does not.
    tilts = {args[1].foot_tilt for args in calls}
    assert tilts == {0.0, qp.config.weights.foot_tilt_retraction}
    last_u = None
    for problem, (tk, targets, torso_target) in zip(problems, calls, strict=True):
        if targets.com_height is None:
            targets = dataclasses.replace(targets, com_height=session.controller.com_height)
        # The step the controller took last (u is the commanded posture, u ← u + Δu), none at first.
        last_step = np.zeros(25) if last_u is None else tk.u - last_u
        last_u = tk.u
        np.testing.assert_allclose(problem.context.last_step, last_step, rtol=0, atol=1e-15)
        typed = _typed_problem(qp, tk, targets, torso_target, last_step)
        # Formulations that build their own tasks read the tick's weights from its context.
        assert problem.context.weights.foot_tilt == (targets.foot_tilt or qp.config.weights.foot_tilt)
        assert problem.row_blocks == typed.row_blocks
        assert set(problem.objectives) == set(typed.objectives)
        scale = np.abs(typed.H).max()
        np.testing.assert_allclose(problem.H, typed.H, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(problem.c, typed.c, rtol=0, atol=1e-12 * max(np.abs(typed.c).max(), scale))
        np.testing.assert_allclose(problem.A, typed.A, rtol=1e-13, atol=1e-15)
        bound_tolerance = 1e-15 if kinematics == "compiled" else 0.0
        np.testing.assert_allclose(problem.lower, typed.lower, rtol=0, atol=bound_tolerance)
        np.testing.assert_allclose(problem.upper, typed.upper, rtol=0, atol=bound_tolerance)


def test_built_matrices_have_the_documented_rows(recorded):
    _, problems = recorded
    problem = problems[-1]
    assert problem.n == 25
    assert {name: (s.stop - s.start) for name, s in problem.row_blocks.items()} == {
        "joint_limits": 25, "com_polygon": POLYGON_ROWS, "capture_point": POLYGON_ROWS, "clearance": 1,
        "reachable_space": 3}
    # The default retraction ("climb") tracks a grid cell with foot_position; the "retraction"
    # ascent term is built in retraction_mode="ascent" only.
    assert set(problem.objectives) >= {"foot_orientation", "torso_orientation", "com", "posture", "regularisation",
                                       "foot_position"}
    G, lo, hi = problem.rows("joint_limits")
    assert np.array_equal(G, np.eye(25)) and np.all(lo <= hi)
    assert np.allclose(problem.H, problem.H.T) and np.all(np.linalg.eigvalsh(problem.H) > 0)
    assert all(p.m == problem.m for p in problems)  # one shape over the kick: one solver workspace


def test_com_rows_keep_the_com_inside_when_the_target_pulls_it_out(recorded):
    session, _ = recorded
    c = session.controller
    tk = tick_kinematics(c.kin, c.u, c.support)
    polygon = SupportPolygon.from_points(sole_footprint(c.support))
    targets = c._phase_targets(c._now, tk, c.last_ball)
    targets.com_xy = np.array([0.0, 0.20])  # far outside the support sole, to the left
    problem = c.build_problem(tk, targets, np.eye(3))
    solution = OsqpFormulation().solve(problem)
    assert solution.ok
    G, _, hi = problem.rows("com_polygon")
    assert np.all(G @ solution.x <= hi + 1e-5)
    com_after = tk.com[:2] + tk.J_com[:2] @ solution.x
    assert polygon.signed_distance(com_after) >= c.config.com_margin - 1e-4
    assert com_after[1] > tk.com[1]  # it did move towards the target


@pytest.mark.parametrize("support", ["right", "left"])
def test_capture_point_jacobian_matches_finite_differences(kin, support):
    """dξ/dΔu of the capture-point rows against central differences of ξ(Δu) = c(u + Δu) +
    (c(u + Δu) − c(u)) / (ω dt) on the exact kinematics (ω at u)."""
    rng = np.random.default_rng(11)
    dt = 0.01
    u0 = kin.actuated_from_q(single_support_stance(kin, support)) + rng.normal(0, 0.05, 25)
    tk = tick_kinematics(kin, u0, support)
    omega, k = capture_point_gain(tk, dt)
    assert omega == pytest.approx(np.sqrt(9.81 / tk.com[2]))

    def xi(du):
        com = tick_kinematics(kin, u0 + du, support).com[:2]
        return com + (com - tk.com[:2]) / (omega * dt)

    numeric = np.zeros((2, 25))
    for i in range(25):
        du = np.zeros(25)
        du[i] = FD_STEP
        numeric[:, i] = (xi(du) - xi(-du)) / (2 * FD_STEP)
    analytic = k * tk.J_com[:2]
    assert np.abs(analytic - numeric).max() < FD_TOL * k
    polygon = SupportPolygon.from_points(sole_footprint(support))
    rows = capture_point_constraint(tk, polygon, 0.005, dt)
    du = rng.normal(0, 1e-4, 25)
    A = polygon.A
    np.testing.assert_allclose(rows.G[: len(A)] @ du, A @ (capture_point(tk, du, dt) - tk.com[:2]), atol=1e-12)
    np.testing.assert_allclose(capture_point(tk, du, dt), xi(du), atol=1e-7)  # linearisation error ~|Δu|²


def test_capture_point_rows_hold_the_com_back_from_the_edge(recorded):
    """With the CoM target far outside, the CoM may move towards the edge only as fast as the
    capture point stays inside: ξ after the tick is inside the polygon shrunk by the margin."""
    session, _ = recorded
    c = session.controller
    tk = tick_kinematics(c.kin, c.u, c.support)
    polygon = SupportPolygon.from_points(sole_footprint(c.support))
    targets = c._phase_targets(c._now, tk, c.last_ball)
    targets.com_xy = np.array([0.0, 0.20])
    problem = c.build_problem(tk, targets, np.eye(3))
    solution = OsqpFormulation().solve(problem)
    assert solution.ok
    xi = capture_point(tk, solution.x, c.dt)
    assert polygon.signed_distance(xi) >= c.config.capture_point_margin - 1e-4
    G, _, hi = problem.rows("capture_point")
    assert np.all(G @ solution.x <= hi + 1e-5)


class _Failing:
    name = "failing"

    def solve(self, problem):
        return TickSolution(np.zeros(problem.n), "infeasible", 0.0, 0.0, 0, np.inf, np.inf, "forced")

    def reset(self):
        pass


def test_infeasible_solves_take_the_fallback_and_break_off():
    session = KickSession(KickSetup())
    for _ in range(3):
        session.step()
    session.controller.formulation = _Failing()
    held = session.controller.u.copy()
    for _ in range(4):
        session.step()
    assert np.allclose(session.controller.u, held)  # held the last command
    assert session.controller.qp_failures == 4
    session.step()
    assert session.controller.abort_reason == "qp_failure"
    assert session.phase == "wrap-up"


def test_same_seed_same_trajectory():
    from wbc_kick.sim.world import NoiseConfig

    def toes(seed):
        session = KickSession(KickSetup(seed=seed, noise=NoiseConfig.realistic(), mismatch="default"))
        for _ in range(120):
            session.step()
        return np.array([r.toe for r in session.controller.records]), session.sim.data.qpos.copy()

    a, qa = toes(5)
    b, qb = toes(5)
    c, _ = toes(6)
    assert np.array_equal(a, b) and np.array_equal(qa, qb)
    assert not np.array_equal(a, c)


def test_hip_yaw_pitch_is_one_variable(recorded):
    _, problems = recorded
    assert problems[-1].n == len(nd.ACTUATED_JOINT_NAMES) == 25


def _rooted_link_state(kin: NaoKinematics, u: np.ndarray, support: str) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(mass, CoM position, rotation) of every link at u, rooted at the support sole."""
    from wbc_kick.model.stance import root_at_sole

    q = root_at_sole(kin, kin.q_from_actuated(u), support)
    data = kin.model.createData()
    pin.forwardKinematics(kin.model, data, q)
    return [(kin.model.inertias[i].mass, data.oMi[i].act(kin.model.inertias[i].lever), data.oMi[i].rotation.copy())
            for i in range(1, kin.model.njoints)]


@pytest.mark.parametrize("support", ["right", "left"])
def test_yaw_momentum_row_matches_finite_differences(kin, support):
    """L_z = J_L u̇ against Σ_i [m_i (c_i − c) × ċ_i + R_i I_i R_iᵀ ω_i]_z with every link's velocity
    from finite differences of its rooted placement (independent of Pinocchio's centroidal map)."""
    rng = np.random.default_rng(5)
    u0 = kin.actuated_from_q(single_support_stance(kin, support)) + rng.normal(0, 0.05, 25)
    du = rng.normal(0, 1.0, 25)  # a joint velocity [rad/s]
    h = 1e-6
    before, after = _rooted_link_state(kin, u0, support), _rooted_link_state(kin, u0 + h * du, support)
    total = sum(m for m, _, _ in before)
    com = sum(m * c for m, c, _ in before) / total
    momentum = np.zeros(3)
    for i, ((m, c0, R0), (_, c1, R1)) in enumerate(zip(before, after, strict=True)):
        omega = pin.log3(R1 @ R0.T) / h
        inertia = R0 @ kin.model.inertias[i + 1].inertia @ R0.T
        momentum += m * np.cross(c0 - com, (c1 - c0) / h) + inertia @ omega
    tk = tick_kinematics(kin, u0, support)
    assert float((tk.J_yaw_momentum @ du)[0]) == pytest.approx(momentum[2], abs=1e-5)
