"""Stage 2 of the reachable space (paper §III, second step): verify every stage-1 cell in physics.

Standing on the support foot under the stabiliser in MuJoCo, the controller moves the kicking
foot's kick point through the stage-1 cells of one z-layer in a serpentine order, dwelling
``dwell_ticks`` at each. For every cell it records the point actually reached (from the
encoders, i.e. what the robot itself would measure) and whether balance held (no fall, the
measured CoM no further outside the support polygon than the controller's break-off margin).
A cell is physically reachable when balance held and the reached point is within
``tolerance`` of the cell centre. After a fall the episode restarts from the stand pose.

Layers run in parallel processes (joblib) and each layer is deterministic, so the result does
not depend on the number of processes.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.sources import HeldToeTarget
from wbc_kick.errors import ConfigError
from wbc_kick.model.stance import TOE_FRAME, other_foot, root_at_sole
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

GENERATOR_VERSION = "2"


@dataclass(frozen=True)
class PhysicalGridSpec:
    """Settings of the stage-2 verification.

    Attributes:
        dwell_ticks: control ticks spent at each cell (10 ms each).
        tolerance: largest distance reached point ↔ cell centre for a verified cell [m]: 1.5 cell
            edges, so a kept cell is one the controller actually puts the toe in or next to.
        mismatch: model-mismatch preset of the simulated robot ("none": the nominal robot).
        seed: seed of the simulation (noise, mismatch).
    """

    dwell_ticks: int = 8
    tolerance: float = 0.015
    mismatch: str = "none"
    seed: int = 0

    def __post_init__(self) -> None:
        if self.dwell_ticks < 1:
            raise ConfigError(f"dwell_ticks must be ≥ 1, got {self.dwell_ticks}")
        if not (math.isfinite(self.tolerance) and self.tolerance > 0):
            raise ConfigError(f"tolerance must be a finite number > 0 m, got {self.tolerance!r}")


def _serpentine(cells: NDArray[np.int64]) -> NDArray[np.int64]:
    """Cells of one layer ordered row by row, alternating the direction of each row."""
    order = np.lexsort((cells[:, 1], cells[:, 0]))
    cells = cells[order]
    out = []
    for n, i in enumerate(np.unique(cells[:, 0])):
        row = cells[cells[:, 0] == i]
        out.append(row if n % 2 == 0 else row[::-1])
    return np.vstack(out) if out else cells


def _new_session(foot: str, spec: PhysicalGridSpec) -> tuple[KickSession, HeldToeTarget]:
    """A session standing on the support foot, in retraction, its toe held where the target says
    (the foot is placed cell by cell; no ball is planned for)."""
    config = KickConfig(hold_retraction=True, retraction_mode="argmax")
    setup = KickSetup(ball_xy=(0.6, 0.0), foot=foot, config=config, mismatch=spec.mismatch, seed=spec.seed,
                      grid_stage="kinematic")
    target = HeldToeTarget()
    session = KickSession(setup, toe_source=target)
    while session.phase != "retraction" and not session.finished:
        session.step()
    return session, target


def _measured_toe(session: KickSession) -> FloatArray:
    c = session.controller
    q = root_at_sole(c.kin, c.kin.q_from_naoqi(session.reading.joint_positions), c.support)
    return np.asarray(c.kin.frame_position(q, TOE_FRAME[c.foot]))


def verify_layer(grid: ReachableGrid, layer: int, spec: PhysicalGridSpec) -> tuple[int, NDArray[np.bool_], FloatArray]:
    """Verify the reachable cells of one z-layer: (layer, ok (nx, ny), reached (nx, ny, 3))."""
    nx, ny, _ = grid.shape
    ok = np.zeros((nx, ny), dtype=bool)
    reached = np.full((nx, ny, 3), np.nan)
    cells = np.argwhere(grid.occupancy[:, :, layer])
    if not len(cells):
        return layer, ok, reached
    session, target = _new_session(grid.foot, spec)
    for i, j in _serpentine(cells):
        if session.fell or not session.controller.active:
            session, target = _new_session(grid.foot, spec)
        centre = grid.cell_center((int(i), int(j), layer))
        target.move_to(centre)
        balanced = True
        for _ in range(spec.dwell_ticks):
            session.step()
            balanced &= not session.fell and session.controller.abort_reason is None
        point = _measured_toe(session)
        reached[i, j] = point
        ok[i, j] = balanced and float(np.linalg.norm(point - centre)) <= spec.tolerance
    return layer, ok, reached


def generate_physical_grid(kinematic: ReachableGrid, spec: PhysicalGridSpec | None = None, jobs: int = -1,
                           progress: bool = True) -> ReachableGrid:
    """The stage-2 grid from a stage-1 grid (layers in parallel, with a progress bar)."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    if kinematic.stage != "kinematic":
        raise ConfigError(f"stage 2 starts from a kinematic grid, got stage {kinematic.stage!r}")
    spec = spec or PhysicalGridSpec()
    occupancy = np.zeros(kinematic.shape, dtype=bool)
    reached = np.full((*kinematic.shape, 3), np.nan)
    layers = [k for k in range(kinematic.shape[2]) if kinematic.occupancy[:, :, k].any()]
    results: Iterator[tuple[int, NDArray[np.bool_], FloatArray]] = Parallel(
        n_jobs=jobs, return_as="generator_unordered")(delayed(verify_layer)(kinematic, k, spec) for k in layers)
    for k, ok, points in tqdm(results, total=len(layers), desc=f"physical grid ({kinematic.foot})",
                              disable=not progress):
        occupancy[:, :, k] = ok
        reached[:, :, k] = points
    meta = {**kinematic.meta, "verified_from": "kinematic", "dwell_ticks": spec.dwell_ticks,
            "tolerance_m": spec.tolerance, "mismatch": spec.mismatch, "seed": spec.seed,
            "support_foot": other_foot(kinematic.foot),
            "kinematic_cells": kinematic.reachable_count}
    return ReachableGrid(occupancy=occupancy, origin=kinematic.origin, resolution=kinematic.resolution,
                         stage="physical", foot=kinematic.foot, model_hash=kinematic.model_hash,
                         generator_version=GENERATOR_VERSION, reached=reached, meta=meta)
