"""The harness's fast path leaves the physics bit-identical: the sensor stage runs only on the
substep whose sensors are read."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from wbc_kick.model.files import SCENE_FILES, model_file
from wbc_kick.sim.world import SimConfig, Simulation


@pytest.mark.parametrize("ball", sorted(SCENE_FILES))
def test_harness_steps_bit_identically_to_the_plain_scene(ball):
    """Simulation.step (sensors on the last substep) against plain ``mj_step`` of the scene file
    with every stage on; the ball rolls into the left foot, so contacts happen."""
    sim = Simulation(SimConfig(ball=ball))
    ref_model = mujoco.MjModel.from_xml_path(str(model_file(SCENE_FILES[ball])))
    ref_model.opt.timestep = sim.model.opt.timestep
    ref = mujoco.MjData(ref_model)
    mujoco.mj_resetDataKeyframe(ref_model, ref, ref_model.key("stand").id)
    mujoco.mj_forward(ref_model, ref)
    sim.set_ball(sim.ball_position(), velocity=np.array([-1.5, 0.0, 0.0]))
    ref.qvel[-6:-3] = (-1.5, 0.0, 0.0)
    mujoco.mj_forward(ref_model, ref)
    assert np.array_equal(sim.data.qvel, ref.qvel)
    nearest = math.inf
    for _ in range(60):
        sim.step(sim.target)
        for _ in range(sim.config.substeps):
            ref.ctrl[:] = sim.data.ctrl
            mujoco.mj_step(ref_model, ref)
        assert np.array_equal(sim.data.qpos, ref.qpos) and np.array_equal(sim.data.qvel, ref.qvel)
        assert np.array_equal(sim.data.sensordata, ref.sensordata)
        nearest = min(nearest, float(sim.ball_position()[0]))
    assert nearest < 0.16, "the ball must have met the foot"  # from x = 0.20 it stops at the toe, ~0.15
    assert sim.warnings() == {}


def test_sensor_flag_is_restored_after_a_tick():
    sim = Simulation()
    sim.step(sim.target)
    assert not sim.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_SENSOR
    sim.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR  # a caller's own choice stays
    sim.step(sim.target)
    assert sim.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_SENSOR
