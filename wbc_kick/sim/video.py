"""Headless video of a simulation: a camera that follows robot and ball, and what is drawn over it.

The recorder knows nothing of the controller (the simulation layer sits below it): whoever wants
overlays passes a callback that returns plain :class:`Decorations` (world points, text lines), and
:func:`add_decorations` turns them into scene geoms. The interactive viewer uses the same function
on its user scene, so the video and the viewer show the same thing.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError
from wbc_kick.model.nao_look import BOX_GROUP, LOOK_GROUP
from wbc_kick.paths import VIDEO_SUFFIXES
from wbc_kick.sim.world import Simulation

#: Colours (RGBA) of the drawn decorations.
DIRECTION_RGBA = (1.0, 0.85, 0.1, 1.0)
RETRACTION_RGBA = (0.95, 0.1, 0.85, 1.0)
TOE_PATH_RGBA = (0.1, 0.9, 1.0, 1.0)
#: Most segments drawn of the toe's path: the scene has room for a few thousand geoms, and a
#: thousand 1-cm segments look no different from two hundred.
MAX_PATH_SEGMENTS = 200


@dataclass
class Decorations:
    """What to draw in one frame, in world coordinates [m].

    Attributes:
        text: lines written in the top-left corner.
        focus: points the camera keeps in view (besides the torso); empty: the torso only.
        lines: (start, end, rgba) segments, e.g. the requested kick direction.
        markers: (centre, radius, rgba) spheres, e.g. the retraction point p_r.
        path: a polyline (N×3), e.g. the toe's path so far, drawn in ``path_rgba``.
    """

    text: list[str] = field(default_factory=list)
    focus: list[FloatArray] = field(default_factory=list)
    lines: list[tuple[FloatArray, FloatArray, tuple[float, ...]]] = field(default_factory=list)
    markers: list[tuple[FloatArray, float, tuple[float, ...]]] = field(default_factory=list)
    path: FloatArray | None = None
    path_rgba: tuple[float, ...] = TOE_PATH_RGBA


def time_text(sim: Simulation) -> Decorations:
    """The default decorations: the simulated time, the ball in view."""
    return Decorations(text=[f"t = {sim.time:5.2f} s"], focus=[sim.ball_position()])


def _free_slot(scene: Any) -> Any | None:
    if scene.ngeom >= scene.maxgeom:
        return None
    scene.ngeom += 1
    return scene.geoms[scene.ngeom - 1]


def _connector(scene: Any, start: FloatArray, end: FloatArray, width: float, rgba: Sequence[float]) -> bool:
    import mujoco

    if not np.all(np.isfinite(start)) or not np.all(np.isfinite(end)) or np.linalg.norm(end - start) < 1e-6:
        return False
    geom = _free_slot(scene)
    if geom is None:
        return False
    mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                        np.asarray(rgba, dtype=np.float32))
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, width, np.asarray(start, dtype=float),
                         np.asarray(end, dtype=float))
    return True


def add_decorations(scene: Any, decorations: Decorations) -> int:
    """Append the decorations to an ``MjvScene`` (after ``mjv_updateScene``); return the geoms added.

    Drawn geoms have no contact and no effect on the simulation: they exist only in the scene.
    """
    import mujoco

    before = scene.ngeom
    for start, end, rgba in decorations.lines:
        _connector(scene, np.asarray(start, dtype=float), np.asarray(end, dtype=float), 0.006, rgba)
    for centre, radius, rgba in decorations.markers:
        centre = np.asarray(centre, dtype=float)
        if not np.all(np.isfinite(centre)):
            continue
        geom = _free_slot(scene)
        if geom is None:
            break
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_SPHERE, np.array([radius, 0.0, 0.0]), centre,
                            np.eye(3).ravel(), np.asarray(rgba, dtype=np.float32))
    if decorations.path is not None and len(decorations.path) > 1:
        path = np.asarray(decorations.path, dtype=float)
        step = max(1, math.ceil((len(path) - 1) / MAX_PATH_SEGMENTS))
        points = np.vstack([path[::step], path[-1:]])
        for a, b in itertools.pairwise(points):
            _connector(scene, a, b, 0.004, decorations.path_rgba)
    return int(scene.ngeom - before)


def draw_text(frame: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    """Write ``lines`` into the top-left corner of an RGB frame (in place), white on a darkened
    band so they read over sky and carpet alike."""
    import cv2

    if not lines:
        return frame
    scale = max(0.35, frame.shape[0] / 900)
    step = round(30 * scale) + 2
    width = max(cv2.getTextSize(line, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)[0][0] for line in lines) + 12
    band = frame[: step * len(lines) + 6, :width]
    band[:] = (0.45 * band).astype(frame.dtype)
    for k, line in enumerate(lines):
        cv2.putText(frame, line, (6, step * (k + 1)), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1,
                    cv2.LINE_AA)
    return frame


class FollowCamera:
    """A free camera whose look-at point trails the middle of torso and ball, far enough back that
    both stay in frame.

    The look-at point is low-pass filtered (time constant ``tau`` [s]), so the picture glides
    instead of jerking with every bounce. The distance is the one that fits every point into the
    view frustum (with ``margin``) seen from the filtered look-at point: it grows at once when the
    ball rolls away (so the ball never leaves the frame) and shrinks back smoothly (``tau``).
    """

    def __init__(self, camera: Any, tau: float = 0.4, base_distance: float = 1.3, azimuth: float = 135.0,
                 elevation: float = -20.0, fovy_deg: float = 45.0, aspect: float = 4 / 3,
                 margin: float = 1.25) -> None:
        self.camera = camera
        self.tau = tau
        self.base_distance = base_distance
        self.margin = margin
        self._tan_v = math.tan(math.radians(fovy_deg) / 2)
        self._tan_h = self._tan_v * aspect
        camera.azimuth, camera.elevation = azimuth, elevation
        self._lookat: FloatArray | None = None
        self._distance = base_distance

    def _axes(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Forward, right and up of the camera (MuJoCo's azimuth/elevation convention)."""
        az, el = math.radians(self.camera.azimuth), math.radians(self.camera.elevation)
        forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        right = np.array([math.sin(az), -math.cos(az), 0.0])
        return forward, right, np.cross(right, forward)

    def target(self, torso: FloatArray, focus: Sequence[FloatArray]) -> tuple[FloatArray, list[FloatArray]]:
        """Unfiltered look-at point (the middle of the points' box) and the points to keep in view."""
        anchor = np.asarray(torso, dtype=float) * (1.0, 1.0, 0.0) + (0.0, 0.0, 0.22)
        points = [anchor] + [np.asarray(p, dtype=float) for p in focus if np.all(np.isfinite(p))]
        xy = np.array([p[:2] for p in points])
        return np.array([*(0.5 * (xy.min(axis=0) + xy.max(axis=0))), anchor[2]]), points

    def fit_distance(self, lookat: FloatArray, points: Sequence[FloatArray]) -> float:
        """Least distance from ``lookat`` at which every point is inside the frustum (with margin)."""
        forward, right, up = self._axes()
        need = self.base_distance
        for p in points:
            d = np.asarray(p, dtype=float) - lookat
            across = max(abs(float(d @ right)) / self._tan_h, abs(float(d @ up)) / self._tan_v)
            need = max(need, self.margin * across - float(d @ forward))
        return float(need)

    def update(self, torso: FloatArray, focus: Sequence[FloatArray], dt: float) -> None:
        """Move the camera one frame of ``dt`` [s] towards the target (jump there on the first frame)."""
        centre, points = self.target(torso, focus)
        alpha = 1.0 - math.exp(-dt / self.tau)
        self._lookat = centre if self._lookat is None else self._lookat + alpha * (centre - self._lookat)
        need = self.fit_distance(self._lookat, points)
        self._distance = need if need > self._distance else self._distance + alpha * (need - self._distance)
        self.camera.lookat[:] = self._lookat
        self.camera.distance = self._distance


def look_options(option: Any) -> Any:
    """Scene options for people: the NAO look on, the plain box visuals off (the robot's own
    cameras keep the default groups, see :mod:`wbc_kick.model.nao_look`)."""
    option.geomgroup[LOOK_GROUP] = 1
    option.geomgroup[BOX_GROUP] = 0
    return option


class VideoRecorder:
    """Renders the scene offscreen (``MUJOCO_GL=egl``) at ``fps`` and writes an mp4/gif.

    The camera follows the torso and the focus points of ``decorations`` (default: the ball) from
    ``azimuth`` [deg] (135: from the robot's front right); ``decorations`` is called once per frame
    and its text and geoms are drawn over the scene.
    """

    def __init__(self, sim: Simulation, path: Path, fps: int = 30, width: int = 640, height: int = 480,
                 decorations: Callable[[], Decorations] | None = None, azimuth: float = 135.0) -> None:
        import mujoco

        self.path = Path(path)
        if self.path.suffix not in VIDEO_SUFFIXES:
            raise ConfigError(f"video file must end in one of {VIDEO_SUFFIXES}, got {self.path.name!r}")
        if fps <= 0 or width <= 0 or height <= 0:
            raise ConfigError(f"video fps, width and height must be > 0, got {fps}, {width}, {height}")
        os.environ.setdefault("MUJOCO_GL", "egl")
        self.sim = sim
        self.fps = fps
        self.renderer = mujoco.Renderer(sim.model, height=height, width=width)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.follow = FollowCamera(self.camera, azimuth=azimuth, fovy_deg=float(sim.model.vis.global_.fovy),
                                   aspect=width / height)
        self.option = look_options(mujoco.MjvOption())
        self.decorations = decorations or (lambda: time_text(sim))
        self.frames: list[Any] = []
        #: The camera's look-at point at each frame [m] (world), for tests and plots.
        self.lookats: list[FloatArray] = []
        self._next_time = 0.0

    def maybe_capture(self) -> None:
        """Capture a frame when the simulated time has reached the next frame time."""
        if self.sim.time + 1e-9 < self._next_time:
            return
        decorations = self.decorations()
        self.follow.update(self.sim.torso_pose()[1], decorations.focus, 1.0 / self.fps)
        self.lookats.append(np.array(self.camera.lookat, dtype=float))
        self.renderer.update_scene(self.sim.data, camera=self.camera, scene_option=self.option)
        add_decorations(self.renderer.scene, decorations)
        self.frames.append(draw_text(self.renderer.render().copy(), decorations.text))
        self._next_time += 1.0 / self.fps

    def close(self) -> Path:
        """Write the video file and free the renderer."""
        import imageio.v2 as imageio

        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.suffix == ".gif":
            imageio.mimsave(self.path, self.frames, duration=1.0 / self.fps)
        else:
            imageio.mimsave(self.path, self.frames, fps=self.fps, codec="libx264", quality=7, macro_block_size=8)
        self.renderer.close()
        return self.path
