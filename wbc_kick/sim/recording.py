"""Trajectory recording (npz / csv) and headless video of a simulation."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.sensors import FSR_NAMES, SensorReading
from wbc_kick.sim.world import Simulation

VIDEO_SUFFIXES = (".mp4", ".gif")


class TrajectoryRecorder:
    """Collects one row per control tick: truth (joints, CoM, soles, ball), sensors and commands.

    ``save`` writes ``.npz`` (one array per channel, numpy) or ``.csv`` (one column per scalar,
    pandas ``read_csv``). Channel names: ``time``, ``qpos`` (26, NAOqi order), ``com`` (3),
    ``l_sole``/``r_sole`` (3), ``ball`` (3), ``torso`` (3), ``sensor_*``, ``command`` (25) and any
    extra scalar channels a caller adds with ``extra``.
    """

    def __init__(self) -> None:
        self._rows: dict[str, list[Any]] = {}

    def __len__(self) -> int:
        return len(self._rows.get("time", []))

    def _add(self, key: str, value: Any) -> None:
        self._rows.setdefault(key, []).append(np.asarray(value, dtype=float).copy())

    def record(self, sim: Simulation, reading: SensorReading, command: FloatArray,
               extra: dict[str, float] | None = None) -> None:
        """Append the state after a tick."""
        self._add("time", sim.time)
        self._add("qpos", sim.data.qpos[sim._joint_qpos])
        self._add("com", sim.com())
        self._add("l_sole", sim.sole_pose("left")[1])
        self._add("r_sole", sim.sole_pose("right")[1])
        self._add("torso", sim.torso_pose()[1])
        self._add("ball", sim.ball_position())
        self._add("sensor_joint_positions", reading.joint_positions)
        self._add("sensor_gyro", reading.gyro)
        self._add("sensor_accelerometer", reading.accelerometer)
        self._add("sensor_imu_orientation", reading.imu_orientation)
        self._add("sensor_fsr", reading.fsr)
        self._add("command", command)
        for key, value in (extra or {}).items():
            self._add(key, value)

    def arrays(self) -> dict[str, FloatArray]:
        """Channel name → stacked array (ticks first)."""
        return {k: np.stack(v) for k, v in self._rows.items()}

    def _columns(self) -> dict[str, FloatArray]:
        names = {"qpos": nd.JOINT_NAMES, "sensor_joint_positions": nd.JOINT_NAMES, "command": nd.ACTUATED_JOINT_NAMES,
                 "sensor_fsr": FSR_NAMES}
        cols: dict[str, FloatArray] = {}
        for key, arr in self.arrays().items():
            if arr.ndim == 1:
                cols[key] = arr
                continue
            labels = names.get(key) or (("x", "y", "z") if arr.shape[1] == 3 else
                                        ("w", "x", "y", "z") if arr.shape[1] == 4 else
                                        tuple(str(i) for i in range(arr.shape[1])))
            for i, label in enumerate(labels):
                cols[f"{key}.{label}"] = arr[:, i]
        return cols

    def save(self, path: Path) -> Path:
        """Write ``.npz`` or ``.csv`` by suffix."""
        path = Path(path)
        if path.suffix not in (".npz", ".csv"):
            raise ConfigError(f"trajectory file must end in .npz or .csv, got {path.name!r}")
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix == ".npz":
            np.savez_compressed(path, **self.arrays())  # type: ignore[arg-type]
        else:
            cols = self._columns()
            with path.open("w", newline="") as fh:
                writer = csv.writer(fh)
                writer.writerow(cols)
                writer.writerows(zip(*(c.tolist() for c in cols.values()), strict=True))
        return path


class VideoRecorder:
    """Renders the scene offscreen (``MUJOCO_GL=egl``) at ``fps`` and writes an mp4/gif.

    The free camera follows the robot's torso from the front-left.
    """

    def __init__(self, sim: Simulation, path: Path, fps: int = 30, width: int = 640, height: int = 480) -> None:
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
        self.camera.distance, self.camera.azimuth, self.camera.elevation = 1.3, 135.0, -15.0
        self.frames: list[Any] = []
        self._next_time = 0.0

    def maybe_capture(self) -> None:
        """Capture a frame when the simulated time has reached the next frame time."""
        if self.sim.time + 1e-9 < self._next_time:
            return
        self.camera.lookat[:] = self.sim.torso_pose()[1] * (1.0, 1.0, 0.0) + (0.0, 0.0, 0.22)
        self.renderer.update_scene(self.sim.data, camera=self.camera)
        self.frames.append(self.renderer.render().copy())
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
