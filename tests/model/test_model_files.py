"""The committed model files are the generator's output and follow the menagerie layout."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from wbc_kick.model import nao_data as nd
from wbc_kick.model.files import model_file, models_dir
from wbc_kick.model.generate import SCENE_FILES, stale_files


def test_committed_files_are_not_stale():
    stale = stale_files(models_dir() / "nao")
    assert not stale, f"stale: {stale}; run `wbc-kick model generate` and commit"


def test_stale_check_detects_an_edit(tmp_path):
    from wbc_kick.model.generate import write_model_files

    write_model_files(tmp_path)
    assert stale_files(tmp_path) == []
    urdf = tmp_path / "nao.urdf"
    urdf.write_text(urdf.read_text().replace('value="1.04956"', 'value="1.1"'))
    assert stale_files(tmp_path) == ["nao.urdf"]


@pytest.fixture(scope="module", params=sorted(SCENE_FILES))
def scene(request):
    model = mujoco.MjModel.from_xml_path(str(model_file(SCENE_FILES[request.param])))
    return request.param, model


def test_names_follow_naoqi(scene):
    _, model = scene
    assert model.body(1).name == "torso"
    assert model.jnt_type[model.joint("root").id] == mujoco.mjtJoint.mjJNT_FREE
    for name in nd.JOINT_NAMES:
        assert model.joint(name).id >= 0
    actuators = [model.actuator(i).name for i in range(model.nu)]
    assert actuators == list(nd.ACTUATED_JOINT_NAMES)  # 25 motors, RHipYawPitch has none
    assert model.neq == 1 and model.eq_type[0] == mujoco.mjtEq.mjEQ_JOINT


def test_sites_sensors_cameras(scene):
    _, model = scene
    for site in ("l_sole", "r_sole", "imu_gyro", "imu_accel", "CameraTop_frame", "CameraBottom_frame",
                 "LFsrFL", "LFsrFR", "LFsrRL", "LFsrRR", "RFsrFL", "RFsrFR", "RFsrRL", "RFsrRR"):
        assert model.site(site).id >= 0, site
    sensors = {model.sensor(i).name: model.sensor_type[i] for i in range(model.nsensor)}
    for name in nd.JOINT_NAMES:
        assert sensors[f"{name}_pos"] == mujoco.mjtSensor.mjSENS_JOINTPOS
        assert sensors[f"{name}_vel"] == mujoco.mjtSensor.mjSENS_JOINTVEL
    assert sensors["gyro"] == mujoco.mjtSensor.mjSENS_GYRO
    assert sensors["accelerometer"] == mujoco.mjtSensor.mjSENS_ACCELEROMETER
    assert sensors["imu_orientation"] == mujoco.mjtSensor.mjSENS_FRAMEQUAT
    assert sum(t == mujoco.mjtSensor.mjSENS_TOUCH for t in sensors.values()) == 8
    for cam in ("CameraTop", "CameraBottom"):
        assert model.cam_fovy[model.camera(cam).id] == pytest.approx(nd.CAMERA_VFOV_DEG)


def test_camera_pitch_matches_facts(scene):
    _, model = scene
    data = mujoco.MjData(model)
    data.qpos[3] = 1.0
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    for cam, pitch in (("CameraTop", 0.0209435), ("CameraBottom", 0.692896)):
        forward = -data.cam_xmat[model.camera(cam).id].reshape(3, 3)[:, 2]  # cameras look along -z
        assert np.allclose(forward, [np.cos(pitch), 0.0, -np.sin(pitch)], atol=1e-9), cam


def test_visual_and_collision_classes():
    root = ET.parse(model_file("nao.xml")).getroot()
    classes = {d.get("class") for d in root.iter("default")}
    assert {"visual", "collision", "sole"} <= classes
    geoms = list(root.find("worldbody").iter("geom"))
    assert all(g.get("class") in {"visual", "visual_sole", "look", "collision", "sole"} for g in geoms)
    # primitives only (the NAO look adds ellipsoids; no mesh)
    assert all(g.get("type") in {"box", "sphere", "cylinder", "capsule", "ellipsoid"} for g in geoms)


def test_only_soles_touch_the_ground_in_the_stand_keyframe(scene):
    _, model = scene
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.keyframe("stand").id)
    for _ in range(250):
        mujoco.mj_step(model, data)
    floor = model.geom("floor").id
    touching = set()
    for contact in data.contact[: data.ncon]:
        if floor in (contact.geom1, contact.geom2):
            other = contact.geom2 if contact.geom1 == floor else contact.geom1
            touching.add(model.geom(other).name)
    assert touching, "nothing touches the floor"
    assert all("_sole" in name or name == "ball" for name in touching), touching


def test_ball_models_are_selectable():
    for name, radius, mass in (("orange", 0.0325, 0.055), ("spl", 0.050, 0.045)):
        model = mujoco.MjModel.from_xml_path(str(model_file(SCENE_FILES[name])))
        assert model.geom_size[model.geom("ball").id][0] == pytest.approx(radius)
        assert model.body_mass[model.body("ball").id] == pytest.approx(mass)
