"""The simulated NAO stands, its servos track as documented, and the hip pair stays coupled."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from wbc_kick.model import nao_data as nd
from wbc_kick.model.files import model_file
from wbc_kick.model.generate import SCENE_FILES
from wbc_kick.sim.loop import run_closed_loop
from wbc_kick.sim.stand import HoldPose, run_stand
from wbc_kick.sim.world import NoiseConfig, SimConfig, Simulation


@pytest.mark.parametrize("ball", sorted(SCENE_FILES))
def test_stands_ten_seconds_without_warnings(ball):
    result = run_stand(10.0, SimConfig(ball=ball))
    assert not result["fell"]
    assert result["duration_s"] == pytest.approx(10.0)
    assert result["mujoco_warnings"] == {}
    assert result["com_margin_min_m"] > 0.03  # CoM well inside the two-foot polygon


def test_fsr_carry_the_body_weight():
    sim = Simulation()
    reading = sim.read_sensors()
    for _ in range(100):
        reading = sim.step(sim.target)
    weight = 5.305 * 9.81
    assert reading.fsr.sum() == pytest.approx(weight, rel=0.05)
    assert np.all(reading.fsr > 1.0)  # every FSR sees load in a two-foot stance


def _welded_model():
    """The scene with the torso welded to the world (a robot hung on a stand)."""
    spec = mujoco.MjSpec.from_file(str(model_file(SCENE_FILES["orange"])))
    eq = spec.add_equality()
    eq.type = mujoco.mjtEq.mjEQ_WELD
    eq.objtype = mujoco.mjtObj.mjOBJ_BODY
    eq.name1 = "torso"
    return spec.compile()


# Documented servo step response (raw MuJoCo servo, robot hung by the torso, from the stand pose):
# joint, step [rad], max 90 % rise time [s], max overshoot [fraction], max steady error [fraction].
STEP_RESPONSE = [
    ("LKneePitch", 0.3, 0.08, 0.05, 0.01),
    ("LHipRoll", 0.2, 0.10, 0.10, 0.03),
    ("HeadYaw", 0.5, 0.10, 0.05, 0.01),
    ("LShoulderPitch", -0.5, 0.13, 0.15, 0.05),
]


@pytest.mark.parametrize(("joint", "step", "rise_max", "overshoot_max", "error_max"), STEP_RESPONSE)
def test_servo_step_response(joint, step, rise_max, overshoot_max, error_max):
    model = _welded_model()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.keyframe("stand").id)
    data.qpos[2] += 0.1  # feet off the floor
    for _ in range(250):
        mujoco.mj_step(model, data)
    q0 = data.joint(joint).qpos[0]
    data.ctrl[model.actuator(joint).id] += step
    response = []
    for _ in range(500):  # 1 s
        mujoco.mj_step(model, data)
        response.append((data.joint(joint).qpos[0] - q0) / step)
    response = np.array(response)
    rise = np.argmax(response >= 0.9) * model.opt.timestep
    assert 0.0 < rise <= rise_max, f"{joint}: 90 % rise {rise:.3f} s > {rise_max} s"
    assert response.max() - 1.0 <= overshoot_max, f"{joint}: overshoot {response.max() - 1:.3f}"
    assert abs(1.0 - response[-1]) <= error_max, f"{joint}: steady error {1 - response[-1]:.4f}"


def test_harness_ramps_setpoints_at_the_velocity_limit():
    sim = Simulation()
    k = nd.ACTUATED_JOINT_NAMES.index("HeadYaw")
    command = sim.target.copy()
    command[k] += 1.0
    start = sim.target[k]
    sim.step(command)
    v_max = next(j.velocity for j in nd.JOINTS if j.name == "HeadYaw")
    assert sim.target[k] - start == pytest.approx(v_max * sim.config.control_dt, rel=1e-9)


def test_hip_yaw_pitch_pair_stays_coupled_during_motion():
    sim = Simulation()
    k = nd.ACTUATED_JOINT_NAMES.index("LHipYawPitch")
    base = sim.target.copy()
    worst = 0.0
    for tick in range(200):
        command = base.copy()
        command[k] = -0.35 * np.sin(2 * np.pi * 1.5 * tick * sim.config.control_dt)
        sim.step(command)
        gap = abs(sim.data.joint("LHipYawPitch").qpos[0] - sim.data.joint("RHipYawPitch").qpos[0])
        worst = max(worst, gap)
    assert abs(sim.data.joint("LHipYawPitch").qpos[0]) > 0.05  # it did move
    assert worst < 1e-3, f"hip pair apart by {worst:.2e} rad"


def test_same_seed_same_trajectory():
    def trajectory(seed):
        sim = Simulation(SimConfig(seed=seed, noise=NoiseConfig.realistic()))
        readings = []
        controller = HoldPose(sim.target)
        reading = sim.read_sensors()
        for _ in range(50):
            reading = sim.step(controller(reading) + 0.01 * reading.joint_positions[:25])
            readings.append(reading.joint_positions)
        return np.array(readings), sim.data.qpos.copy()

    a, qa = trajectory(3)
    b, qb = trajectory(3)
    c, _ = trajectory(4)
    assert np.array_equal(a, b) and np.array_equal(qa, qb)
    assert not np.array_equal(a, c)


def test_run_closed_loop_reports_realtime_factor():
    sim = Simulation()
    stats = run_closed_loop(sim, HoldPose(sim.target), 0.5)
    assert stats.ticks == 50 and stats.realtime_factor > 0 and not stats.fell
