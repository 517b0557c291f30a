"""What a kick's video and viewer draw over the scene: phase, time, requested direction, p_r, toe path.

The simulation layer's recorder must not know the controller, so the session hands it
:class:`KickOverlay`, a callback that reads the controller's state and returns plain
:class:`~wbc_kick.sim.video.Decorations` in world coordinates.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.sim.video import DIRECTION_RGBA, RETRACTION_RGBA, Decorations, VideoRecorder

if TYPE_CHECKING:
    from wbc_kick.session.kick_session import KickSession

#: Length of the drawn requested-direction line from the ball [m].
DIRECTION_LINE_LENGTH = 0.6
#: Radius of the p_r marker [m].
RETRACTION_MARKER_RADIUS = 0.012


class KickOverlay:
    """Per-frame decorations of a :class:`KickSession` (call it; it is cheap and reads only).

    Points the controller keeps in Σ_sup (toe, p_r, the planned ball) are mapped to the world with
    the session's ``frame0``, the support sole's pose at the start (the support foot stays put).
    """

    def __init__(self, session: KickSession) -> None:
        self.session = session
        self._toe_world: list[FloatArray] = []

    def _world(self, point_sup: FloatArray) -> FloatArray:
        return np.asarray(self.session.frame0.act(np.asarray(point_sup, dtype=float)))

    def __call__(self) -> Decorations:
        s = self.session
        c = s.controller
        records = c.records
        for record in records[len(self._toe_world):]:  # only the ticks since the last frame
            self._toe_world.append(self._world(record.toe))
        text = [f"t = {s.time:5.2f} s", f"phase: {s.phase}", f"requested direction {s.direction_deg:+.0f} deg"]
        if c.abort_reason is not None:
            text.append(f"broken off: {c.abort_reason}")
        ball_world = s.sim.ball_position()
        decorations = Decorations(text=text, focus=[ball_world])
        # The line starts where the kick was planned to meet the ball (before any plan: the ball),
        # so it stays on the spot the ball was kicked from while the ball rolls away.
        origin_sup = c.plan.request.ball_position if c.plan is not None else s.ball_position()
        direction = np.asarray(c.direction, dtype=float)
        start = np.array([origin_sup[0], origin_sup[1], 0.005])
        end = start + DIRECTION_LINE_LENGTH * np.array([direction[0], direction[1], 0.0])
        decorations.lines.append((self._world(start), self._world(end), DIRECTION_RGBA))
        if c.plan is not None:
            decorations.markers.append((self._world(c.plan.retraction.point), RETRACTION_MARKER_RADIUS,
                                        RETRACTION_RGBA))
        if len(self._toe_world) > 1:
            decorations.path = np.array(self._toe_world)
        return decorations


def kick_azimuth(foot: str) -> float:
    """Camera azimuth [deg] that sees the kicking foot: from the front on the kicking foot's side."""
    return 225.0 if foot == "left" else 135.0


def kick_video(session: KickSession, path: Path, width: int = 640, height: int = 480) -> VideoRecorder:
    """The kick's video recorder: the camera on the kicking foot's side, the overlay read from the
    controller every frame (phase, time, requested direction, p_r, toe path)."""
    return VideoRecorder(session.sim, path, width=width, height=height, decorations=KickOverlay(session),
                         azimuth=kick_azimuth(session.foot))
