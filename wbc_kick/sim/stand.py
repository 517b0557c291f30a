"""The standing demo: hold the ``stand`` keyframe with the servos."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.model.sensors import SensorReading
from wbc_kick.sim.loop import ClosedLoop
from wbc_kick.sim.recording import TrajectoryRecorder
from wbc_kick.sim.video import VideoRecorder
from wbc_kick.sim.world import SimConfig, Simulation


class HoldPose:
    """A controller that commands a fixed posture (25 targets [rad])."""

    def __init__(self, targets: np.ndarray) -> None:
        self.targets = np.asarray(targets, dtype=float).copy()

    def __call__(self, reading: SensorReading) -> np.ndarray:
        return self.targets


def run_stand(duration: float = 10.0, config: SimConfig | None = None, video: Path | None = None,
              trajectory: Path | None = None) -> dict[str, Any]:
    """Stand for ``duration`` seconds; return the JSON summary (``fell``, ``duration_s``, ...)."""
    sim = Simulation(config)
    recorder = TrajectoryRecorder() if trajectory is not None else None
    video_rec = VideoRecorder(sim, video) if video is not None else None
    loop = ClosedLoop(sim, HoldPose(sim.target), recorder=recorder, video=video_rec)
    stats = loop.run(duration)
    loop.close(trajectory)
    return {
        "fell": stats.fell,
        "duration_s": round(stats.duration_s, 6),
        "realtime_factor": round(stats.realtime_factor, 2),
        "com_margin_min_m": round(stats.com_margin_min_m, 6),
        "ticks": stats.ticks,
        "seed": sim.config.seed,
        "ball": sim.config.ball,
        "mujoco_warnings": stats.warnings,
        "video": str(video) if video else None,
        "trajectory": str(trajectory) if trajectory else None,
    }
