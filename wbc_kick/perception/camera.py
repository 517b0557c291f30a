"""NAO's head cameras: configuration, pinhole intrinsics, offscreen rendering and ray geometry.

The MuJoCo cameras ``CameraTop`` and ``CameraBottom`` sit on the ``Head`` body at the pose of the
URDF frames ``CameraTop_frame``/``CameraBottom_frame`` (facts §6.1; x forward along the optical
axis, y left, z up). MuJoCo cameras look along their −z with +y up; the image maths here uses the
OpenCV optical frame instead (x right, y down, z forward), which is the link frame rotated by
:data:`LINK_FROM_OPTICAL`. Pixel coordinates are OpenCV's: (u, v) = (column, row) of a pixel's
centre, row 0 at the top, so the principal point of a W×H image is ((W − 1)/2, (H − 1)/2).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from types import TracebackType

import cv2
import mujoco
import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray, ImageArray
from wbc_kick.errors import ConfigError, UnknownNameError
from wbc_kick.sim.world import Simulation

#: The two head cameras (MuJoCo camera names; the URDF frames add ``_frame``).
CAMERA_NAMES: tuple[str, ...] = ("CameraTop", "CameraBottom")
#: Valid :attr:`CameraConfig.camera` values ("auto": bottom for near balls, top for far ones).
CAMERA_CHOICES: tuple[str, ...] = (*CAMERA_NAMES, "auto")
#: Columns: the optical frame's x (image right), y (image down), z (viewing direction) in the
#: camera link frame (x forward, y left, z up).
LINK_FROM_OPTICAL: FloatArray = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def other_camera(camera: str) -> str:
    """The head camera that is not ``camera``."""
    if camera not in CAMERA_NAMES:
        raise UnknownNameError("camera", camera, CAMERA_NAMES)
    return CAMERA_NAMES[1] if camera == CAMERA_NAMES[0] else CAMERA_NAMES[0]


@dataclass(frozen=True)
class CameraConfig:
    """The simulated camera.

    Attributes:
        camera: "CameraTop", "CameraBottom" or "auto" (the head controller picks one per frame).
        width, height: image size [px].
        rate_hz: frame rate [Hz] (NAO: 30).
        latency_frames: a frame's detection reaches the observer this many frame periods after capture.
        pixel_noise_px: standard deviation of the Gaussian noise on the detected centre and radius [px].
        dropout_probability: chance that a frame is lost, in [0, 1].
        seed: seed of the pixel noise and of the dropouts.
        antialias: render with the scene's multisampling (visual/quality offsamples, MuJoCo's 4 by
            default). Off by default: a camera's pixels are not supersampled, and in software
            rendering (llvmpipe) resolving the samples costs about as much as the frame itself.
    """

    camera: str = "auto"
    width: int = 320
    height: int = 240
    rate_hz: float = 30.0
    latency_frames: int = 1
    pixel_noise_px: float = 0.5
    dropout_probability: float = 0.02
    seed: int = 0
    antialias: bool = False

    def __post_init__(self) -> None:
        if self.camera not in CAMERA_CHOICES:
            raise UnknownNameError("camera", self.camera, CAMERA_CHOICES)
        for name in ("width", "height"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value > 0):
                raise ConfigError(f"camera {name} must be a whole number of pixels > 0, got {value!r}")
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0.0):
            raise ConfigError(f"camera rate_hz must be a finite frame rate > 0 Hz, got {self.rate_hz!r}")
        if not (isinstance(self.latency_frames, int) and self.latency_frames >= 0):
            raise ConfigError(f"latency_frames must be a whole number ≥ 0, got {self.latency_frames!r}")
        if not (math.isfinite(self.pixel_noise_px) and self.pixel_noise_px >= 0.0):
            raise ConfigError(f"pixel_noise_px must be finite and ≥ 0 px, got {self.pixel_noise_px!r}")
        if not (math.isfinite(self.dropout_probability) and 0.0 <= self.dropout_probability <= 1.0):
            raise ConfigError(f"dropout_probability must be in [0, 1], got {self.dropout_probability!r}")

    @property
    def period_s(self) -> float:
        """Time between frames [s]."""
        return 1.0 / self.rate_hz

    @property
    def latency_s(self) -> float:
        """Delay from capture to the detection's arrival [s]."""
        return self.latency_frames / self.rate_hz


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics [px] of an undistorted W×H image (square pixels)."""

    focal: float
    cx: float
    cy: float
    width: int
    height: int

    @classmethod
    def from_fovy(cls, fovy_rad: float, width: int, height: int) -> CameraIntrinsics:
        """MuJoCo's projection: f = (H/2) / tan(fovy/2), principal point at the image centre."""
        return cls((height / 2.0) / math.tan(fovy_rad / 2.0), (width - 1) / 2.0, (height - 1) / 2.0,
                   width, height)

    @property
    def matrix(self) -> FloatArray:
        """The 3×3 camera matrix K."""
        return np.array([[self.focal, 0.0, self.cx], [0.0, self.focal, self.cy], [0.0, 0.0, 1.0]])

    def rays(self, pixels: FloatArray) -> FloatArray:
        """Unit viewing directions in the optical frame of pixels (N×2 → N×3): K⁻¹ (u, v, 1)."""
        pts = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
        normalised = cv2.undistortPoints(pts, self.matrix, None).reshape(-1, 2)
        rays = np.hstack([normalised, np.ones((len(normalised), 1))])
        return np.asarray(rays / np.linalg.norm(rays, axis=1, keepdims=True))


def optical_pose(camera_link: pin.SE3) -> pin.SE3:
    """Pose of the optical frame from the pose of the camera link frame (same origin)."""
    return pin.SE3(camera_link.rotation @ LINK_FROM_OPTICAL, camera_link.translation)


def project_points(points: FloatArray, optical: pin.SE3, intrinsics: CameraIntrinsics) -> FloatArray:
    """Pixels (N×2) of points (N×3) given in the frame of ``optical`` (the optical frame's pose there).

    Points behind the camera are returned as NaN rows (no pixel).
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    camera_from_frame = optical.inverse()
    in_camera = pts @ camera_from_frame.rotation.T + camera_from_frame.translation
    rvec, _ = cv2.Rodrigues(camera_from_frame.rotation)
    pixels, _ = cv2.projectPoints(pts, rvec, camera_from_frame.translation, intrinsics.matrix, None)
    pixels = pixels.reshape(-1, 2)
    pixels[in_camera[:, 2] <= 1e-6] = np.nan
    return np.asarray(pixels)


def sphere_ray(intrinsics: CameraIntrinsics, u: float, v: float, radius_px: float) -> tuple[FloatArray, float]:
    """Direction (optical frame, unit) to the centre of a sphere whose image is centred at (u, v)
    with radius ``radius_px`` [px], and the sphere's angular radius α [rad].

    Off the optical axis a sphere images as an ellipse stretched away from the principal point, and
    its centre is not the image of the sphere's centre. The sphere's tangent cone is symmetric
    about the ray to the centre, so that ray bisects the rays to the two image points at ±radius
    along the radial direction; α is half their angle, and the range is r_b / sin α (≈ f·r_b/radius).
    """
    offset = np.array([u - intrinsics.cx, v - intrinsics.cy])
    norm = float(np.linalg.norm(offset))
    radial = offset / norm if norm > 1e-9 else np.array([1.0, 0.0])
    centre = np.array([u, v])
    edges = intrinsics.rays(np.vstack([centre - radius_px * radial, centre + radius_px * radial]))
    axis = edges[0] + edges[1]
    alpha = 0.5 * math.acos(float(np.clip(edges[0] @ edges[1], -1.0, 1.0)))
    return np.asarray(axis / np.linalg.norm(axis)), alpha


def intersect_height(origin: FloatArray, direction: FloatArray, height: float) -> FloatArray | None:
    """Where the ray origin + s·direction (s > 0) meets the plane z = ``height`` [m]; None if it does not."""
    if not direction[2] < -1e-9:  # parallel, pointing up or NaN: with the camera above the plane, no hit
        return None
    s = (height - origin[2]) / direction[2]
    return np.asarray(origin + s * direction) if s > 0.0 else None


#: Half-size [m] of the finite floor that stands in for an infinite plane in the camera's renderer.
#: MuJoCo draws an infinite plane as a fixed 200×200-quad grid out to ±97 m here (past the far clip
#: plane), and llvmpipe transforms and lights all 160 000 vertices every frame, most of them outside
#: the view. A 64 m plane looks the same (it only ends in the last pixel rows below the horizon) and
#: is far beyond any SPL field; one as large as the grid did not keep the texture's phase.
FLOOR_HALF_SIZE = 64.0
#: Grid spacing of that floor, MuJoCo's plane size[2] [m] (half a grid cell): 16 m cells, 8×8 quads.
#: The fixed-function lighting is per vertex and its specular term depends on where the vertex
#: is, so larger cells shade the floor a little differently: at most 2 grey levels here (the camera
#: test bounds it).
FLOOR_CELL = 8.0


def _context_model(model: mujoco.MjModel, antialias: bool) -> tuple[mujoco.MjModel, dict[int, tuple[bool, bool]]]:
    """A copy of ``model`` to build the camera renderer's OpenGL context from, and its infinite planes.

    The context (display lists, offscreen buffer) is all that comes from the copy; the scene is
    still built from the simulation's own model each frame. Changes against the model: infinite
    planes become finite ones (:data:`FLOOR_HALF_SIZE`, :data:`FLOOR_CELL`), and without
    ``antialias`` no multisampling. Each plane's geom id maps to which of its x, y half-sizes
    were infinite.
    """
    context_model = copy.copy(model)  # MjModel's copy is a deep copy (mj_copyModel)
    if not antialias:
        context_model.vis.quality.offsamples = 0
    planes: dict[int, tuple[bool, bool]] = {}
    for g in range(model.ngeom):
        size = model.geom_size[g]
        infinite = (bool(size[0] <= 0.0), bool(size[1] <= 0.0))
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE and any(infinite):
            context_model.geom_size[g, :2] = np.where(infinite, FLOOR_HALF_SIZE, size[:2])
            context_model.geom_size[g, 2] = FLOOR_CELL
            planes[g] = infinite
    return context_model, planes


class CameraRenderer:
    """Offscreen renderer of NAO's head cameras (one OpenGL context reused for both).

    The scene is posed on a private ``MjData`` from the simulation's ``qpos`` (forward
    kinematics only), so an image matches the encoders of the same instant and the simulation's
    own data is never written. Only the camera asked for is rendered, at the configured size.
    The OpenGL context comes from :func:`_context_model` (a finite floor, no multisampling unless
    ``config.antialias``): in software rendering a frame costs a third (bottom camera) to an
    eighth (top camera, which sees far) of what it costs with MuJoCo's defaults, and the image
    differs from theirs by at most 2 grey levels apart from the anti-aliased edges.

    A frame can be taken in two halves, :meth:`expose` then :meth:`develop`. ``expose`` poses the
    scene, submits it and flushes it to the driver; the software rasteriser (llvmpipe) draws it on
    its own threads while the caller goes on, and ``develop`` reads the pixels back, ~0.2 ms
    instead of the ~2.5 ms a synchronous read waits (``benchmarks/bench_vision.py``). The image
    depends only on the exposed ``qpos``, so it is the same whenever it is developed.
    :meth:`render` does both at once.

    Args:
        sim: the simulation whose scene is rendered.
        config: image size (the scene's offscreen buffer must be at least as large).
    """

    def __init__(self, sim: Simulation, config: CameraConfig) -> None:
        self.sim = sim
        self.config = config
        model = sim.model
        names = [model.camera(i).name for i in range(model.ncam)]
        missing = [c for c in CAMERA_NAMES if c not in names]
        if missing:
            raise ConfigError(f"the scene has no camera {missing}; it has {names}")
        buffer = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if config.width > buffer[0] or config.height > buffer[1]:
            raise ConfigError(f"camera image {config.width}×{config.height} exceeds the scene's offscreen buffer "
                              f"{buffer[0]}×{buffer[1]} (visual/global offwidth, offheight)")
        self._data = mujoco.MjData(model)
        context_model, self._planes = _context_model(model, config.antialias)
        self._gl = mujoco.GLContext(config.width, config.height)
        self._gl.make_current()
        from OpenGL import GL  # after the context exists: PyOpenGL binds to MuJoCo's GL platform

        self._gl_flush = GL.glFlush
        self._context: mujoco.MjrContext | None = mujoco.MjrContext(
            context_model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._scene = mujoco.MjvScene(model, maxgeom=10_000)
        self._rect = mujoco.MjrRect(0, 0, config.width, config.height)
        self._exposed = False
        self._option = mujoco.MjvOption()
        self._cameras: dict[str, mujoco.MjvCamera] = {}
        for c in CAMERA_NAMES:
            camera = mujoco.MjvCamera()
            camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
            camera.fixedcamid = model.camera(c).id
            self._cameras[c] = camera
        self._intrinsics = {c: CameraIntrinsics.from_fovy(math.radians(float(model.camera(c).fovy[0])),
                                                          config.width, config.height) for c in CAMERA_NAMES}

    def intrinsics(self, camera: str) -> CameraIntrinsics:
        """Intrinsics of ``camera`` at the configured resolution."""
        try:
            return self._intrinsics[camera]
        except KeyError:
            raise UnknownNameError("camera", camera, CAMERA_NAMES) from None

    def render(self, camera: str, qpos: FloatArray | None = None) -> ImageArray:
        """The RGB image (H×W×3, uint8) that ``camera`` sees at ``qpos`` (default: the simulation's now)."""
        self.expose(camera, qpos)
        return self.develop()

    def expose(self, camera: str, qpos: FloatArray | None = None) -> None:
        """Start the frame ``camera`` sees at ``qpos`` (default: the simulation's now); :meth:`develop`
        returns it. A frame exposed and not developed is dropped."""
        if camera not in CAMERA_NAMES:
            raise UnknownNameError("camera", camera, CAMERA_NAMES)
        if self._context is None:
            raise ConfigError("the camera renderer is closed")
        model, data = self.sim.model, self._data
        data.qpos[:] = self.sim.data.qpos if qpos is None else qpos
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        mujoco.mjv_updateScene(model, data, self._option, None, self._cameras[camera],
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        self._scale_plane_textures(self._scene)
        self._gl.make_current()
        mujoco.mjr_render(self._rect, self._scene, self._context)
        self._gl_flush()  # hand the frame to the rasteriser now, not at the read
        self._exposed = True

    def develop(self) -> ImageArray:
        """The RGB image (H×W×3, uint8) of the last :meth:`expose` (waits for the rasteriser)."""
        if not self._exposed or self._context is None:
            raise ConfigError("no camera frame is exposed: call expose(camera) first")
        self._exposed = False
        image = np.empty((self.config.height, self.config.width, 3), dtype=np.uint8)
        self._gl.make_current()
        mujoco.mjr_readPixels(image, None, self._rect, self._context)
        return np.flipud(image).copy()  # OpenGL's rows start at the bottom

    def _scale_plane_textures(self, scene: mujoco.MjvScene) -> None:
        """Keep the texture of the planes drawn finite as it is on the infinite plane.

        MuJoCo repeats a finite plane's texture relative to the plane's half-size and an infinite
        plane's relative to metres, so the repeat of each infinite direction is scaled by
        :data:`FLOOR_HALF_SIZE`. The scene copies ``texrepeat`` from the material at every update,
        so this never compounds.
        """
        model, planes = self.sim.model, self._planes
        left = len(planes)
        for i in range(scene.ngeom):  # the planes come first (world geoms, model order): stop after them
            if left == 0:
                break
            geom = scene.geoms[i]
            if geom.objtype != mujoco.mjtObj.mjOBJ_GEOM or geom.objid not in planes:
                continue
            left -= 1
            material = model.geom_matid[geom.objid]
            if material >= 0:
                repeat = model.mat_texrepeat[material]
                geom.texrepeat[:] = np.where(planes[geom.objid], repeat * FLOOR_HALF_SIZE, repeat)

    def close(self) -> None:
        """Free the OpenGL context (a second call does nothing)."""
        if self._context is None:
            return
        with self._gl.as_current():  # a no-op once EGL has shut down (interpreter exit)
            self._context.free()
        self._context = None
        self._gl.free()

    def __del__(self) -> None:
        # The MuJoCo context must be freed while its OpenGL context is alive and current.
        if getattr(self, "_context", None) is not None:
            self.close()

    def __enter__(self) -> CameraRenderer:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
