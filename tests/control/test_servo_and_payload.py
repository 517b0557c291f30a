"""The servo feed-forward (static torques of the one-leg stance) and the unmodelled payload."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from wbc_kick.control.config import KickConfig
from wbc_kick.control.feedforward import ServoFeedforward, single_support_torques
from wbc_kick.control.sources import HeldToeTarget
from wbc_kick.control.tick import tick_kinematics
from wbc_kick.errors import ConfigError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.stance import root_at_sole, single_support_stance
from wbc_kick.session.kick_session import KickSession, run_kick
from wbc_kick.session.setup import KickSetup
from wbc_kick.sim.mismatch import MismatchConfig, apply_mismatch, mismatch_preset
from wbc_kick.sim.world import Simulation

LEG_JOINTS = [n for n in nd.ACTUATED_JOINT_NAMES if n[1:].startswith(("Hip", "Knee", "Ankle"))]


def _one_leg_hold(config: KickConfig, until: float = 3.0) -> KickSession:
    # The one-leg stance itself is held (cell_posture off): near the stance toe the grid cell's
    # stage-1 posture (another posture, same toe) would keep the body moving towards it.
    session = KickSession(KickSetup(ball_xy=(0.6, 0.0), config=KickConfig(
        hold_retraction=True, servo_feedforward=config.servo_feedforward, cell_posture=False), vision="truth"),
        toe_source=HeldToeTarget())
    while session.time < until:
        session.step()
    return session


def test_static_torques_match_the_simulated_servos():
    """Pinocchio's one-leg static torques against MuJoCo's servo forces, standing still on the right
    foot; joints held by a joint limit (the support hip roll) are left out. Tolerance 0.2 N·m: the
    robot still sways a little and the sole's contact is soft."""
    session = _one_leg_hold(KickConfig())
    c, m, d = session.controller, session.sim.model, session.sim.data
    q = root_at_sole(c.kin, c.kin.q_from_naoqi(session.reading.joint_positions), c.support)
    torques = single_support_torques(c.kin, q, c.support)
    compared = 0
    for k, name in enumerate(nd.ACTUATED_JOINT_NAMES):
        if name not in LEG_JOINTS or name.endswith("HipYawPitch"):
            continue
        joint = m.joint(name)
        low, high = m.jnt_range[joint.id]
        if min(abs(d.qpos[joint.qposadr[0]] - low), abs(d.qpos[joint.qposadr[0]] - high)) < 0.02:
            continue
        force = d.actuator_force[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)]
        assert torques[k] == pytest.approx(force, abs=0.2), name
        compared += 1
    assert compared >= 8
    # The support knee carries the body: the largest of the compared torques.
    assert abs(torques[nd.ACTUATED_JOINT_NAMES.index("RKneePitch")]) > 0.5


def test_the_feedforward_removes_most_of_the_servo_sag():
    def sag(feedforward: bool) -> float:
        session = _one_leg_hold(KickConfig(servo_feedforward=feedforward))
        c = session.controller
        assert c.u is not None
        deflection = c.u - c.sensing.actuated(session.reading)
        legs = [nd.ACTUATED_JOINT_NAMES.index(n) for n in LEG_JOINTS if n != "RHipRoll"]  # at its limit
        return float(np.abs(deflection[legs]).mean())

    assert sag(True) < 0.2 * sag(False)


@pytest.mark.parametrize("support", ["left", "right"])
def test_static_torques_are_the_weight_times_the_rooted_com_jacobian(support):
    """Virtual work: with the support sole fixed, the static torques M g ∂c_z/∂u the feed-forward
    uses are Pinocchio's g(q) with the sole wrench taken out (:func:`single_support_torques`)."""
    kin = KickSession(KickSetup()).controller.kin
    rng = np.random.default_rng(3)
    stance = single_support_stance(kin, support)
    weight = ServoFeedforward(kin).weight
    for _ in range(3):
        tk = tick_kinematics(kin, kin.actuated_from_q(stance) + 0.05 * rng.standard_normal(25), support)
        torques = single_support_torques(kin, tk.q, support)
        assert np.abs(torques).max() > 1.0
        np.testing.assert_allclose(weight * tk.J_com[2], torques, atol=1e-12)


def test_feedforward_offset_without_load_is_zero_and_is_clipped():
    session = KickSession(KickSetup())
    kin = session.controller.kin
    feedforward = ServoFeedforward(kin)
    dz_du = tick_kinematics(kin, session.controller.u_stance, "right").J_com[2]
    np.testing.assert_array_equal(feedforward.offset(dz_du, 0.0), 0.0)
    full = feedforward.offset(dz_du, 1.0)
    np.testing.assert_allclose(feedforward.offset(dz_du, 0.5), 0.5 * full, atol=1e-12)
    assert np.all(np.abs(full) <= 0.12) and np.abs(full).max() > 0.005
    np.testing.assert_array_equal(np.abs(feedforward.offset(100.0 * dz_du, 1.0)).max(), 0.12)


def test_the_default_kick_with_feedforward():
    result = run_kick(KickSetup(config=KickConfig(servo_feedforward=True)))
    assert result["outcome"] == "kicked" and not result["fell"]
    assert abs(result["direction_error_deg"]) < 10.0


def test_a_payload_adds_mass_where_it_sits():
    sim = Simulation()
    torso = sim.model.body("torso").id
    mass, com = float(sim.model.body_mass[torso]), sim.model.body_ipos[torso].copy()
    total = float(sim.model.body_mass.sum())
    apply_mismatch(sim.model, MismatchConfig(payload=0.5, payload_offset=(0.0, 0.07, 0.0)), seed=0)
    assert float(sim.model.body_mass.sum()) == pytest.approx(total + 0.5)
    expected = (mass * com + 0.5 * np.array([0.0, 0.07, 0.0])) / (mass + 0.5)
    np.testing.assert_allclose(sim.model.body_ipos[torso], expected, atol=1e-12)
    assert np.all(sim.model.body_inertia[torso] > 0.0)
    sim.step(sim.target.copy())  # still a valid model


def test_payload_settings_are_validated():
    with pytest.raises(ConfigError, match="payload_offset"):
        MismatchConfig(payload=0.5, payload_offset=(0.0, 0.5, 0.0))
    with pytest.raises(ConfigError, match="payload"):
        mismatch_preset("default", payload=-1.0)


def test_small_solve_is_numpys_solve_and_refuses_a_singular_matrix():
    """wbc_kick.arrays.solve (LAPACK dgesv called directly, for the tick's 6×6 base systems)."""
    from wbc_kick.arrays import solve

    rng = np.random.default_rng(11)
    for _ in range(50):
        matrix = rng.normal(size=(6, 6)) + 3.0 * np.eye(6)
        rhs = rng.normal(size=(6, 25))
        np.testing.assert_allclose(solve(matrix, rhs), np.linalg.solve(matrix, rhs), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(solve(matrix, rhs[:, 0]), np.linalg.solve(matrix, rhs[:, 0]), rtol=1e-12,
                                   atol=1e-12)
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        solve(np.zeros((6, 6)), np.ones(6))


def test_quaternion_matrix_is_eigens_to_the_bit():
    """The stabiliser's IMU rotation (written out on floats) is pin.Quaternion(...).toRotationMatrix()."""
    import pinocchio as pin

    from wbc_kick.control.stabilizer import quaternion_matrix

    rng = np.random.default_rng(3)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        assert np.array_equal(quaternion_matrix(q), pin.Quaternion(*q).toRotationMatrix()), q
