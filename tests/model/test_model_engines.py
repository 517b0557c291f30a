"""Pinocchio and MuJoCo load the same NAO: kinematics, CoM, mass and limits agree."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from wbc_kick.model import nao_data as nd
from wbc_kick.model.files import model_file
from wbc_kick.model.kinematics import NaoKinematics

# (Pinocchio frame, MuJoCo (objtype, name)) pairs compared in the torso frame.
POINTS = [
    ("l_sole", ("site", "l_sole")), ("r_sole", ("site", "r_sole")),
    ("l_ankle", ("body", "l_ankle")), ("r_ankle", ("body", "r_ankle")),
    ("LHip", ("body", "LHip")), ("RHip", ("body", "RHip")),
    ("CameraTop_frame", ("site", "CameraTop_frame")), ("CameraBottom_frame", ("site", "CameraBottom_frame")),
    ("l_toe", ("site", "l_toe")), ("r_toe", ("site", "r_toe")),
]
TOL = 1e-6  # [m]


@pytest.fixture(scope="module")
def mj():
    model = mujoco.MjModel.from_xml_path(str(model_file("scene.xml")))
    return model, mujoco.MjData(model)


@pytest.fixture(scope="module")
def kin():
    return NaoKinematics()


def _mj_position(model, data, objtype, name):
    if objtype == "site":
        return data.site(name).xpos.copy()
    return data.body(name).xpos.copy()


def test_engines_agree_on_random_configurations(mj, kin):
    model, data = mj
    rng = np.random.default_rng(1234)
    for trial in range(60):
        q = kin.random_configuration(rng)
        data.qpos[:] = 0.0
        data.qpos[3] = 1.0  # torso at the world origin, identity: the torso is the reference
        for name, value in zip(kin.joint_names, kin.naoqi_from_q(q), strict=True):
            data.joint(name).qpos[0] = value
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        kin.forward(q)
        for frame, (objtype, objname) in POINTS:
            p_pin = kin.frame_placement(frame).translation
            p_mj = _mj_position(model, data, objtype, objname)
            assert np.allclose(p_pin, p_mj, atol=TOL), f"trial {trial} {frame}: {p_pin} vs {p_mj}"
        com_mj = data.subtree_com[model.body("torso").id]
        assert np.allclose(kin.data.com[0], com_mj, atol=TOL), f"trial {trial} CoM {kin.data.com[0]} vs {com_mj}"


def test_total_mass(mj, kin):
    model, _ = mj
    assert abs(kin.total_mass - 5.305) < 1e-3
    assert abs(model.body_subtreemass[model.body("torso").id] - 5.305) < 1e-3


def test_joint_limits_identical(mj, kin):
    model, _ = mj
    assert model.njnt == len(nd.JOINT_NAMES) + 2  # robot free joint + ball free joint
    for k, name in enumerate(kin.joint_names):
        lo, hi = model.joint(name).range
        assert lo == pytest.approx(kin.lower[k], abs=1e-12), name
        assert hi == pytest.approx(kin.upper[k], abs=1e-12), name
        if name != nd.COUPLED_JOINT:
            assert np.allclose(model.actuator(name).ctrlrange, (lo, hi)), name


def test_zero_pose_matches_facts(kin):
    q = kin.q_from_joints()
    # FootHeight 45.11 mm (nao_data docstring): sole at z = -0.085 - 0.100 - 0.1029 - 0.04511.
    assert np.allclose(kin.frame_position(q, "l_sole"), [0.0, 0.050, -0.33301], atol=1e-9)
    assert np.allclose(kin.frame_position(q, "r_sole"), [0.0, -0.050, -0.33301], atol=1e-9)
    assert np.allclose(kin.com(q), [0.0212, 0.0, -0.0356], atol=5e-4)


def test_coupled_hip_yaw_pitch_in_pinocchio(kin):
    q = kin.q_from_joints({"LHipYawPitch": -0.4})
    values = dict(zip(kin.joint_names, kin.naoqi_from_q(q), strict=True))
    assert values["RHipYawPitch"] == values["LHipYawPitch"] == -0.4
    u = np.zeros(len(kin.actuated_names))
    u[kin.actuated_names.index("LHipYawPitch")] = 0.3
    q = kin.q_from_actuated(u)
    values = dict(zip(kin.joint_names, kin.naoqi_from_q(q), strict=True))
    assert values["RHipYawPitch"] == values["LHipYawPitch"] == 0.3
    assert np.allclose(kin.actuated_from_q(q), u)
