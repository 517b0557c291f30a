"""The camera observer in closed loop with the head, its Kalman filter, and the head's limits."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pinocchio as pin
import pytest

from wbc_kick.errors import ConfigError, UnknownNameError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.frames import support_from_world, transform_direction, transform_point
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import BallEstimate
from wbc_kick.perception.ball_filter import BallFilterConfig, BallKalmanFilter
from wbc_kick.perception.camera import CameraConfig
from wbc_kick.perception.camera_observer import CameraObserver
from wbc_kick.perception.head import HEAD_PITCH_LIMITS, HeadConfig, HeadController, limits_for_yaw
from wbc_kick.sim.world import NoiseConfig, SimConfig, Simulation

HEAD = [nd.ACTUATED_JOINT_NAMES.index("HeadYaw"), nd.ACTUATED_JOINT_NAMES.index("HeadPitch")]


@pytest.fixture(scope="module")
def kin() -> NaoKinematics:
    return NaoKinematics()


class _Loop:
    """The standing robot holding its pose, the head following the observer's target."""

    def __init__(self, kin: NaoKinematics, ball_xy: tuple[float, float], config: CameraConfig | None = None,
                 sim_config: SimConfig | None = None, velocity_xy: tuple[float, float] = (0.0, 0.0),
                 keep_frames: bool = True) -> None:
        self.sim = Simulation(sim_config)
        self.to_world = support_from_world(*self.sim.sole_pose("right")).inverse()
        radius = self.sim.ball.radius
        self.sim.set_ball(transform_point(self.to_world, [*ball_xy, radius]),
                          transform_direction(self.to_world, [*velocity_xy, 0.0]))
        self.observer = CameraObserver(self.sim, kin, self.sim.config.ball, config or CameraConfig(),
                                       keep_frames=keep_frames)
        self.command = self.sim.target.copy()
        self.reading = self.sim.read_sensors()

    def truth(self) -> np.ndarray:
        return transform_point(support_from_world(*self.sim.sole_pose("right")), self.sim.ball_position())

    def truth_velocity(self) -> np.ndarray:
        return transform_direction(support_from_world(*self.sim.sole_pose("right")), self.sim.ball_velocity())

    def step(self) -> tuple[BallEstimate, np.ndarray]:
        estimate = self.observer.observe(self.reading, "right")
        truth = self.truth()
        self.command[HEAD] = self.observer.head_target()
        self.reading = self.sim.step(self.command)
        return estimate, truth

    def run(self, seconds: float) -> list[tuple[float, BallEstimate, np.ndarray]]:
        out = []
        for _ in range(round(seconds / self.sim.config.control_dt)):
            t = self.reading.time
            estimate, truth = self.step()
            out.append((t, estimate, truth))
        return out

    def close(self) -> None:
        self.observer.close()


def _finite(estimate: BallEstimate) -> bool:
    return bool(np.all(np.isfinite(estimate.position)) and np.all(np.isfinite(estimate.velocity)))


# ---------------------------------------------------------------- perception in closed loop


def test_frames_developed_a_tick_later_give_the_same_estimates(kin: NaoKinematics) -> None:
    """Without ``keep_frames`` a frame is exposed at capture and developed when its detection is
    due (the rasteriser draws it meanwhile); the estimates are bit for bit those of frames
    developed at once, and so are the counters (the frame in flight at the end counted by close)."""
    runs = []
    for keep_frames in (True, False):
        loop = _Loop(kin, (0.30, -0.05), sim_config=SimConfig(noise=NoiseConfig.realistic()),
                     velocity_xy=(-0.3, 0.1), keep_frames=keep_frames)
        try:
            history = loop.run(1.0)
        finally:
            loop.close()  # a frame still in flight is developed and counted
        runs.append(([(e.position.copy(), e.velocity.copy(), e.valid) for _, e, _ in history],
                     dataclasses.asdict(loop.observer.stats)))
    (at_once, stats_at_once), (later, stats_later) = runs
    assert stats_later == stats_at_once and stats_later["frames_processed"] >= 25
    assert sum(valid for _, _, valid in later) > 50
    for a, b in zip(at_once, later, strict=True):
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
        assert a[2] == b[2]


@pytest.mark.parametrize("ball_xy, sensors", [
    ((0.16, 0.10), NoiseConfig()),
    ((0.30, -0.05), NoiseConfig.realistic()),
    ((0.50, 0.15), NoiseConfig()),
])
def test_ball_at_rest_is_acquired_and_located_within_1_cm(kin: NaoKinematics, ball_xy: tuple[float, float],
                                                          sensors: NoiseConfig) -> None:
    loop = _Loop(kin, ball_xy, sim_config=SimConfig(noise=sensors))
    try:
        history = loop.run(1.3)
    finally:
        loop.close()
    first_valid = next(t for t, e, _ in history if e.valid)
    assert first_valid < 0.3  # the search pose already sees the ground in front of the feet
    errors = [np.linalg.norm(e.position[:2] - truth[:2]) for t, e, truth in history if t > first_valid + 0.3]
    assert len(errors) > 50
    assert np.median(errors) <= 0.01
    assert all(e.valid and _finite(e) for t, e, _ in history if t > first_valid)
    speeds = [np.linalg.norm(e.velocity) for t, e, _ in history if t > first_valid + 0.3]
    assert max(speeds) < 0.1  # a ball at rest does not seem to roll
    stats = loop.observer.stats
    assert loop.observer.frames_processed >= 35  # 30 Hz over 1.3 s, dropouts excepted
    assert loop.observer.detections_missed <= 5
    assert stats.errors == 0
    yaw, pitch = loop.observer.head_target()
    low, high = limits_for_yaw(yaw)
    assert low <= pitch <= high


def test_rolling_ball_is_tracked_despite_the_latency(kin: NaoKinematics) -> None:
    loop = _Loop(kin, (0.35, 0.25), velocity_xy=(0.0, -0.8))  # across the front, left to right
    latency_ticks = round(loop.observer.config.latency_s / loop.sim.config.control_dt)
    truths: list[np.ndarray] = []
    errors_now, errors_delayed, velocity_errors = [], [], []
    try:
        for _ in range(100):
            t, velocity = loop.reading.time, loop.truth_velocity()
            estimate, truth = loop.step()
            truths.append(truth)
            if t > 0.4:
                errors_now.append(np.linalg.norm(estimate.position[:2] - truth[:2]))
                errors_delayed.append(np.linalg.norm(estimate.position[:2] - truths[-1 - latency_ticks][:2]))
                velocity_errors.append(np.linalg.norm(estimate.velocity[:2] - velocity[:2]))
    finally:
        loop.close()
    # The output is predicted to "now": much closer to where the ball is than to where it was
    # when the frame was captured (what an uncompensated observer would report).
    assert np.median(errors_now) < 0.006
    assert np.median(errors_now) < 0.5 * np.median(errors_delayed)
    assert np.median(velocity_errors) < 0.08


def test_far_ball_is_watched_with_the_top_camera(kin: NaoKinematics) -> None:
    loop = _Loop(kin, (1.3, 0.1))
    try:
        history = loop.run(1.2)
    finally:
        loop.close()
    assert loop.observer.head.camera == "CameraTop"
    assert loop.observer.stats.frames_per_camera["CameraTop"] > 20
    errors = [np.linalg.norm(e.position[:2] - truth[:2]) for t, e, truth in history if t > 0.8]
    assert errors and history[-1][1].valid
    assert np.median(errors) < 0.04  # 1 px ≈ 1.5 cm along the ground at 1.3 m
    assert loop.observer.last_frame is not None and loop.observer.last_frame.shape == (240, 320, 3)


# ---------------------------------------------------------------- dropouts, loss, never NaN


def test_dropouts_are_bridged_then_the_ball_is_lost(kin: NaoKinematics) -> None:
    loop = _Loop(kin, (0.2, 0.08), CameraConfig(dropout_probability=0.0))
    try:
        loop.run(0.6)
        estimate, _ = loop.step()
        assert estimate.valid
        observer = loop.observer
        observer.config = dataclasses.replace(observer.config, dropout_probability=1.0)
        dropped_before = observer.stats.frames_dropped
        timeout = observer.filter.config.lost_timeout_s
        history = loop.run(timeout + 0.3)
    finally:
        loop.close()
    assert observer.stats.frames_dropped - dropped_before >= 20
    assert all(_finite(e) for _, e, _ in history)
    bridged = [(e, truth) for t, e, truth in history if e.age_s < timeout - 0.05]
    lost = [e for t, e, _ in history if e.age_s > timeout + 1e-6]
    assert bridged and lost
    # The still ball's prediction drifts with the velocity estimate's noise: within 1 cm for the
    # first 0.5 s of a dropout, within 2 cm until the ball is lost.
    assert all(e.valid for e, _ in bridged)
    assert all(np.linalg.norm(e.position[:2] - truth[:2]) < (0.01 if e.age_s < 0.5 else 0.02) for e, truth in bridged)
    assert not any(e.valid for e in lost)


def test_before_any_detection_the_estimate_is_invalid_zeros(kin: NaoKinematics) -> None:
    loop = _Loop(kin, (-0.5, 0.0))  # behind the robot: never seen
    try:
        history = loop.run(0.3)
    finally:
        loop.close()
    for _, estimate, _ in history:
        assert not estimate.valid
        np.testing.assert_array_equal(estimate.position, np.zeros(3))
        np.testing.assert_array_equal(estimate.velocity, np.zeros(3))
    assert loop.observer.detections_missed == loop.observer.frames_processed > 0
    assert loop.observer.head_target() == (0.0, 0.45)  # the search pose


def test_bad_readings_never_raise_nor_give_nan(kin: NaoKinematics) -> None:
    loop = _Loop(kin, (0.2, 0.05))
    try:
        loop.run(0.5)
        good = loop.reading
        broken = dataclasses.replace(good, time=good.time + 0.05, joint_positions=np.full_like(good.joint_positions,
                                                                                                np.nan))
        for reading, support in ((broken, "right"), (good, "middle"),
                                 (dataclasses.replace(good, imu_orientation=np.full(4, np.nan)), "right")):
            estimate = loop.observer.observe(reading, support)
            assert _finite(estimate)
            yaw, pitch = loop.observer.head_target()
            assert math.isfinite(yaw) and math.isfinite(pitch)
        assert loop.observer.stats.errors >= 1 and loop.observer.last_error is not None
    finally:
        loop.close()


def test_observer_rejects_a_ball_other_than_the_simulated_one(kin: NaoKinematics) -> None:
    sim = Simulation()
    with pytest.raises(ConfigError, match="spl"):
        CameraObserver(sim, kin, "spl")
    with pytest.raises(UnknownNameError, match="orange"):
        CameraObserver(sim, kin, "football")


# ---------------------------------------------------------------- the filter alone


def test_filter_gates_an_outlier_and_restarts_on_a_jump() -> None:
    f = BallKalmanFilter(BallFilterConfig(reinit_after=3))
    covariance = np.eye(2) * 1e-6
    assert f.update(0.0, np.array([0.2, 0.1]), covariance) == "initialised"
    for k in range(1, 10):
        assert f.update(k / 30, np.array([0.2, 0.1]), covariance) == "accepted"
    assert f.update(10 / 30, np.array([0.5, 0.1]), covariance) == "gated"
    assert f.predict(11 / 30)[0][0] == pytest.approx(0.2, abs=1e-3)
    assert f.update(11 / 30, np.array([0.5, 0.1]), covariance) == "gated"
    assert f.update(12 / 30, np.array([0.5, 0.1]), covariance) == "initialised"
    assert f.predict(12 / 30)[0][0] == pytest.approx(0.5)
    assert f.update(11 / 30, np.array([0.5, 0.1]), covariance) == "stale"
    assert f.update(13 / 30, np.array([np.nan, 0.1]), covariance) == "invalid"
    timeout = f.config.lost_timeout_s
    assert f.lost(12 / 30 + timeout - 0.01) is False and f.lost(12 / 30 + timeout + 0.01) is True


def test_filter_config_is_validated() -> None:
    with pytest.raises(ConfigError, match="lost_timeout_s"):
        BallFilterConfig(lost_timeout_s=0.0)
    with pytest.raises(ConfigError, match="reinit_after"):
        BallFilterConfig(reinit_after=0)


# ---------------------------------------------------------------- head limits


def test_pitch_limits_at_the_table_points() -> None:
    for yaw, low, high in HEAD_PITCH_LIMITS:
        for signed in (yaw, -yaw):
            got_low, got_high = limits_for_yaw(signed)
            assert got_low == pytest.approx(max(low, -0.672))
            assert got_high == pytest.approx(min(high, 0.5149))


def test_pitch_limits_between_the_table_points_are_linear() -> None:
    table = np.asarray(HEAD_PITCH_LIMITS)
    for (y0, lo0, hi0), (y1, lo1, hi1) in itertools.pairwise(table):
        for s in (0.25, 0.5, 0.75):
            low, high = limits_for_yaw(-(y0 + s * (y1 - y0)))
            assert low == pytest.approx(max(lo0 + s * (lo1 - lo0), -0.672))
            assert high == pytest.approx(min(hi0 + s * (hi1 - hi0), 0.5149))
    # The anti-collision limits are tighter than the joint's range at large yaw.
    assert limits_for_yaw(1.5)[1] < 0.25 and limits_for_yaw(1.5)[0] > -0.35


def test_head_targets_stay_within_limits_and_rate() -> None:
    config = HeadConfig(max_speed=2.0)
    head = HeadController(config)
    rng = np.random.default_rng(5)
    previous = head.target
    yaw_joint = next(j for j in nd.JOINTS if j.name == "HeadYaw")
    for k in range(400):
        ball = rng.uniform([-1.0, -1.5, -0.4], [2.0, 1.5, 0.2]) if k % 50 else None
        yaw, pitch = head.update(k * 0.01, ball)
        low, high = limits_for_yaw(yaw)
        assert yaw_joint.lower <= yaw <= yaw_joint.upper
        assert low - 1e-12 <= pitch <= high + 1e-12
        assert abs(yaw - previous[0]) <= 0.02 + 1e-12 and abs(pitch - previous[1]) <= 0.02 + 1e-12
        previous = (yaw, pitch)


def test_auto_camera_switches_with_hysteresis() -> None:
    head = HeadController(HeadConfig(near_distance=0.7, hysteresis=0.05))
    neck_height = 0.1265
    for distance, expected in ((0.3, "CameraBottom"), (0.72, "CameraBottom"), (0.8, "CameraTop"),
                               (0.68, "CameraTop"), (0.6, "CameraBottom")):
        head.update(0.0, np.array([distance, 0.0, -0.3 - neck_height]))
        assert head.camera == expected
    fixed = HeadController(camera="CameraTop")
    fixed.update(0.0, np.array([0.2, 0.0, -0.4]))
    assert fixed.camera == "CameraTop"
    with pytest.raises(UnknownNameError):
        HeadController(camera="CameraSide")


def test_changing_the_support_foot_re_expresses_the_track(kin: NaoKinematics) -> None:
    loop = _Loop(kin, (0.2, 0.05), CameraConfig(dropout_probability=0.0))
    try:
        loop.run(0.5)
        right = loop.observer.observe(loop.reading, "right")
        left = loop.observer.observe(loop.reading, "left")
    finally:
        loop.close()
    # Stand: the left sole is 0.10 m to the left of the right one.
    assert right.valid and left.valid
    np.testing.assert_allclose(left.position[:2], right.position[:2] - np.array([0.0, 0.10]), atol=0.003)


def test_measured_poses_place_only_the_frames_they_need(kin: NaoKinematics) -> None:
    """The torso alone and the two camera frames are the numbers of placing every frame."""
    import pinocchio as pin

    from wbc_kick.control.stabilizer import measured_com
    from wbc_kick.model.stance import root_at_sole
    from wbc_kick.perception.camera_observer import MeasuredKinematics

    measured = MeasuredKinematics(kin)
    rng = np.random.default_rng(5)
    joints = kin.naoqi_from_q(kin.random_configuration(rng))
    imu = np.array([0.999, 0.02, -0.03, 0.01]) / np.linalg.norm([0.999, 0.02, -0.03, 0.01])
    poses = measured.poses(joints, imu, "right")
    data = kin.model.createData()
    q = root_at_sole(kin, kin.q_from_naoqi(joints), "right")
    pin.framesForwardKinematics(kin.model, data, q)
    tilted = pin.SE3(measured_com(np.eye(3), data.oMi[1].rotation, imu), np.zeros(3))
    assert np.array_equal(measured.torso(joints, imu, "right").homogeneous, (tilted * data.oMi[1]).homogeneous)
    assert np.array_equal(poses.torso.homogeneous, (tilted * data.oMi[1]).homogeneous)
    for camera, pose in poses.cameras.items():
        frame = data.oMf[kin.frame_id(f"{camera}_frame")]
        assert np.array_equal(pose.homogeneous, (tilted * frame).homogeneous), camera


def test_the_ground_truth_observer_is_the_support_frame_transform():
    """GroundTruthObserver (written out on floats) against support_from_world applied to the
    simulator's ball: a rolling ball, the real soles, then a sole turned by 0.7 rad and tilted."""
    from wbc_kick.perception.ground_truth import GroundTruthObserver
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    session = KickSession(KickSetup())
    sim = session.sim
    sim.set_ball(np.array([0.3, -0.2, 0.04]), np.array([0.7, 0.4, 0.0]))
    for _ in range(3):
        session.step()
    observer = GroundTruthObserver(sim)
    turned = pin.rpy.rpyToMatrix(0.05, -0.08, 0.7)
    poses = [sim.sole_pose("left"), sim.sole_pose("right"), (turned, np.array([0.02, -0.07, 0.011]))]
    for rotation, position in poses:
        sim.sole_pose = lambda side, pose=(rotation, position): (pose[0].copy(), pose[1].copy())  # type: ignore[method-assign]
        estimate = observer.observe(session.reading, "left")
        transform = support_from_world(rotation, position)
        np.testing.assert_allclose(estimate.position, transform_point(transform, sim.ball_position()), atol=1e-14)
        np.testing.assert_allclose(estimate.velocity, transform_direction(transform, sim.ball_velocity()), atol=1e-14)
        assert estimate.valid
