"""Stage 1 of the reachable space (paper §III, first step): a kinematic grid of kick points.

A cell of the grid is a position of the kicking foot's *kick point* (the centre of the round toe
at mid height of the foot, frame ``l_toe``/``r_toe``) in Σ_sup. The grid holds this point
because the paper's foot target p_f (eq 2) is exactly where this point must go.

A cell is reachable when, standing on the other foot (support sole fixed at the origin of Σ_sup):

* damped least-squares IK of both legs (the coupled HipYawPitch as one coordinate, HipRoll,
  HipPitch, KneePitch, AnklePitch, AnkleRoll on each side) puts the kick point within
  ``position_tolerance`` (1 mm) of the cell centre, with the kicking sole parallel to the ground
  (tilt ≤ ``tilt_tolerance``), its yaw free but drawn weakly towards the support sole's (a
  preference that keeps the solution unique, not a limit: real kicks turn the foot), and the CoM
  above the support sole's centroid, so the posture is statically balanced. The paper ignores the
  foot's rotation; we keep the sole flat, which is what a kick along the ground needs;
* every joint is inside its limits (the IK clamps them);
* the kicking foot and shank keep ``collision_margin`` from the support leg's foot, shank and
  thigh (coal distances between the model's collision primitives, through Pinocchio);
* the kicking sole stays above the floor (sole height ≥ 0).

Each z-layer is solved in a fixed serpentine order, warm-starting each cell from the last
solution of that layer (and falling back to fixed seeds), then the cells it missed that have two
or more reachable face neighbours are retried from those neighbours' solutions, so the result
does not depend on how layers are spread over processes. Last, the cells still rejected as
``collision`` are retried with the kicking sole drawn (weight 1) to a yaw turned in towards the
support foot by each of :data:`TURN_IN_YAWS`, from the fixed seeds. In front of the support foot's
toe the straight foot's heel hits the support foot, the turned-in one passes beside it. Those cells
keep the yaw they need in ``required_yaw`` (NaN elsewhere: the yaw is free there), and a kick whose
foot target is such a cell turns the foot to it. The pass runs after the others and seeds no other
cell, so it only adds cells: every cell the earlier passes found keeps its solution.

The grid keeps each reachable cell's joint solution (``postures``, the 25 actuated coordinates):
the controller uses it as its posture reference near that cell, so that it reaches the cell with
the posture the IK found instead of stalling against a joint limit the IK went around. Each cell
also gets a reason code (:data:`wbc_kick.reach.grid_file.CELL_REASONS`: ok, beyond_reach,
no_ik_solution, collision, below_floor).

The bounds come from the kinematics: a box around the stance's kicking hip of half size = leg
length + toe offset + the hip's own travel, cut at the floor. Cells beyond that reach are
rejected before the IK.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import ConfigError
from wbc_kick.geometry import yaw_rotation
from wbc_kick.model import nao_data as nd
from wbc_kick.model.files import model_file
from wbc_kick.model.ik import (
    ComTask,
    FrameOrientationTask,
    FramePositionTask,
    FrameTiltTask,
    PostureTask,
    Task,
    solve_ik,
)
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import (
    SOLE_FRAME,
    TOE_FRAME,
    check_foot,
    other_foot,
    root_at_sole,
    single_support_stance,
    support_centroid,
)
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_file import CELL_REASONS, POSTURE_JOINTS

GENERATOR_VERSION = "4"
#: Thigh + tibia [m] (§1.2): the hip-to-ankle distance with a straight knee.
LEG_LENGTH = 0.100 + 0.1029
#: How far the kicking hip may travel from its stance place when the support leg bends [m].
HIP_TRAVEL = 0.06
#: Weight of the kicking sole's pull towards the support sole's yaw in the IK: small enough that a cell
#: needing a turned foot still converges (1e-2 acted as a yaw limit), large enough to keep the
#: solution unique.
YAW_PREFERENCE = 1e-4
#: Turned-in kicking-sole yaws [rad] (towards the support foot) tried on the cells a collision rejected.
TURN_IN_YAWS = (0.2, 0.4, 0.6)
_LEG_JOINTS = ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")


@dataclass(frozen=True)
class KinematicGridSpec:
    """Settings of the stage-1 grid.

    Attributes:
        foot: the kicking foot ("left" or "right"); the other one supports.
        resolution: cell edge [m].
        position_tolerance: IK convergence on the kick point [m].
        tilt_tolerance: sole tilt allowed [rad].
        collision_margin: least distance kicking foot/shank ↔ support leg [m].
        lowest_sole_height: lowest layer's sole height above the floor [m].
    """

    foot: str = "left"
    resolution: float = 0.01
    position_tolerance: float = 1e-3
    tilt_tolerance: float = math.radians(1.0)
    collision_margin: float = 0.005
    lowest_sole_height: float = 0.005

    def __post_init__(self) -> None:
        check_foot(self.foot)
        for name in ("resolution", "position_tolerance", "tilt_tolerance", "collision_margin"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"{name} must be a finite number > 0, got {value!r}")
        if not (0.002 <= self.resolution <= 0.05):
            raise ConfigError(f"resolution must be within [0.002, 0.05] m, got {self.resolution}")
        if not (math.isfinite(self.lowest_sole_height) and self.lowest_sole_height >= 0):
            raise ConfigError(f"lowest_sole_height must be ≥ 0 m, got {self.lowest_sole_height!r}")


class _CellChecker:
    """IK + collision check of single cells; one per worker process."""

    def __init__(self, spec: KinematicGridSpec) -> None:
        self.spec = spec
        self.kin = NaoKinematics()
        self.support = other_foot(spec.foot)
        self.stance = single_support_stance(self.kin, self.support)
        prefix = "L" if spec.foot == "left" else "R"
        self.active = np.zeros(31, dtype=bool)
        self.active[:6] = True  # the base moves so that the support sole can stay put
        for name in ("LHipYawPitch", *(side + joint for side in "LR" for joint in _LEG_JOINTS)):
            self.active[6 + nd.ACTUATED_JOINT_NAMES.index(name)] = True
        centroid = support_centroid(self.support)
        #: Support sole fixed, CoM over it, kicking sole flat, near the stance; then the kicking
        #: sole's yaw (a weak preference for the support sole's, no limit; the turned-in pass swaps it).
        self.posture_tasks: list[Task] = [
            FramePositionTask(SOLE_FRAME[self.support], np.zeros(3), weight=1e4),
            FrameOrientationTask(SOLE_FRAME[self.support], np.eye(3), weight=1e4),
            ComTask(np.array([centroid[0], centroid[1], 0.0]), weight=1.0),
            FrameTiltTask(SOLE_FRAME[spec.foot], np.array([0.0, 0.0, 1.0]), weight=1.0),
            PostureTask(self.stance),
        ]
        self.fixed_tasks: list[Task] = [
            *self.posture_tasks, FrameOrientationTask(SOLE_FRAME[spec.foot], np.eye(3), weight=YAW_PREFERENCE)]
        self.tolerances = (1e-4, 1e-3, 2e-3, spec.tilt_tolerance, math.inf, math.inf, spec.position_tolerance)
        self.geometry = pin.buildGeomFromUrdf(self.kin.model, str(model_file("nao.urdf")), pin.GeometryType.COLLISION)
        kick_links = {f"{prefix}Tibia", "l_ankle" if spec.foot == "left" else "r_ankle"}
        sp = "R" if prefix == "L" else "L"
        support_links = {f"{sp}Tibia", f"{sp}Thigh", "r_ankle" if spec.foot == "left" else "l_ankle"}
        objects = self.geometry.geometryObjects
        link_of = [self.kin.model.frames[o.parentFrame].name for o in objects]
        for i, a in enumerate(link_of):
            for j, b in enumerate(link_of):
                if a in kick_links and b in support_links:
                    self.geometry.addCollisionPair(pin.CollisionPair(i, j))
        self.geometry_data = pin.GeometryData(self.geometry)
        self.kin.forward(self.stance)
        self.hip = self.kin.frame_placement(f"{prefix}Hip").translation.copy()
        # Kick point relative to the ankle with the sole flat: the reach test subtracts it.
        toe = self.kin.frame_placement(TOE_FRAME[spec.foot]).translation
        self.toe_offset = toe - self.kin.frame_placement(f"{'l' if prefix == 'L' else 'r'}_ankle").translation
        self.seeds = self._seeds()

    def _seeds(self) -> list[FloatArray]:
        """Deterministic IK start postures of the kicking leg: the stance, knee more/less bent."""
        prefix = "L" if self.spec.foot == "left" else "R"
        seeds = [self.stance]
        for hip, knee, ankle in ((-1.0, 1.6, -0.6), (0.2, 0.6, -0.6)):
            q = self.stance.copy()
            for name, value in ((f"{prefix}HipPitch", hip), (f"{prefix}KneePitch", knee),
                                (f"{prefix}AnklePitch", ankle)):
                q[self.kin.q_index[nd.JOINT_NAMES.index(name)]] = value
            seeds.append(q)
        return seeds

    def bounds(self) -> tuple[FloatArray, tuple[int, int, int]]:
        """Origin (centre of cell 0) [m] and shape of the grid box.

        The horizontal half size is a whole number of cells and the box is centred on the
        rounded hip place, so the left and right boxes are exact mirror images.
        """
        res = self.spec.resolution
        cells = math.ceil((LEG_LENGTH + np.abs(self.toe_offset[:2]).max() + HIP_TRAVEL) / res)
        centre = np.round((self.hip + self.toe_offset) / res)
        lo = np.array([(centre[0] - cells) * res, (centre[1] - cells) * res, self.toe_offset_z_floor()])
        top = self.hip[2] + self.toe_offset[2] + 0.02
        shape = (2 * cells + 1, 2 * cells + 1, math.floor((top - lo[2]) / res) + 1)
        return lo, shape

    def toe_offset_z_floor(self) -> float:
        """Kick-point height of the lowest layer: sole at ``lowest_sole_height``."""
        return nd.FOOT_HEIGHT - (-nd.TOE_LEFT[2]) + self.spec.lowest_sole_height

    def solve(self, point: FloatArray, warm: FloatArray | None = None) -> FloatArray | None:
        """A reachable configuration with the kick point at ``point`` [m] in Σ_sup, or None.

        Tries ``warm`` first (if given), then the fixed seeds.
        """
        return self.solve_with_reason(point, warm)[0]

    def solve_with_reason(self, point: FloatArray, warm: FloatArray | None = None) -> tuple[FloatArray | None, str]:
        """(configuration or None, reason): "ok", "beyond_reach", "no_ik_solution", "collision" or
        "below_floor" (the last two: a converged start whose posture was rejected)."""
        if np.linalg.norm(point - self.toe_offset - self.hip) > LEG_LENGTH + HIP_TRAVEL:
            return None, "beyond_reach"
        tasks: list[Task] = [*self.fixed_tasks, FramePositionTask(TOE_FRAME[self.spec.foot], point)]
        return self._solve_from(tasks, self.seeds if warm is None else [warm, *self.seeds])

    def solve_turned_in(self, point: FloatArray) -> tuple[FloatArray, float] | None:
        """A reachable configuration with the kick point at ``point`` [m] and the kicking sole turned
        in (one of :data:`TURN_IN_YAWS`, from the fixed seeds), and the sole's yaw [rad]; or None."""
        inward = -1.0 if self.spec.foot == "left" else 1.0
        for yaw in TURN_IN_YAWS:
            turned = FrameOrientationTask(SOLE_FRAME[self.spec.foot], yaw_rotation(inward * yaw), weight=1.0)
            tasks: list[Task] = [*self.posture_tasks, turned, FramePositionTask(TOE_FRAME[self.spec.foot], point)]
            q, _ = self._solve_from(tasks, self.seeds)
            if q is not None:  # _verdict ran the forward kinematics of q last
                rotation = self.kin.frame_placement(SOLE_FRAME[self.spec.foot]).rotation
                return q, math.atan2(rotation[1, 0], rotation[0, 0])
        return None

    def _solve_from(self, tasks: list[Task], seeds: list[FloatArray]) -> tuple[FloatArray | None, str]:
        """The first converged, accepted posture from ``seeds`` in order, or None and why not."""
        reason = "no_ik_solution"
        for seed in seeds:
            result = solve_ik(self.kin, seed, tasks, self.active, self.tolerances, max_iterations=20)
            if result.converged:
                q = root_at_sole(self.kin, result.q, self.support)
                verdict = self._verdict(q)
                if verdict == "ok":
                    return q, "ok"
                reason = verdict if reason == "no_ik_solution" else reason
        return None, reason

    def reachable(self, point: FloatArray) -> bool:
        """Whether the kick point can be at ``point`` [m] in Σ_sup, from the fixed seeds."""
        return self.solve(point) is not None

    def _verdict(self, q: FloatArray) -> str:
        """"ok", "below_floor" or "collision" for a converged posture."""
        self.kin.forward(q)
        sole = self.kin.frame_placement(SOLE_FRAME[self.spec.foot])
        if sole.translation[2] < -1e-6:
            return "below_floor"
        pin.updateGeometryPlacements(self.kin.model, self.kin.data, self.geometry, self.geometry_data)
        pin.computeDistances(self.geometry, self.geometry_data)
        distances = [r.min_distance for r in self.geometry_data.distanceResults]
        return "ok" if min(distances, default=math.inf) >= self.spec.collision_margin else "collision"


@dataclass(frozen=True)
class LayerResult:
    """Stage-1 result of some z-layers: occupancy, joint solutions, reason codes and the yaws turned-in
    cells need, (nx, ny, len(layers), ...)."""

    layers: list[int]
    occupancy: NDArray[np.bool_]
    postures: NDArray[np.float32]
    reason: NDArray[np.uint8]
    required_yaw: NDArray[np.float32]


def _check_layers(spec: KinematicGridSpec, origin: FloatArray, shape: tuple[int, int, int],
                  layers: list[int]) -> LayerResult:
    checker = _CellChecker(spec)
    nx, ny, _ = shape
    out = np.zeros((nx, ny, len(layers)), dtype=bool)
    postures = np.full((nx, ny, len(layers), len(POSTURE_JOINTS)), np.nan, dtype=np.float32)
    reasons = np.zeros((nx, ny, len(layers)), dtype=np.uint8)
    required_yaw = np.full((nx, ny, len(layers)), np.nan, dtype=np.float32)
    for n, k in enumerate(layers):
        warm = None
        solutions: dict[tuple[int, int], FloatArray] = {}
        for i in range(nx):
            for j in range(ny) if i % 2 == 0 else range(ny - 1, -1, -1):
                q, why = checker.solve_with_reason(origin + spec.resolution * np.array([i, j, k]), warm)
                out[i, j, n] = q is not None
                reasons[i, j, n] = CELL_REASONS.index(why)
                if q is not None:
                    solutions[i, j] = warm = q
        # Near full stretch the IK's result depends on its start: a cell the serpentine missed is
        # retried from each reachable face neighbour's solution (one pass, in a fixed order).
        for i, j in np.argwhere(~out[:, :, n]):
            neighbours = [solutions[c] for c in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)) if c in solutions]
            for start in neighbours if len(neighbours) >= 2 else []:
                q, why = checker.solve_with_reason(origin + spec.resolution * np.array([i, j, k]), start)
                if q is not None:
                    out[i, j, n] = True
                    reasons[i, j, n] = CELL_REASONS.index("ok")
                    solutions[int(i), int(j)] = q
                    break
        for i, j in np.argwhere(reasons[:, :, n] == CELL_REASONS.index("collision")):
            turned = checker.solve_turned_in(origin + spec.resolution * np.array([i, j, k]))
            if turned is not None:
                out[i, j, n] = True
                reasons[i, j, n] = CELL_REASONS.index("ok")
                solutions[int(i), int(j)], required_yaw[i, j, n] = turned
        for (i, j), q in solutions.items():
            postures[i, j, n] = checker.kin.actuated_from_q(q)
    return LayerResult(layers, out, postures, reasons, required_yaw)


def grid_layout(spec: KinematicGridSpec) -> tuple[FloatArray, tuple[int, int, int]]:
    """Origin [m] and shape of the grid that :func:`generate_kinematic_grid` fills."""
    return _CellChecker(spec).bounds()


def check_cells(spec: KinematicGridSpec, points: FloatArray) -> NDArray[np.bool_]:
    """Reachability of arbitrary points [m] (N, 3) in Σ_sup from the fixed seeds (no warm start)."""
    checker = _CellChecker(spec)
    return np.array([checker.reachable(p) for p in np.atleast_2d(points)], dtype=bool)


def check_layers(spec: KinematicGridSpec, layers: list[int]) -> NDArray[np.bool_]:
    """Recompute whole z-layers exactly as :func:`generate_kinematic_grid` does, (nx, ny, len(layers))."""
    origin, shape = grid_layout(spec)
    return _check_layers(spec, origin, shape, layers).occupancy


def generate_kinematic_grid(spec: KinematicGridSpec | None = None, jobs: int = -1,
                            progress: bool = True) -> ReachableGrid:
    """Build the stage-1 grid in parallel (joblib processes, one task per z-layer), deterministically."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    spec = spec or KinematicGridSpec()
    origin, shape = grid_layout(spec)
    layers = [[k] for k in range(shape[2])]
    occupancy = np.zeros(shape, dtype=bool)
    postures = np.full((*shape, len(POSTURE_JOINTS)), np.nan, dtype=np.float32)
    reason = np.zeros(shape, dtype=np.uint8)
    required_yaw = np.full(shape, np.nan, dtype=np.float32)
    tasks = (delayed(_check_layers)(spec, origin, shape, chunk) for chunk in layers)
    results: Iterator[LayerResult] = Parallel(n_jobs=jobs, return_as="generator_unordered")(tasks)
    for block in tqdm(results, total=len(layers), desc=f"kinematic grid ({spec.foot})", disable=not progress):
        occupancy[:, :, block.layers] = block.occupancy
        postures[:, :, block.layers] = block.postures
        reason[:, :, block.layers] = block.reason
        required_yaw[:, :, block.layers] = block.required_yaw
    checker_meta = {
        "foot_point": f"{TOE_FRAME[spec.foot]}: centre of the round toe at mid foot height",
        "support_foot": other_foot(spec.foot),
        "sole": "parallel to the ground, yaw free (weakly drawn towards 0; cells a collision rejected retried "
                "turned in by TURN_IN_YAWS, their yaw in required_yaw); CoM over the support sole's centroid",
        "turn_in_yaws_rad": list(TURN_IN_YAWS),
        "position_tolerance_m": spec.position_tolerance,
        "tilt_tolerance_rad": spec.tilt_tolerance,
        "collision_margin_m": spec.collision_margin,
        "lowest_sole_height_m": spec.lowest_sole_height,
    }
    return ReachableGrid(occupancy=occupancy, origin=origin, resolution=spec.resolution, stage="kinematic",
                         foot=spec.foot, model_hash=NaoKinematics().model_hash,
                         generator_version=GENERATOR_VERSION, meta=checker_meta, postures=postures,
                         reason=reason, required_yaw=required_yaw)
