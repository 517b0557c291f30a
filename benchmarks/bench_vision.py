"""Vision benchmark: per-frame cost of render, detection and projection, what a frame costs the
control loop when it is exposed and developed a tick later (the observer's way) against a
synchronous render, the ball localisation error with and without multisampling, and what the
camera observer costs a standing simulation (real-time factor with the observer on vs off, same run).

Prints medians and p99, and ratios against peers measured in the same run (these machines are
noisy; compare ratios, not absolute times). Rendering is offscreen (``MUJOCO_GL=egl``).

    MUJOCO_GL=egl python benchmarks/bench_vision.py [--frames 300] [--seconds 3] [--repeats 3] [--points 80]
        [--ball orange] [--controller-ms 0.75] [--json PATH]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shlex
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # imported after MUJOCO_GL is set
import numpy as np

from wbc_kick.bench.setup import machine_info
from wbc_kick.model import nao_data as nd
from wbc_kick.model.frames import support_from_world, transform_point
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.perception.camera import CameraConfig, CameraRenderer, optical_pose
from wbc_kick.perception.camera_observer import CameraObserver, MeasuredKinematics, locate_ball
from wbc_kick.perception.detection import detect_ball
from wbc_kick.sim.world import SimConfig, Simulation

HEAD = [nd.ACTUATED_JOINT_NAMES.index("HeadYaw"), nd.ACTUATED_JOINT_NAMES.index("HeadPitch")]


def _percentiles(samples: list[float]) -> dict[str, float]:
    arr = np.asarray(samples)
    return {"p50": float(np.median(arr)), "p99": float(np.percentile(arr, 99)), "max": float(arr.max())}


def _scene(ball: str) -> Simulation:
    """The stand keyframe, the ball 0.2 m ahead, the head pitched so the bottom camera sees it."""
    sim = Simulation(SimConfig(ball=ball))
    to_world = support_from_world(*sim.sole_pose("right")).inverse()
    sim.set_ball(transform_point(to_world, [0.2, 0.08, sim.ball.radius]))
    sim.data.qpos[sim.model.joint("HeadYaw").qposadr[0]] = 0.1
    sim.data.qpos[sim.model.joint("HeadPitch").qposadr[0]] = 0.45
    mujoco.mj_forward(sim.model, sim.data)
    return sim


def frame_stages(frames: int, ball: str) -> dict[str, object]:
    """Time of each stage per frame [ms]: render (both cameras), detect, project (kinematics + ray)."""
    sim = _scene(ball)
    config = CameraConfig()
    measured = MeasuredKinematics(NaoKinematics())
    reading = sim.read_sensors()
    times: dict[str, list[float]] = {"render_bottom_ms": [], "render_top_ms": [], "detect_ms": [],
                                     "project_ms": []}
    misses = 0
    with CameraRenderer(sim, config) as renderer:
        intrinsics = renderer.intrinsics("CameraBottom")
        for _ in range(frames):
            t0 = time.perf_counter()
            renderer.render("CameraTop")
            t1 = time.perf_counter()
            image = renderer.render("CameraBottom")
            t2 = time.perf_counter()
            detection = detect_ball(image, ball)
            t3 = time.perf_counter()
            if detection is None:
                misses += 1
                continue
            poses = measured.poses(reading.joint_positions, reading.imu_orientation, "right")
            locate_ball(detection, optical_pose(poses.cameras["CameraBottom"]), intrinsics, sim.ball.radius, 0.58)
            t4 = time.perf_counter()
            for key, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
                times[key].append(dt * 1e3)
    stats = {key: _percentiles(values) for key, values in times.items()}
    render = stats["render_bottom_ms"]["p50"]
    return {**stats, "misses": misses, "frames": frames,
            "ratio_detect_vs_render_p50": stats["detect_ms"]["p50"] / render,
            "ratio_project_vs_render_p50": stats["project_ms"]["p50"] / render}


def _busy(seconds: float) -> None:
    """Keep this thread computing for ``seconds`` (a stand-in for the controller's tick)."""
    end = time.perf_counter() + seconds
    a = np.ones(64)
    while time.perf_counter() < end:
        a = a * 1.0000001


def overlapped_frames(frames: int, ball: str, controller_ms: float) -> dict[str, object]:
    """A frame's cost to the loop [ms]: exposed, three control ticks (physics plus ``controller_ms``
    of computing on this thread, the controller's stand-in), developed; against a synchronous render
    of the same camera, alternated frame by frame in one run.

    The software rasteriser draws an exposed frame on its own threads while the loop goes on, so
    only the exposure (scene update and submission) and the read-back are the loop's cost.
    """
    sim = _scene(ball)
    command = sim.target.copy()
    times: dict[str, list[float]] = {"sync_render_ms": [], "expose_ms": [], "develop_ms": [], "ticks_ms": []}
    with CameraRenderer(sim, CameraConfig()) as renderer:
        for _ in range(frames):
            t0 = time.perf_counter()
            renderer.render("CameraBottom")
            t1 = time.perf_counter()
            renderer.expose("CameraBottom")
            t2 = time.perf_counter()
            for _ in range(3):  # 30 Hz frames, 100 Hz ticks
                _busy(controller_ms * 1e-3)
                sim.step(command)
            t3 = time.perf_counter()
            renderer.develop()
            t4 = time.perf_counter()
            for key, dt in zip(times, (t1 - t0, t2 - t1, t4 - t3, t3 - t2), strict=True):
                times[key].append(dt * 1e3)
    stats = {key: _percentiles(values) for key, values in times.items()}
    loop_cost = np.asarray(times["expose_ms"]) + np.asarray(times["develop_ms"])
    return {**stats, "exposed_frame_ms": _percentiles(list(loop_cost)), "frames": frames,
            "controller_ms": controller_ms,
            "ratio_exposed_vs_sync_p50": float(np.median(loop_cost) / stats["sync_render_ms"]["p50"])}


def localisation_error(points: int, ball: str) -> dict[str, object]:
    """Ball localisation error [mm] from rendered frames, with and without multisampling.

    The ball is placed at ``points`` seeded places in front of the robot (Σ_sup of the right foot,
    x 0.13–0.24 m, y −0.05…0.15 m), the head turned to it; the bottom camera's frame is detected and
    projected (no pixel noise added) and compared with the true ball centre.
    """
    rng = np.random.default_rng(1)
    places = [(rng.uniform(0.13, 0.24), rng.uniform(-0.05, 0.15)) for _ in range(points)]
    measured = MeasuredKinematics(NaoKinematics())
    out: dict[str, object] = {}
    for antialias in (True, False):
        sim = Simulation(SimConfig(ball=ball))
        to_world = support_from_world(*sim.sole_pose("right")).inverse()
        errors, misses = [], 0
        with CameraRenderer(sim, CameraConfig(antialias=antialias)) as renderer:
            intrinsics = renderer.intrinsics("CameraBottom")
            for x, y in places:
                sim.set_ball(transform_point(to_world, [x, y, sim.ball.radius]))
                sim.data.qpos[sim.model.joint("HeadYaw").qposadr[0]] = float(np.arctan2(y - 0.05, x))
                sim.data.qpos[sim.model.joint("HeadPitch").qposadr[0]] = 0.45
                mujoco.mj_forward(sim.model, sim.data)
                reading = sim.read_sensors()
                detection = detect_ball(renderer.render("CameraBottom"), ball)
                poses = measured.poses(reading.joint_positions, reading.imu_orientation, "right")
                sighting = None if detection is None else locate_ball(
                    detection, optical_pose(poses.cameras["CameraBottom"]), intrinsics, sim.ball.radius, 0.58)
                if sighting is None:
                    misses += 1
                    continue
                errors.append(1e3 * float(np.linalg.norm(np.asarray(sighting.position)[:2] - (x, y))))
        out[f"antialias_{str(antialias).lower()}"] = {**_percentiles(errors), "misses": misses, "points": points}
    return out


def standing_rtf(seconds: float, repeats: int, ball: str) -> dict[str, object]:
    """RTF of the standing harness (servos hold the keyframe) without and with the camera observer."""
    kin = NaoKinematics()
    off, on, frames = [], [], []
    for _ in range(repeats):
        sim = _scene(ball)
        command = sim.target.copy()
        reading = sim.read_sensors()
        ticks = round(seconds / sim.config.control_dt)
        t0 = time.perf_counter()
        for _ in range(ticks):
            reading = sim.step(command)
        off.append(seconds / (time.perf_counter() - t0))

        sim = _scene(ball)
        observer = CameraObserver(sim, kin, ball, CameraConfig())
        command = sim.target.copy()
        reading = sim.read_sensors()
        t0 = time.perf_counter()
        for _ in range(ticks):
            observer.observe(reading, "right")
            command[HEAD] = observer.head_target()
            reading = sim.step(command)
        on.append(seconds / (time.perf_counter() - t0))
        frames.append(observer.frames_processed)
        observer.close()
    return {"rtf_observer_off_median": float(np.median(off)), "rtf_observer_on_median": float(np.median(on)),
            "ratio_on_vs_off": float(np.median(on) / np.median(off)), "frames_processed_per_run": frames}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--ball", default="orange", choices=["orange", "spl"])
    parser.add_argument("--points", type=int, default=80, help="ball places of the localisation error")
    parser.add_argument("--controller-ms", type=float, default=0.75,
                        help="stand-in controller tick between an exposure and its development [ms] "
                             "(the default kick's tick p50 is about 0.65-0.75 ms)")
    parser.add_argument("--json", type=Path, help="also write the result, with the command, date and machine")
    args = parser.parse_args()
    if args.json is not None and not args.json.parent.is_dir():
        parser.error(f"--json: folder {args.json.parent} does not exist")
    result = {"frame_stages": frame_stages(args.frames, args.ball),
              "overlapped_frames": overlapped_frames(args.frames, args.ball, args.controller_ms),
              "localisation_error_mm": localisation_error(args.points, args.ball),
              "standing": standing_rtf(args.seconds, args.repeats, args.ball)}
    print(json.dumps(result, indent=2))
    if args.json is not None:
        command = "MUJOCO_GL=egl python benchmarks/bench_vision.py " + shlex.join(sys.argv[1:])
        stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
        args.json.write_text(json.dumps({"command": command, "date": stamp, "machine": machine_info(), **result},
                                        indent=2) + "\n")


if __name__ == "__main__":
    main()
