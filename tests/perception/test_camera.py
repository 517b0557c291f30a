"""The head cameras: configuration errors, pinhole geometry, rendering, and the measured camera pose."""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from wbc_kick.errors import ConfigError, UnknownNameError, WbcKickError
from wbc_kick.model.frames import support_from_world
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.perception.camera import (
    CAMERA_NAMES,
    LINK_FROM_OPTICAL,
    CameraConfig,
    CameraIntrinsics,
    CameraRenderer,
    intersect_height,
    optical_pose,
    project_points,
    sphere_ray,
)
from wbc_kick.perception.camera_observer import MeasuredKinematics
from wbc_kick.sim.world import Simulation

# ---------------------------------------------------------------- configuration


def test_default_config_is_nao_like() -> None:
    config = CameraConfig()
    assert (config.camera, config.width, config.height, config.rate_hz) == ("auto", 320, 240, 30.0)
    assert config.latency_s == pytest.approx(1.0 / 30.0)


def test_unknown_camera_name_lists_the_valid_ones() -> None:
    with pytest.raises(UnknownNameError) as info:
        CameraConfig(camera="CameraFront")
    message = str(info.value)
    assert "CameraFront" in message
    for name in ("CameraTop", "CameraBottom", "auto"):
        assert name in message


@pytest.mark.parametrize("field, value", [
    ("width", 0), ("height", 0), ("width", -320), ("height", 2.5), ("rate_hz", 0.0), ("rate_hz", -30.0),
    ("rate_hz", math.nan), ("latency_frames", -1), ("pixel_noise_px", -0.1), ("dropout_probability", 1.5),
])
def test_bad_numbers_are_config_errors(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match=field):
        CameraConfig(**{field: value})  # type: ignore[arg-type]
    assert issubclass(ConfigError, WbcKickError)


def test_image_larger_than_the_offscreen_buffer_is_refused() -> None:
    with pytest.raises(ConfigError, match="offscreen buffer"):
        CameraRenderer(Simulation(), CameraConfig(width=4000, height=3000))


# ---------------------------------------------------------------- pinhole geometry


def test_intrinsics_follow_from_fovy() -> None:
    k = CameraIntrinsics.from_fovy(math.radians(47.64), 320, 240)
    assert k.focal == pytest.approx(120.0 / math.tan(math.radians(47.64) / 2.0))
    assert (k.cx, k.cy) == (159.5, 119.5)
    # The top and bottom rows' centres are half a pixel inside the vertical field of view.
    top = k.rays(np.array([[k.cx, -0.5]]))[0]
    assert math.degrees(math.atan2(-top[1], top[2])) == pytest.approx(47.64 / 2.0)


def test_projection_and_rays_are_inverse() -> None:
    k = CameraIntrinsics.from_fovy(math.radians(47.64), 320, 240)
    rotation = pin.rpy.rpyToMatrix(0.1, -0.2, 0.3) @ LINK_FROM_OPTICAL
    optical = pin.SE3(rotation, np.array([0.05, -0.02, 0.45]))
    rng = np.random.default_rng(3)
    pixels = rng.uniform([0.0, 0.0], [319.0, 239.0], (20, 2))
    rays = k.rays(pixels)
    points = optical.translation + rng.uniform(0.2, 2.0, (20, 1)) * (rays @ optical.rotation.T)
    np.testing.assert_allclose(project_points(points, optical, k), pixels, atol=1e-6)
    behind = optical.translation - optical.rotation[:, 2]
    assert np.all(np.isnan(project_points(behind, optical, k)))


def test_sphere_ray_hits_the_centre_of_an_off_axis_sphere() -> None:
    """The image of a sphere off the axis is centred outward of the centre's image; the ray is not."""
    k = CameraIntrinsics.from_fovy(math.radians(47.64), 320, 240)
    centre = np.array([0.15, 0.1, 0.5])  # optical frame, about 20° off the axis
    radius = 0.0325
    direction = centre / np.linalg.norm(centre)
    alpha = math.asin(radius / np.linalg.norm(centre))
    # The two tangent rays in the plane of the optical axis and the centre, at ±α.
    axis = np.cross([0.0, 0.0, 1.0], direction)
    axis /= np.linalg.norm(axis)
    edges = [pin.exp3(axis * s * alpha) @ direction for s in (-1.0, 1.0)]
    ends = project_points(np.array(edges), pin.SE3.Identity(), k)
    middle = ends.mean(axis=0)
    ray, measured_alpha = sphere_ray(k, middle[0], middle[1], 0.5 * float(np.linalg.norm(ends[1] - ends[0])))
    assert np.linalg.norm(project_points(centre, pin.SE3.Identity(), k)[0] - middle) > 0.3  # the offset is real
    assert math.degrees(math.acos(float(ray @ direction))) < 1e-3
    assert measured_alpha == pytest.approx(alpha, rel=1e-3)


def test_ray_plane_intersection() -> None:
    origin = np.array([0.0, 0.0, 0.5])
    hit = intersect_height(origin, np.array([1.0, 0.0, -1.0]), 0.05)
    assert hit is not None
    np.testing.assert_allclose(hit, [0.45, 0.0, 0.05])
    assert intersect_height(origin, np.array([1.0, 0.0, 0.1]), 0.05) is None
    assert intersect_height(origin, np.array([1.0, 0.0, 0.0]), 0.05) is None


# ---------------------------------------------------------------- rendering and pose


@pytest.fixture(scope="module")
def sim_and_renderer() -> tuple[Simulation, CameraRenderer]:
    sim = Simulation()
    renderer = CameraRenderer(sim, CameraConfig())
    yield sim, renderer
    renderer.close()


def _set_head(sim: Simulation, yaw: float, pitch: float) -> None:
    sim.data.qpos[sim.model.joint("HeadYaw").qposadr[0]] = yaw
    sim.data.qpos[sim.model.joint("HeadPitch").qposadr[0]] = pitch
    mujoco.mj_forward(sim.model, sim.data)


def test_render_gives_rgb_frames_of_the_configured_size(sim_and_renderer: tuple[Simulation, CameraRenderer]) -> None:
    sim, renderer = sim_and_renderer
    sim.reset()
    top, bottom = renderer.render("CameraTop"), renderer.render("CameraBottom")
    for image in (top, bottom):
        assert image.shape == (240, 320, 3) and image.dtype == np.uint8
    # The top camera looks at the horizon (sky above), the bottom one at the carpet only.
    assert top[:40].mean(axis=(0, 1))[2] > top[:40].mean(axis=(0, 1))[1]
    assert bottom.mean(axis=(0, 1))[1] > bottom.mean(axis=(0, 1))[2]
    with pytest.raises(UnknownNameError, match="CameraTop"):
        renderer.render("CameraSide")


def _plain_render(sim: Simulation, camera: str, offsamples: int) -> np.ndarray:
    """What MuJoCo's own renderer shows (infinite floor) with ``offsamples`` multisamples."""
    model = copy.copy(sim.model)
    model.vis.quality.offsamples = offsamples
    renderer = mujoco.Renderer(model, height=240, width=320)
    data = mujoco.MjData(sim.model)
    data.qpos[:] = sim.data.qpos
    mujoco.mj_kinematics(sim.model, data)
    mujoco.mj_camlight(sim.model, data)
    renderer.update_scene(data, camera=camera)
    image = renderer.render().copy()
    renderer.close()
    return image


@pytest.mark.parametrize("yaw, pitch", [(0.0, 0.0), (0.6, 0.45), (-1.2, -0.5)])
def test_the_finite_floor_renders_like_the_infinite_one(
        sim_and_renderer: tuple[Simulation, CameraRenderer], yaw: float, pitch: float) -> None:
    """The 64 m floor of the camera's context looks like MuJoCo's infinite plane (same texture
    scale and phase, shading within 2 grey levels), also when rendered again (no compounding)."""
    sim, renderer = sim_and_renderer
    sim.reset()
    _set_head(sim, yaw, pitch)
    for camera in CAMERA_NAMES:
        image = renderer.render(camera)
        np.testing.assert_array_equal(renderer.render(camera), image)
        difference = np.abs(image.astype(int) - _plain_render(sim, camera, offsamples=0)).max(axis=2)
        assert np.mean(difference > 2) < 1e-3, camera  # a few pixels far off, where the floor ends
        assert np.mean(difference > 0) < 0.05, camera


def test_antialias_uses_the_scene_multisampling() -> None:
    """With ``antialias`` the image is MuJoCo's multisampled one (edges blended); without, edges are hard."""
    sim = Simulation()
    _set_head(sim, 0.0, 0.0)  # the top camera sees the horizon: a long edge
    with CameraRenderer(sim, CameraConfig(antialias=True)) as smooth, CameraRenderer(sim, CameraConfig()) as hard:
        plain = _plain_render(sim, "CameraTop", offsamples=sim.model.vis.quality.offsamples)
        smooth_image, hard_image = smooth.render("CameraTop"), hard.render("CameraTop")
    assert sim.model.vis.quality.offsamples == 4  # the copies changed, not the simulation's model
    assert np.mean(np.abs(smooth_image.astype(int) - plain).max(axis=2) > 2) < 1e-3
    assert np.mean(np.any(smooth_image != hard_image, axis=2)) > 1e-3


def test_an_exposed_frame_shows_the_exposed_instant(sim_and_renderer: tuple[Simulation, CameraRenderer]) -> None:
    """expose + develop is render; the image is of the instant exposed, however the simulation
    moves before the development, and a qpos given is rendered as it is; developing twice is refused."""
    sim, renderer = sim_and_renderer
    sim.reset()
    _set_head(sim, 0.3, 0.4)
    then = sim.data.qpos.copy()
    expected = renderer.render("CameraBottom")
    renderer.expose("CameraBottom")
    _set_head(sim, -0.6, 0.0)
    np.testing.assert_array_equal(renderer.develop(), expected)
    np.testing.assert_array_equal(renderer.render("CameraBottom", then), expected)
    assert np.any(renderer.render("CameraBottom") != expected)  # the head did turn
    with pytest.raises(ConfigError, match="expose"):
        renderer.develop()


def test_rendering_does_not_touch_the_simulation(sim_and_renderer: tuple[Simulation, CameraRenderer]) -> None:
    sim, renderer = sim_and_renderer
    sim.reset()
    before = (sim.data.qpos.copy(), sim.data.xpos.copy(), sim.data.time)
    renderer.render("CameraBottom")
    np.testing.assert_array_equal(sim.data.qpos, before[0])
    np.testing.assert_array_equal(sim.data.xpos, before[1])
    assert sim.data.time == before[2]


@pytest.mark.parametrize("yaw, pitch", [(0.0, 0.0), (0.5, 0.3), (-0.8, -0.4), (1.5, 0.15)])
def test_measured_camera_pose_matches_the_rendered_camera(
        sim_and_renderer: tuple[Simulation, CameraRenderer], yaw: float, pitch: float) -> None:
    """URDF camera frames (what the observer uses) and MuJoCo cameras (what renders) agree."""
    sim, _ = sim_and_renderer
    sim.reset()
    _set_head(sim, yaw, pitch)
    reading = sim.read_sensors()
    poses = MeasuredKinematics(NaoKinematics()).poses(reading.joint_positions, reading.imu_orientation, "right")
    to_support = support_from_world(*sim.sole_pose("right"))
    for camera in CAMERA_NAMES:
        cam = sim.data.cam(camera)
        # MuJoCo camera axes: x image right, y image up, z backwards = optical (x, −y, −z).
        rendered = pin.SE3(to_support.rotation @ cam.xmat.reshape(3, 3) @ np.diag([1.0, -1.0, -1.0]),
                           to_support.act(cam.xpos))
        measured = optical_pose(poses.cameras[camera])
        # Σ_sup's origin is on the floor; the keyframe's sole rests 0.5 mm above it.
        np.testing.assert_allclose(measured.translation, rendered.translation, atol=1e-3)
        np.testing.assert_allclose(measured.rotation, rendered.rotation, atol=1e-6)
