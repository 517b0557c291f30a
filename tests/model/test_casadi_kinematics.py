"""The CasADi transcription of the NAO tree against Pinocchio (wbc_kick.control.tick.tick_kinematics)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from wbc_kick.control.tick import tick_kinematics
from wbc_kick.model import nao_data as nd
from wbc_kick.model.casadi_kinematics import CasadiKinematics
from wbc_kick.model.kinematics import NaoKinematics

CONFIGURATIONS = 24
POSITION_TOL = 1e-9  # [m]
ROTATION_TOL = 1e-9


@pytest.fixture(scope="module")
def casadi_kin() -> CasadiKinematics:
    return CasadiKinematics(NaoKinematics())


def _random_u(kin: NaoKinematics, rng: np.random.Generator) -> np.ndarray:
    return kin.actuated_from_q(kin.random_configuration(rng))


@pytest.mark.parametrize("support", ["left", "right"])
def test_matches_pinocchio_on_random_configurations(casadi_kin: CasadiKinematics, support: str) -> None:
    kin = casadi_kin.kin
    rng = np.random.default_rng(20240 + len(support))
    for _ in range(CONFIGURATIONS):
        u = _random_u(kin, rng)
        assert np.all(u >= kin.actuated_from_q(kin.model.lowerPositionLimit))
        assert np.all(u <= kin.actuated_from_q(kin.model.upperPositionLimit))
        expected = tick_kinematics(kin, u, support)
        got = casadi_kin.evaluate(u, support)
        np.testing.assert_allclose(got["toe"], expected.toe, rtol=0, atol=POSITION_TOL)
        np.testing.assert_allclose(got["kick_sole"], expected.kick_sole, rtol=0, atol=POSITION_TOL)
        np.testing.assert_allclose(got["com"], expected.com, rtol=0, atol=POSITION_TOL)
        np.testing.assert_allclose(got["kick_rotation"], expected.kick_rotation, rtol=0, atol=ROTATION_TOL)
        np.testing.assert_allclose(got["torso_rotation"], expected.torso_rotation, rtol=0, atol=ROTATION_TOL)


@pytest.mark.parametrize("support", ["left", "right"])
def test_jacobians_match_the_rooted_task_jacobians(casadi_kin: CasadiKinematics, support: str) -> None:
    """d toe/du and d com/du of the SX tree = the QP's base-eliminated J B (HipYawPitch shared)."""
    kin = casadi_kin.kin
    u_sym = ca.SX.sym("u", casadi_kin.n)
    rooted = casadi_kin.rooted(u_sym, support)
    jac = ca.Function("task_jacobians", [u_sym], [ca.jacobian(rooted.toe, u_sym), ca.jacobian(rooted.com, u_sym)])
    rng = np.random.default_rng(7)
    for _ in range(4):
        u = _random_u(kin, rng)
        expected = tick_kinematics(kin, u, support)
        J_toe, J_com = (np.asarray(v) for v in jac(u))
        np.testing.assert_allclose(J_toe, expected.J_toe, rtol=0, atol=1e-9)
        np.testing.assert_allclose(J_com, expected.J_com, rtol=0, atol=1e-9)


def test_support_sole_is_the_origin_and_the_hip_pair_is_one_coordinate(casadi_kin: CasadiKinematics) -> None:
    kin = casadi_kin.kin
    u = _random_u(kin, np.random.default_rng(3))
    u_sym = ca.SX.sym("u", casadi_kin.n)
    joints = casadi_kin.placements(u_sym)
    R_s, p_s = casadi_kin.frame(joints, "r_sole")
    # In the torso frame the sole is where Pinocchio puts it with the base at identity.
    kin.forward(kin.q_from_actuated(u))
    sole = kin.frame_placement("r_sole")
    R, p = ca.Function("sole", [u_sym], [R_s, p_s])(u)
    np.testing.assert_allclose(np.asarray(R), sole.rotation, atol=1e-12)
    np.testing.assert_allclose(np.asarray(p).ravel(), sole.translation, atol=1e-12)
    # Moving the one hip coordinate moves both legs: the left toe rooted at the right sole changes.
    hip = nd.ACTUATED_JOINT_NAMES.index(nd.COUPLING_MASTER)
    u2 = u.copy()
    u2[hip] += 0.05
    moved = casadi_kin.evaluate(u2, "right")["toe"] - casadi_kin.evaluate(u, "right")["toe"]
    np.testing.assert_allclose(moved, tick_kinematics(kin, u2, "right").toe - tick_kinematics(kin, u, "right").toe,
                               atol=1e-9)
    assert np.linalg.norm(moved) > 1e-3


def test_unknown_support_is_rejected(casadi_kin: CasadiKinematics) -> None:
    from wbc_kick.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="foot"):
        casadi_kin.rooted(ca.SX.sym("u", casadi_kin.n), "middle")
