"""The closed loop: sensors → controller → servos, every control tick, with recording."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

from wbc_kick.errors import ConfigError
from wbc_kick.model.sensors import Controller
from wbc_kick.sim.recording import TrajectoryRecorder, VideoRecorder
from wbc_kick.sim.world import Simulation


@dataclass(frozen=True)
class RunStats:
    """Outcome of a closed-loop run.

    Attributes:
        duration_s: simulated time [s].
        wall_s: wall-clock time of the loop [s].
        realtime_factor: duration / wall time.
        fell: whether the robot fell.
        com_margin_min_m: smallest signed CoM distance inside the support polygon [m].
        ticks: control ticks run.
        warnings: MuJoCo warnings (name → count).
    """

    duration_s: float
    wall_s: float
    realtime_factor: float
    fell: bool
    com_margin_min_m: float
    ticks: int
    warnings: dict[str, int]


def run_closed_loop(sim: Simulation, controller: Controller, duration: float,
                    recorder: TrajectoryRecorder | None = None, video: VideoRecorder | None = None,
                    stop_on_fall: bool = True) -> RunStats:
    """Run ``controller`` for ``duration`` seconds of simulated time [s]."""
    if not (math.isfinite(duration) and duration >= 0.0):
        raise ConfigError(f"duration must be a finite number of seconds ≥ 0, got {duration!r}")
    ticks = round(duration / sim.config.control_dt)
    reading = sim.read_sensors()
    margin_min = math.inf
    fell = False
    t0 = time.perf_counter()
    start = sim.time
    done = 0
    for _ in range(ticks):
        command = controller(reading)
        reading = sim.step(command)
        done += 1
        margin_min = min(margin_min, sim.com_margin())
        if recorder is not None:
            recorder.record(sim, reading, command)
        if video is not None:
            video.maybe_capture()
        if sim.fallen():
            fell = True
            if stop_on_fall:
                break
    wall = time.perf_counter() - t0
    simulated = sim.time - start
    return RunStats(duration_s=simulated, wall_s=wall, realtime_factor=simulated / wall if wall > 0 else math.inf,
                    fell=fell, com_margin_min_m=margin_min if done else sim.com_margin(), ticks=done,
                    warnings=sim.warnings())


def save_outputs(recorder: TrajectoryRecorder | None, trajectory: Path | None, video: VideoRecorder | None) -> None:
    """Write the recorded trajectory and video, if any."""
    if recorder is not None and trajectory is not None:
        recorder.save(trajectory)
    if video is not None:
        video.close()
