"""Stage 2 of the reachable space (paper §III, second step): verify every stage-1 cell in physics.

Standing on the support foot under the stabiliser in MuJoCo, the controller moves the kicking
foot's kick point through the stage-1 cells of one z-layer in a serpentine order, dwelling
``dwell_ticks`` at each. For every cell it records the point actually reached (from the
encoders, i.e. what the robot itself would measure) and whether balance held (no fall, the
measured CoM no further outside the support polygon than the controller's break-off margin).
A cell is physically reachable when balance held and the reached point is within
``tolerance`` of the cell centre. After a fall the episode restarts from the stand pose.

The controller's posture reference near each cell is that cell's stage-1 joint solution (the
grid being verified carries them, ``KickConfig.cell_posture`` on; the kicks themselves run with it
off, see there; ``PhysicalGridSpec.cell_posture`` False verifies with the kick's own posture). Every
visited cell gets a reason code (:data:`wbc_kick.reach.grid_file.CELL_REASONS`): ok, fell, com_margin,
qp_failure, collision (the kicking leg's geoms touched the support leg's in MuJoCo) or short; a
short cell also records the joint whose limit stopped the toe (``blocked_joint``: the joint at a
limit whose toe-Jacobian column points most along the remaining toe error). Cells stage 1 rejected
keep their stage-1 reason.

Layers run in parallel processes (joblib) and each layer is deterministic, so the result does
not depend on the number of processes.

A physical grid can be *extended* instead of regenerated: given the grid it extends, only the
stage-1 cells that grid never visited are verified (each layer's new cells in one serpentine
episode of their own), and every other cell keeps its verdict. Stage 1 gaining cells (its
turned-in pass) so leaves the cells the kicks and the kick model were measured on as they were;
a regeneration would change them with every change of the controller since.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig, TaskWeights
from wbc_kick.control.sources import HeldToeTarget
from wbc_kick.control.tick import tick_kinematics
from wbc_kick.errors import ConfigError
from wbc_kick.model.stance import TOE_FRAME, other_foot, root_at_sole
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_file import CELL_REASONS
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

GENERATOR_VERSION = "3"


@dataclass(frozen=True)
class PhysicalGridSpec:
    """Settings of the stage-2 verification.

    Attributes:
        dwell_ticks: control ticks spent at each cell (10 ms each).
        tolerance: largest distance reached point ↔ cell centre for a verified cell [m]: 1.5 cell
            edges, so a kept cell is one the controller actually puts the toe in or next to.
        mismatch: model-mismatch preset of the simulated robot ("none": the nominal robot).
        seed: seed of the simulation (noise, mismatch).
        yaw_momentum: weight of the tick's vertical angular momentum task [per (kg·m²/s)²] while
            verifying (None: the kick's default, ``TaskWeights.yaw_momentum``). The committed grids
            were verified at 2, the default then; at today's 20 the toe is slower to settle, and
            half the cells end an 8-tick dwell more than 15 mm short (``benchmarks/grid_recheck.py``).
        cell_posture: the controller's legs follow each cell's stage-1 posture (True, how every
            committed grid was verified), or hold the kick's own posture strategy (False, as the kicks
            run: legs towards the one-leg stance, the stand's CoM height, the sole straight ahead).
    """

    dwell_ticks: int = 8
    tolerance: float = 0.015
    mismatch: str = "none"
    seed: int = 0
    yaw_momentum: float | None = None
    cell_posture: bool = True

    def __post_init__(self) -> None:
        if self.dwell_ticks < 1:
            raise ConfigError(f"dwell_ticks must be ≥ 1, got {self.dwell_ticks}")
        if not (math.isfinite(self.tolerance) and self.tolerance > 0):
            raise ConfigError(f"tolerance must be a finite number > 0 m, got {self.tolerance!r}")
        if self.yaw_momentum is not None and not (math.isfinite(self.yaw_momentum) and self.yaw_momentum >= 0):
            raise ConfigError(f"yaw_momentum must be a finite weight ≥ 0 or None, got {self.yaw_momentum!r}")

    @property
    def weights(self) -> TaskWeights:
        """The verifying controller's task weights: the kick's, with ``yaw_momentum`` where given."""
        default = TaskWeights()
        return default if self.yaw_momentum is None else replace(default, yaw_momentum=self.yaw_momentum)


def _serpentine(cells: NDArray[np.int64]) -> NDArray[np.int64]:
    """Cells of one layer ordered row by row, alternating the direction of each row."""
    order = np.lexsort((cells[:, 1], cells[:, 0]))
    cells = cells[order]
    out = []
    for n, i in enumerate(np.unique(cells[:, 0])):
        row = cells[cells[:, 0] == i]
        out.append(row if n % 2 == 0 else row[::-1])
    return np.vstack(out) if out else cells


#: A joint this close to a limit [rad] counts as sitting on it.
LIMIT_EPS = 1e-3


def _new_session(grid: ReachableGrid, spec: PhysicalGridSpec) -> tuple[KickSession, HeldToeTarget]:
    """A session standing on the support foot, in retraction, its toe held where the target says
    (the foot is placed cell by cell; no ball is planned for), with the postures of ``grid``."""
    config = KickConfig(hold_retraction=True, retraction_mode="argmax", cell_posture=spec.cell_posture,
                        weights=spec.weights)
    setup = KickSetup(ball_xy=(0.6, 0.0), foot=grid.foot, config=config, mismatch=spec.mismatch, seed=spec.seed,
                      grid_stage="kinematic")
    target = HeldToeTarget()
    session = KickSession(setup, toe_source=target, posture_grid=grid)
    while session.phase != "retraction" and not session.finished:
        session.step()
    return session, target


def _measured_toe(session: KickSession) -> FloatArray:
    c = session.controller
    q = root_at_sole(c.kin, c.kin.q_from_naoqi(session.reading.joint_positions), c.support)
    return np.asarray(c.kin.frame_position(q, TOE_FRAME[c.foot]))


def _leg_geoms(session, foot: str) -> list[int]:  # type: ignore[no-untyped-def]
    model = session.sim.model
    prefixes = ("l_ankle", "LTibia", "LThigh") if foot == "left" else ("r_ankle", "RTibia", "RThigh")
    return [g for g in range(model.ngeom) if (model.geom(g).name or "").startswith(prefixes)]


def _legs_touch(session, kick_geoms: list[int], support_geoms: list[int]) -> bool:  # type: ignore[no-untyped-def]
    """Whether a kicking-foot/shank geom touches or penetrates a support-leg geom (MuJoCo distance ≤ 0)."""
    import mujoco

    model, data = session.sim.model, session.sim.data
    fromto = np.zeros(6)
    return any(mujoco.mj_geomDistance(model, data, a, b, 0.01, fromto) <= 0.0
               for a in kick_geoms for b in support_geoms)


def _blocking_joint(controller, target: FloatArray) -> int:  # type: ignore[no-untyped-def]
    """±(j + 1) for the joint j at its upper (+) / lower (−) limit whose toe-Jacobian column points
    most along the remaining toe error (the controller's model), 0 if none is at a limit in that way."""
    u = controller.u
    tk = tick_kinematics(controller.kin, u, controller.support)
    push = tk.J_toe.T @ (np.asarray(target) - tk.toe)  # d(‖error‖²)/dΔu ∝ −push: a joint wants Δu ∝ push
    at_upper = (u >= controller.upper - LIMIT_EPS) & (push > 0)
    at_lower = (u <= controller.lower + LIMIT_EPS) & (push < 0)
    blocked = at_upper | at_lower
    if not blocked.any():
        return 0
    j = int(np.argmax(np.where(blocked, np.abs(push), -1.0)))
    return (j + 1) if at_upper[j] else -(j + 1)


@dataclass(frozen=True)
class LayerVerification:
    """Stage-2 result of one z-layer (nx, ny): kept cells, reached points, reason codes, blocking joints."""

    layer: int
    ok: NDArray[np.bool_]
    reached: FloatArray
    reason: NDArray[np.uint8]
    blocked_joint: NDArray[np.int8]


def verify_layer(grid: ReachableGrid, layer: int, spec: PhysicalGridSpec,
                 only: NDArray[np.bool_] | None = None) -> LayerVerification:
    """Verify the reachable cells of one z-layer (``only``: just these cells of the layer, (nx, ny))."""
    nx, ny, _ = grid.shape
    ok = np.zeros((nx, ny), dtype=bool)
    reached = np.full((nx, ny, 3), np.nan)
    reason = np.full((nx, ny), CELL_REASONS.index("not_kinematic"), dtype=np.uint8)
    if grid.reason is not None:
        reason[:] = np.where(grid.occupancy[:, :, layer], reason, grid.reason[:, :, layer])
    blocked = np.zeros((nx, ny), dtype=np.int8)
    cells = np.argwhere(grid.occupancy[:, :, layer] & (True if only is None else only))
    if not len(cells):
        return LayerVerification(layer, ok, reached, reason, blocked)
    session, target = _new_session(grid, spec)
    kick_geoms = [g for g in _leg_geoms(session, grid.foot) if "Thigh" not in (session.sim.model.geom(g).name or "")]
    support_geoms = _leg_geoms(session, other_foot(grid.foot))
    for i, j in _serpentine(cells):
        if session.fell or not session.controller.active or session.controller.abort_reason is not None:
            session, target = _new_session(grid, spec)  # a broken-off episode would mark the next cells too
        centre = grid.cell_center((int(i), int(j), layer))
        target.move_to(centre)
        fell = touched = False
        for _ in range(spec.dwell_ticks):
            session.step()
            fell |= session.fell
            touched |= _legs_touch(session, kick_geoms, support_geoms)
        abort = session.controller.abort_reason
        point = _measured_toe(session)
        reached[i, j] = point
        short = float(np.linalg.norm(point - centre)) > spec.tolerance
        if fell:
            why = "fell"
        elif abort is not None:
            why = abort if abort in CELL_REASONS else "com_margin" if "com" in abort else "qp_failure"
        elif touched:
            why = "collision"
        elif short:
            why = "short"
            blocked[i, j] = _blocking_joint(session.controller, centre)
        else:
            why = "ok"
        reason[i, j] = CELL_REASONS.index(why)
        ok[i, j] = why == "ok"
    return LayerVerification(layer, ok, reached, reason, blocked)


def generate_physical_grid(kinematic: ReachableGrid, spec: PhysicalGridSpec | None = None, jobs: int = -1,
                           progress: bool = True, layers: list[int] | None = None,
                           extend: ReachableGrid | None = None) -> ReachableGrid:
    """The stage-2 grid from a stage-1 grid (layers in parallel, with a progress bar).

    ``layers``: verify only these z-layers (a partial grid for measurements; None = all).
    ``extend``: a physical grid of the same cells to extend (module doc); only the stage-1 cells it
    never visited are verified."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    if kinematic.stage != "kinematic":
        raise ConfigError(f"stage 2 starts from a kinematic grid, got stage {kinematic.stage!r}")
    spec = spec or PhysicalGridSpec()
    occupancy = np.zeros(kinematic.shape, dtype=bool)
    reached = np.full((*kinematic.shape, 3), np.nan)
    reason = np.full(kinematic.shape, CELL_REASONS.index("not_kinematic"), dtype=np.uint8)
    if kinematic.reason is not None:
        reason[:] = kinematic.reason
    blocked = np.zeros(kinematic.shape, dtype=np.int8)
    all_layers = range(kinematic.shape[2]) if layers is None else layers
    new = kinematic.occupancy.copy()
    if extend is not None:
        new &= _unvisited(extend, kinematic)
        occupancy, reached = extend.occupancy.copy(), np.array(extend.reached)
        reason, blocked = np.array(extend.reason), np.array(extend.blocked_joint)
    todo = [k for k in all_layers if new[:, :, k].any()]
    results: Iterator[LayerVerification] = Parallel(n_jobs=jobs, return_as="generator_unordered")(
        delayed(verify_layer)(kinematic, k, spec, new[:, :, k]) for k in todo)
    for result in tqdm(results, total=len(todo), desc=f"physical grid ({kinematic.foot})", disable=not progress):
        k, cells = result.layer, new[:, :, result.layer]
        occupancy[cells, k] = result.ok[cells]
        reached[cells, k] = result.reached[cells]
        reason[cells, k] = result.reason[cells]
        blocked[cells, k] = result.blocked_joint[cells]
    if layers is not None:  # a partial run: layers not verified are marked untested
        for k in set(range(kinematic.shape[2])) - set(layers):
            reason[:, :, k] = np.where(kinematic.occupancy[:, :, k], CELL_REASONS.index("untested"), reason[:, :, k])
    meta = {**kinematic.meta, "verified_from": "kinematic", "dwell_ticks": spec.dwell_ticks,
            "tolerance_m": spec.tolerance, "mismatch": spec.mismatch, "seed": spec.seed,
            "yaw_momentum_weight": spec.weights.yaw_momentum, "cell_posture": spec.cell_posture,
            "support_foot": other_foot(kinematic.foot),
            "kinematic_cells": kinematic.reachable_count}
    if layers is not None:
        meta["layers_verified"] = sorted(int(k) for k in layers)
    if extend is not None:
        earlier = extend.meta.get("extensions", [])
        meta["extensions"] = [*earlier, {"cells_verified": int(new.sum()), "cells_kept": int(occupancy[new].sum()),
                                         "kinematic_generator_version": kinematic.generator_version}]
    return ReachableGrid(occupancy=occupancy, origin=kinematic.origin, resolution=kinematic.resolution,
                         stage="physical", foot=kinematic.foot, model_hash=kinematic.model_hash,
                         generator_version=GENERATOR_VERSION, reached=reached, meta=meta,
                         postures=kinematic.postures, reason=reason, blocked_joint=blocked,
                         required_yaw=kinematic.required_yaw)


def _unvisited(extend: ReachableGrid, kinematic: ReachableGrid) -> NDArray[np.bool_]:
    """The cells ``extend`` (a physical grid of the same box and foot) never visited: no reached point."""
    same = (extend.stage == "physical" and extend.foot == kinematic.foot and extend.shape == kinematic.shape
            and np.allclose(extend.origin, kinematic.origin) and extend.resolution == kinematic.resolution)
    if not same or extend.reached is None or extend.reason is None or extend.blocked_joint is None:
        raise ConfigError("the grid to extend must be a physical grid with reached points, reasons and blocking "
                          f"joints, of the same foot ({kinematic.foot}) and cells as the kinematic grid")
    return ~np.all(np.isfinite(extend.reached), axis=-1)
