"""The kick's video overlay: phase, time, requested direction from the ball, p_r and the toe path."""

from __future__ import annotations

import contextlib

import mujoco
import numpy as np

from wbc_kick.session.decorations import DIRECTION_LINE_LENGTH, KickOverlay, kick_azimuth
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup
from wbc_kick.session.viewer import show_in_viewer
from wbc_kick.sim.video import DIRECTION_RGBA, RETRACTION_RGBA, TOE_PATH_RGBA, VideoRecorder, add_decorations


def test_the_overlay_draws_the_controller_state_into_the_video(tmp_path):
    session = KickSession(KickSetup(vision="truth", direction_deg=10.0))
    # What kick_video builds, at 2 frames/s: a software-rendered frame costs ~0.1 s here.
    video = VideoRecorder(session.sim, tmp_path / "kick.gif", fps=2, width=64, height=48,
                          decorations=KickOverlay(session), azimuth=kick_azimuth(session.foot))
    session.loop.video = video
    while session.phase != "execution" and session.time < 4.0:
        session.step()
    assert session.phase == "execution"
    decorations = KickOverlay(session)()
    assert any("execution" in line for line in decorations.text)
    assert any(line.startswith("t = ") for line in decorations.text)
    (start, end, _), = decorations.lines
    plan = session.controller.plan
    assert plan is not None
    ball_world = session.frame0.act(plan.request.ball_position)
    assert np.allclose(start[:2], ball_world[:2], atol=1e-9)  # the line starts at the ball
    heading = session.frame0.rotation @ np.array([np.cos(np.radians(10)), np.sin(np.radians(10)), 0.0])
    assert np.allclose(end - start, DIRECTION_LINE_LENGTH * heading, atol=1e-9)
    (centre, _, _), = decorations.markers
    assert np.allclose(centre, session.frame0.act(plan.retraction.point))
    assert decorations.path is not None and len(decorations.path) == len(session.controller.records)
    assert np.allclose(decorations.path[-1], session.frame0.act(session.controller.records[-1].toe))
    # The last captured frame carried them: the renderer's scene holds the drawn geoms after the model's.
    scene = video.renderer.scene
    colours = [tuple(np.round(scene.geoms[i].rgba, 3)) for i in range(scene.ngeom)]
    for rgba in (DIRECTION_RGBA, RETRACTION_RGBA, TOE_PATH_RGBA):  # the line, p_r, the toe path
        assert tuple(np.round(np.float32(rgba), 3)) in colours
    assert len(video.frames) >= 2 and video.frames[-1].shape == (48, 64, 3)
    # The viewer (--viewer) draws the same decorations into its user scene.
    viewer = _FakeViewer(mujoco.MjvScene(session.sim.model, maxgeom=500))
    show_in_viewer(viewer, session, KickOverlay(session), None, 0.01)
    assert viewer.user_scn.ngeom == add_decorations(mujoco.MjvScene(session.sim.model, maxgeom=500), decorations)
    assert "phase: execution" in viewer.texts[2]
    session.close()


class _FakeViewer:
    """What show_in_viewer uses of mujoco.viewer's handle (no display in CI)."""

    def __init__(self, scene: mujoco.MjvScene) -> None:
        self.user_scn = scene
        self.texts: tuple = ()

    def lock(self) -> contextlib.AbstractContextManager:
        return contextlib.nullcontext()

    def set_texts(self, texts: tuple) -> None:
        self.texts = texts
