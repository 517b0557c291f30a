"""Trajectory recording (npz / csv) of a simulation; the video recorder lives in :mod:`wbc_kick.sim.video`."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError
from wbc_kick.model import nao_data as nd
from wbc_kick.model.sensors import FSR_NAMES, SensorReading
from wbc_kick.sim.video import VIDEO_SUFFIXES, VideoRecorder
from wbc_kick.sim.world import Simulation

#: Re-exported: the video recorder used to live here.
__all__ = ["VIDEO_SUFFIXES", "TrajectoryRecorder", "VideoRecorder"]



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
