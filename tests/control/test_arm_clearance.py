"""Arms held out keep the hands off the swinging legs (``KickConfig.arm_abduction``, 0.3 rad by default)."""

from __future__ import annotations

import mujoco
import pytest

from wbc_kick.control.config import KickConfig, TaskWeights
from wbc_kick.errors import ConfigError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import arms_out, single_support_stance
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

ARM_BODIES = ("LBicep", "LForeArm", "l_wrist", "RBicep", "RForeArm", "r_wrist")
LEG_BODIES = ("LHip", "LThigh", "LTibia", "RHip", "RThigh", "RTibia")


def _arm_leg_contacts(config: KickConfig) -> tuple[set[tuple[str, str]], dict]:
    """Arm–leg body pairs in contact during the retraction and execution of a cross-body kick."""
    session = KickSession(KickSetup(ball_xy=(0.16, 0.10), direction_deg=-30.0, config=config))
    model, data = session.sim.model, session.sim.data
    body = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g]) for g in range(model.ngeom)]
    pairs: set[tuple[str, str]] = set()
    while not session.finished:
        session.step()
        if session.phase not in ("retraction", "execution"):
            continue
        for contact in data.contact[:data.ncon]:
            a, b = body[contact.geom1], body[contact.geom2]
            if (a in ARM_BODIES and b in LEG_BODIES) or (b in ARM_BODIES and a in LEG_BODIES):
                pairs.add(tuple(sorted((a, b))))
    return pairs, session.result()


def test_hands_hanging_as_they_stand_are_hit_by_the_thigh():
    pairs, _ = _arm_leg_contacts(KickConfig(arm_abduction=0.0, weights=TaskWeights(yaw_momentum=2.0)))
    assert ("LThigh", "l_wrist") in pairs


def test_default_posture_holds_the_arms_out():
    assert KickConfig().arm_abduction == 0.3 and KickConfig().weights.yaw_momentum == 20.0


def test_arms_held_out_keep_the_hands_off_the_legs():
    pairs, result = _arm_leg_contacts(KickConfig())
    assert pairs == set()
    assert result["outcome"] == "kicked" and not result["fell"]


def test_arms_out_rolls_both_shoulders_outward_within_limits():
    kin = NaoKinematics()
    u = kin.actuated_from_q(single_support_stance(kin, "right"))
    names = nd.ACTUATED_JOINT_NAMES
    left, right = names.index("LShoulderRoll"), names.index("RShoulderRoll")
    out = arms_out(u, 0.3)
    assert out[left] == pytest.approx(u[left] + 0.3) and out[right] == pytest.approx(u[right] - 0.3)
    assert (out != u).sum() == 2
    far = arms_out(u, 5.0)
    assert far[left] == nd.ACTUATED_JOINTS[left].upper and far[right] == nd.ACTUATED_JOINTS[right].lower


@pytest.mark.parametrize("value", [-0.1, 0.9, float("nan")])
def test_arm_abduction_out_of_range_is_refused(value):
    with pytest.raises(ConfigError, match="arm_abduction"):
        KickConfig(arm_abduction=value)
