"""A kick in the interactive MuJoCo viewer, with the video's look, camera and overlay."""

from __future__ import annotations

import time
from typing import Any

from wbc_kick.session.decorations import KickOverlay, kick_azimuth
from wbc_kick.session.kick_session import KickSession
from wbc_kick.sim.video import FollowCamera, add_decorations, look_options


def show_in_viewer(viewer: Any, session: KickSession, overlay: KickOverlay, follow: FollowCamera | None,
                   dt: float) -> None:
    """Draw one frame's decorations into the viewer's user scene (the same geoms as the video's),
    its text in the top-left corner, and move the following camera."""
    decorations = overlay()
    with viewer.lock():
        viewer.user_scn.ngeom = 0
        add_decorations(viewer.user_scn, decorations)
        if follow is not None:
            follow.update(session.sim.torso_pose()[1], decorations.focus, dt)
    if hasattr(viewer, "set_texts"):  # mujoco ≥ 3.3
        import mujoco

        viewer.set_texts((mujoco.mjtFont.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT,
                          "\n".join(decorations.text), ""))


def run_in_viewer(session: KickSession) -> dict[str, Any]:
    """Run the kick in real time in a passive viewer window; return the result (as ``run``)."""
    import mujoco.viewer

    overlay = KickOverlay(session)
    dt = session.sim.config.control_dt
    with mujoco.viewer.launch_passive(session.sim.model, session.sim.data) as viewer:
        look_options(viewer.opt)
        follow = FollowCamera(viewer.cam, azimuth=kick_azimuth(session.foot))
        while viewer.is_running() and not session.finished:
            start = time.perf_counter()
            session.step()
            show_in_viewer(viewer, session, overlay, follow, dt)
            viewer.sync()
            time.sleep(max(0.0, dt - (time.perf_counter() - start)))
    session.close()
    return session.result()
