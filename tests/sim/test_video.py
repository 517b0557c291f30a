"""The video: a camera that keeps a rolling ball in frame, and the decorations drawn into the scene."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from wbc_kick.sim.video import (
    MAX_PATH_SEGMENTS,
    Decorations,
    FollowCamera,
    VideoRecorder,
    add_decorations,
    draw_text,
)
from wbc_kick.sim.world import SimConfig, Simulation


def _in_view(camera: mujoco.MjvCamera, point: np.ndarray, fovy_deg: float, aspect: float) -> bool:
    """Whether a world point lies inside the free camera's view frustum."""
    az, el = math.radians(camera.azimuth), math.radians(camera.elevation)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    eye = np.asarray(camera.lookat) - camera.distance * forward
    d = point - eye
    depth = d @ forward
    half = math.tan(math.radians(fovy_deg) / 2)
    return depth > 0 and abs(d @ up) / depth < half and abs(d @ right) / depth < half * aspect


def test_the_camera_follows_a_ball_rolling_3_m_and_keeps_the_robot_in_view(tmp_path):
    sim = Simulation(SimConfig())
    video = VideoRecorder(sim, tmp_path / "v.gif", fps=10, width=64, height=48)
    start = video.follow.target(sim.torso_pose()[1], [sim.ball_position()])[0]
    distance = [video.camera.distance]
    # 2.2 m/s: the default kick's ball speed.
    sim.set_ball(np.array([0.2, 0.05, sim.ball_position()[2]]), np.array([2.2, 0.0, 0.0]), rolling=True)
    fovy = float(sim.model.vis.global_.fovy)
    out_of_view = 0
    while sim.time < 3.5:
        sim.step(sim.target)
        frames = len(video.frames)
        video.maybe_capture()
        if len(video.frames) > frames:  # every frame, not just the last, shows ball and robot
            distance.append(video.camera.distance)
            out_of_view += sum(not _in_view(video.camera, p, fovy, 64 / 48)
                               for p in (sim.ball_position(), sim.torso_pose()[1]))
    assert out_of_view == 0
    ball, torso = sim.ball_position(), sim.torso_pose()[1]
    assert ball[0] > 2.5, "the test ball must roll far"
    lookat_x = np.array([p[0] for p in video.lookats])
    assert lookat_x[-1] > start[0] + 0.8, "the look-at point follows the ball"
    assert np.all(np.abs(np.diff(lookat_x)) < 0.35), "it glides: no jump between frames"
    assert np.all(np.abs(np.diff(distance[1:])) < 0.6) and distance[-1] > distance[1] + 1.0
    for point in (ball, torso):
        assert _in_view(video.camera, point, fovy, 64 / 48)
    video.close()


def test_follow_camera_filters_towards_its_target():
    camera = mujoco.MjvCamera()
    follow = FollowCamera(camera, tau=0.5)
    follow.update(np.zeros(3), [], 0.1)
    assert np.allclose(camera.lookat, [0.0, 0.0, 0.22]) and camera.distance == pytest.approx(1.3)
    ball = np.array([2.0, 0.0, 0.05])
    follow.update(np.zeros(3), [ball], 0.1)
    alpha = 1 - math.exp(-0.1 / 0.5)
    assert camera.lookat[0] == pytest.approx(alpha * 1.0)  # the target is midway between torso and ball
    assert _in_view(camera, ball, 45.0, 4 / 3)  # the distance grows at once to keep the ball in
    far = camera.distance
    follow.update(np.zeros(3), [], 0.1)  # ball gone: the camera closes in, smoothly
    assert 1.3 < camera.distance < far


def test_decorations_are_drawn_as_scene_geoms():
    sim = Simulation(SimConfig())
    scene = mujoco.MjvScene(sim.model, maxgeom=1000)
    mujoco.mjv_updateScene(sim.model, sim.data, mujoco.MjvOption(), None, mujoco.MjvCamera(),
                           mujoco.mjtCatBit.mjCAT_ALL, scene)
    before = scene.ngeom
    path = np.column_stack([np.linspace(0, 0.3, 900), np.zeros(900), np.full(900, 0.05)])
    decorations = Decorations(lines=[(np.zeros(3), np.array([0.6, 0.0, 0.0]), (1, 1, 0, 1))],
                              markers=[(np.array([-0.05, 0.1, 0.04]), 0.012, (1, 0, 1, 1)),
                                       (np.full(3, np.nan), 0.01, (1, 0, 1, 1))], path=path)
    added = add_decorations(scene, decorations)
    assert added == scene.ngeom - before
    geoms = [scene.geoms[i] for i in range(before, scene.ngeom)]
    capsules = [g for g in geoms if g.type == mujoco.mjtGeom.mjGEOM_CAPSULE]
    spheres = [g for g in geoms if g.type == mujoco.mjtGeom.mjGEOM_SPHERE]
    assert len(spheres) == 1 and np.allclose(spheres[0].pos, [-0.05, 0.1, 0.04])  # the NaN marker is skipped
    assert np.allclose(capsules[0].pos, [0.3, 0.0, 0.0])  # the line's midpoint
    assert 1 + MAX_PATH_SEGMENTS // 2 < len(capsules) <= 1 + MAX_PATH_SEGMENTS + 1
    full = mujoco.MjvScene(sim.model, maxgeom=3)
    assert add_decorations(full, decorations) == 3  # never past the scene's room


def test_text_is_drawn_into_the_frame():
    frame = np.zeros((48, 64, 3), dtype=np.uint8)
    draw_text(frame, ["t = 1.00 s", "phase: retraction"])
    assert frame[:20, :40].max() > 200 and frame[40:].max() == 0
