"""The NAO look is visual only: no contact, no mass, and the physics bit-identical without it."""

from __future__ import annotations

import re

import mujoco
import numpy as np

from wbc_kick.model.files import model_file
from wbc_kick.model.generate import mjcf_robot_string, urdf_string
from wbc_kick.model.nao_look import LOOK, LOOK_GROUP


def _scene(robot_xml: str, folder) -> mujoco.MjModel:
    folder.mkdir()
    (folder / "nao.xml").write_text(robot_xml)
    (folder / "scene.xml").write_text(model_file("scene.xml").read_text())
    return mujoco.MjModel.from_xml_path(str(folder / "scene.xml"))


def test_look_geoms_never_collide_and_stay_out_of_the_urdf():
    model = mujoco.MjModel.from_xml_path(str(model_file("scene.xml")))
    look = [g for g in range(model.ngeom) if model.geom_group[g] == LOOK_GROUP]
    assert len(look) == len(LOOK)
    assert all(model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0 for g in look)
    assert "look" not in urdf_string()  # the grids' model hash is the URDF's


def test_the_physics_is_bit_identical_without_the_look(tmp_path):
    with_look = _scene(mjcf_robot_string(), tmp_path / "look")
    bare_xml = re.sub(r'\s*<geom class="look"[^>]*/>', "", mjcf_robot_string())
    assert 'class="look"' not in bare_xml.split("</default>")[-1]
    bare = _scene(bare_xml, tmp_path / "bare")
    assert with_look.ngeom == bare.ngeom + len(LOOK)
    for name in ("body_mass", "body_inertia", "body_ipos", "body_iquat"):
        assert np.array_equal(getattr(with_look, name), getattr(bare, name)), name
    runs = []
    for model in (with_look, bare):
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
        data.qvel[-6:-3] = (-1.5, 0.0, 0.0)  # the ball rolls into the left foot: contacts happen
        for _ in range(400):
            mujoco.mj_step(model, data)
        runs.append((data.qpos.copy(), data.qvel.copy(), data.ncon))
    assert runs[0][0][-7] < 0.19, "the ball must have met the foot"
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    assert runs[0][2] == runs[1][2]
