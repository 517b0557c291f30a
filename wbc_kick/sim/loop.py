"""The one closed loop: sensors → controller → servos, every control tick, with recording.

:class:`ClosedLoop` steps one tick at a time (a :class:`~wbc_kick.session.kick_session.KickSession`
scores around it); :meth:`ClosedLoop.run` runs it for a duration or until a condition holds.
The stand demo, the kick session and the benchmark all run through it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError
from wbc_kick.model.sensors import Controller, SensorReading
from wbc_kick.sim.recording import TrajectoryRecorder
from wbc_kick.sim.video import VideoRecorder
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


class ClosedLoop:
    """``controller`` closed around ``sim``, one control tick per :meth:`step`.

    Args:
        sim: the simulated world.
        controller: sensor reading → 25 servo targets [rad].
        recorder, video: optional recordings, fed every tick.
        track_margin: follow the smallest CoM margin in the feet's polygon (ground truth) every tick.
    """

    def __init__(self, sim: Simulation, controller: Controller, recorder: TrajectoryRecorder | None = None,
                 video: VideoRecorder | None = None, track_margin: bool = True) -> None:
        self.sim = sim
        self.controller = controller
        self.recorder = recorder
        self.video = video
        self.reading: SensorReading = sim.read_sensors()
        self.fell = False
        self.ticks = 0
        self.wall_s = 0.0
        self.com_margin_min = math.inf
        self.track_margin = track_margin
        self._push: tuple[float, FloatArray] | None = None

    def push(self, force_n: FloatArray, duration_s: float) -> None:
        """Apply ``force_n`` [N] (world frame) to the torso for the next ``duration_s`` [s]."""
        self._push = (self.sim.time + duration_s, np.asarray(force_n, dtype=float))

    def step(self) -> SensorReading:
        """One control tick: command from the last reading, physics, recordings; the new reading."""
        started = time.perf_counter()
        command = self.controller(self.reading)
        if self._push is not None:
            until, force = self._push
            active = self.sim.time < until - 1e-9
            self.sim.set_torso_force(force if active else np.zeros(3))
            self._push = self._push if active else None
        self.reading = self.sim.step(command)
        self.ticks += 1
        if self.track_margin:
            self.com_margin_min = min(self.com_margin_min, self.sim.com_margin())
        if self.recorder is not None:
            self.recorder.record(self.sim, self.reading, command)
        if self.video is not None:
            self.video.maybe_capture()
        self.fell = self.fell or self.sim.fallen()
        self.wall_s += time.perf_counter() - started
        return self.reading

    def run(self, duration: float | None = None, until: Callable[[], bool] | None = None,
            step: Callable[[], object] | None = None, max_ticks: int | None = None,
            stop_on_fall: bool = True) -> RunStats:
        """Step for ``duration`` [s] of simulated time, or until ``until()`` holds (checked before
        each tick), at most ``max_ticks`` ticks. ``step`` replaces :meth:`step` (a session that
        scores around each tick)."""
        if duration is not None and not (math.isfinite(duration) and duration >= 0.0):
            raise ConfigError(f"duration must be a finite number of seconds ≥ 0, got {duration!r}")
        limit = round(duration / self.sim.config.control_dt) if duration is not None else None
        if max_ticks is not None:
            limit = max_ticks if limit is None else min(limit, max_ticks)
        tick = step or self.step
        start, ticks0, wall0 = self.sim.time, self.ticks, self.wall_s
        while limit is None or self.ticks - ticks0 < limit:
            if (until is not None and until()) or (stop_on_fall and self.fell):
                break
            tick()
        wall = self.wall_s - wall0
        simulated = self.sim.time - start
        return RunStats(duration_s=simulated, wall_s=wall, realtime_factor=simulated / wall if wall > 0 else math.inf,
                        fell=self.fell, com_margin_min_m=self.com_margin_min if self.ticks else self.sim.com_margin(),
                        ticks=self.ticks - ticks0, warnings=self.sim.warnings())

    def close(self, trajectory: Path | None) -> None:
        """Write the recorded trajectory (to ``trajectory``) and the video, if any."""
        if self.recorder is not None and trajectory is not None:
            self.recorder.save(trajectory)
        if self.video is not None:
            self.video.close()
            self.video = None


def run_closed_loop(sim: Simulation, controller: Controller, duration: float,
                    recorder: TrajectoryRecorder | None = None, video: VideoRecorder | None = None,
                    stop_on_fall: bool = True) -> RunStats:
    """Run ``controller`` for ``duration`` seconds of simulated time [s]."""
    return ClosedLoop(sim, controller, recorder, video).run(duration, stop_on_fall=stop_on_fall)
