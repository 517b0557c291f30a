"""Bad input at the API edge gives a clear error naming what is wrong and what is allowed."""

from __future__ import annotations

import pytest

from wbc_kick.errors import ConfigError, ModelError, UnknownNameError, WbcKickError
from wbc_kick.model.balls import get_ball
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.sim.loop import run_closed_loop
from wbc_kick.sim.stand import HoldPose
from wbc_kick.sim.world import NoiseConfig, SimConfig, Simulation


def test_missing_model_file(tmp_path):
    with pytest.raises(ModelError, match="does not exist"):
        NaoKinematics(tmp_path / "nope.urdf")
    with pytest.raises(ModelError, match="does not exist"):
        Simulation(scene_path=tmp_path / "nope.xml")


def test_corrupt_model_files(tmp_path):
    urdf = tmp_path / "bad.urdf"
    urdf.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ModelError, match="cannot parse URDF"):
        NaoKinematics(urdf)
    xml = tmp_path / "bad.xml"
    xml.write_text("<mujoco><worldbody><geom type='sphere'/></mujoco>")
    with pytest.raises(ModelError, match="cannot load scene"):
        Simulation(scene_path=xml)


def test_model_without_nao_joints(tmp_path):
    urdf = tmp_path / "other.urdf"
    urdf.write_text("<robot name='x'><link name='a'/></robot>")
    with pytest.raises(ModelError, match="lacks NAO joints"):
        NaoKinematics(urdf)


def test_unknown_names_list_the_valid_ones():
    kin = NaoKinematics()
    with pytest.raises(UnknownNameError, match=r"unknown joint 'LKnee'.*LKneePitch"):
        kin.q_from_joints({"LKnee": 0.1})
    with pytest.raises(UnknownNameError, match=r"unknown frame 'l_foot'.*l_sole"):
        kin.frame_id("l_foot")
    with pytest.raises(UnknownNameError, match=r"unknown ball 'tennis'.*orange, spl"):
        get_ball("tennis")
    with pytest.raises(UnknownNameError, match="unknown ball"):
        SimConfig(ball="tennis")
    sim = Simulation()
    with pytest.raises(UnknownNameError, match=r"unknown keyframe 'sit'.*stand"):
        sim.reset("sit")
    with pytest.raises(UnknownNameError, match="unknown joint"):
        sim.read_sensors().joint("Knee")
    assert issubclass(UnknownNameError, WbcKickError)


@pytest.mark.parametrize("duration", [-1.0, float("nan"), float("inf")])
def test_bad_durations(duration):
    sim = Simulation()
    with pytest.raises(ConfigError, match="duration"):
        run_closed_loop(sim, HoldPose(sim.target), duration)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"physics_dt": 0.005}, "physics_dt"),
    ({"physics_dt": 0.0}, "physics_dt"),
    ({"control_dt": 0.003}, "whole multiple"),
])
def test_bad_sim_config(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        SimConfig(**kwargs)


def test_bad_noise():
    with pytest.raises(ConfigError, match="noise gyro"):
        NoiseConfig(gyro=-1.0)


def test_bad_commands_never_raise_inside_the_loop_but_wrong_shapes_do():
    sim = Simulation()
    command = sim.target.copy()
    command[3] = float("nan")
    before = sim.target.copy()
    sim.step(command)  # a NaN target holds the previous target
    assert sim.target[3] == pytest.approx(before[3])
    with pytest.raises(ConfigError, match="25 entries"):
        sim.step(command[:10])
