"""The reachable-space grid of the kicking foot (paper §III, Fig. 3); its file: :mod:`wbc_kick.reach.grid_file`.

A grid is a boolean occupancy array over a regular box of cells in the support-foot frame Σ_sup
(origin at the support sole, x forward, y left, z up). Cell (i, j, k) has its centre at
``origin + resolution · (i, j, k)`` [m] and covers the cube of side ``resolution`` around it.

Derived arrays (reachable points, lookup tables, the 26-neighbour graph) are computed once per grid
on first use (``functools.cached_property``) and are read-only, so the control-loop functions of
:mod:`wbc_kick.reach.retraction` and :mod:`wbc_kick.reach.grid_path` do no per-call set-up.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
from numpy.typing import ArrayLike, NDArray

from wbc_kick.arrays import as_vector3
from wbc_kick.errors import GridError, InvalidRequestError
from wbc_kick.reach.cell_data import (
    checked_codes,
    checked_postures,
    checked_reached,
    checked_yaws,
    grid_summary,
    mirrored_blocked_joints,
    mirrored_postures,
    mirrored_reached,
    mirrored_yaws,
    neighbour_graph,
    read_only,
    widened_boxes,
)
from wbc_kick.reach.grid_file import (
    GRID_FORMAT,
    GRID_FORMAT_VERSION,
    parse_metadata,
    read_archive,
    write_archive,
)

#: "kinematic": joint limits + self-collision (paper §III step 1); "physical": points actually reached (step 2).
GRID_STAGES = ("kinematic", "physical")
#: The kicking foot whose reachable space the grid holds.
GRID_FEET = ("left", "right")
#: The per-cell arrays a grid may carry besides its occupancy (and its file may hold).
OPTIONAL_ARRAYS = ("reached", "postures", "reason", "blocked_joint", "required_yaw")
Index3 = tuple[int, int, int]


@dataclass(frozen=True)
class GridSlice:
    """The reachable cells of one z-layer k, ready for the one-matmul argmax of :mod:`wbc_kick.reach.retraction`.

    Attributes:
        features: (5, m) rows [x, y, z, x²+y²+z², 1] of the cell centres [m, m², -], C-contiguous.
        ids: (m,) positions of these cells in :attr:`ReachableGrid.reachable_points`, ascending (C order).
    """

    features: NDArray[np.float64]
    ids: NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class ReachableGrid:
    """Reachable space of the kicking foot's kick point, as a 3-D occupancy grid in Σ_sup.

    Attributes:
        occupancy: (nx, ny, nz) bool, True where the cell is reachable.
        origin: (3,) centre of cell (0, 0, 0) [m] in Σ_sup of the support foot.
        resolution: cell edge length [m], finite and > 0.
        stage: one of :data:`GRID_STAGES`.
        foot: the kicking foot, one of :data:`GRID_FEET`.
        model_hash: hash of the robot model the grid was generated for.
        generator_version: version of the generator that wrote it.
        reached: optional (nx, ny, nz, 3) physically reached point per cell [m], NaN where none.
        postures: optional (nx, ny, nz, 25) joint solution per cell [rad] (the 25 actuated
            coordinates of :data:`POSTURE_JOINTS`, stage 1's IK), NaN where none. The controller
            uses it as its posture reference near the cell.
        reason: optional (nx, ny, nz) uint8 code per cell, an index into :data:`CELL_REASONS`.
        blocked_joint: optional (nx, ny, nz) int8: ±(j + 1) when joint j of :data:`POSTURE_JOINTS`
            sat at its upper (+) / lower (−) limit and stopped the toe short of the cell, else 0.
        required_yaw: optional (nx, ny, nz) float32: the kicking sole's yaw [rad] in Σ_sup a cell needs
            (stage 1 reached it only with the foot turned in), NaN where the yaw is free.
        meta: JSON-serialisable extra information (e.g. which foot point the grid holds); deep-copied.

    Arrays are copied and stored read-only. Equality is identity.
    """

    occupancy: NDArray[np.bool_]
    origin: NDArray[np.float64]
    resolution: float
    stage: str
    foot: str
    model_hash: str
    generator_version: str
    reached: NDArray[np.float64] | None = None
    meta: dict[str, Any] = field(default_factory=dict)
    postures: NDArray[np.float32] | None = None
    reason: NDArray[np.uint8] | None = None
    blocked_joint: NDArray[np.int8] | None = None
    required_yaw: NDArray[np.float32] | None = None

    def __post_init__(self) -> None:
        occupancy = np.array(self.occupancy)
        if occupancy.dtype != np.bool_:
            raise GridError(f"occupancy must be a bool array, got dtype {occupancy.dtype}")
        if occupancy.ndim != 3 or min(occupancy.shape) < 1:
            raise GridError(f"occupancy must have shape (nx, ny, nz) with every n >= 1, got shape {occupancy.shape}")
        try:
            origin = np.array(self.origin, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise GridError(f"origin must be a 3-vector of numbers [m], got {self.origin!r}") from exc
        if origin.shape != (3,) or not np.all(np.isfinite(origin)):
            raise GridError(f"origin must be a finite 3-vector [m], got {origin.tolist()}")
        if not isinstance(self.resolution, (int, float, np.floating, np.integer)) or not (
            math.isfinite(self.resolution) and self.resolution > 0.0
        ):
            raise GridError(f"resolution must be a finite number > 0 m, got {self.resolution!r}")
        if self.stage not in GRID_STAGES:
            raise GridError(f"unknown grid stage {self.stage!r}; valid stages: {', '.join(GRID_STAGES)}")
        if self.foot not in GRID_FEET:
            raise GridError(f"unknown grid foot {self.foot!r}; valid feet: {', '.join(GRID_FEET)}")
        for name in ("model_hash", "generator_version"):
            if not isinstance(getattr(self, name), str):
                raise GridError(f"{name} must be a str, got {getattr(self, name)!r}")
        reached = checked_reached(self.reached, occupancy.shape)
        postures = checked_postures(self.postures, occupancy.shape)
        required_yaw = checked_yaws(self.required_yaw, occupancy.shape)
        codes = {"reason": checked_codes("reason", self.reason, occupancy.shape),
                 "blocked_joint": checked_codes("blocked_joint", self.blocked_joint, occupancy.shape)}
        try:
            meta = json.loads(json.dumps(self.meta, allow_nan=False))
        except (TypeError, ValueError) as exc:
            raise GridError(f"meta must be a JSON-serialisable dict, got {self.meta!r}: {exc}") from exc
        if not isinstance(meta, dict):
            raise GridError(f"meta must be a dict, got {type(self.meta).__name__}")
        object.__setattr__(self, "occupancy", read_only(occupancy))
        object.__setattr__(self, "origin", read_only(origin))
        object.__setattr__(self, "resolution", float(self.resolution))
        object.__setattr__(self, "reached", reached)
        object.__setattr__(self, "meta", meta)
        object.__setattr__(self, "postures", postures)
        object.__setattr__(self, "reason", codes["reason"])
        object.__setattr__(self, "blocked_joint", codes["blocked_joint"])
        object.__setattr__(self, "required_yaw", required_yaw)

    # ---------------------------------------------------------------- derived arrays (cached)

    def prepare(self) -> ReachableGrid:
        """Compute every derived array now (each is cached), so that no control tick pays its first
        use: the graph, the passable boxes and the posture mask cost 1–5 ms each, which landed on
        the ticks that plan, start the retraction and start the swing. Returns the grid."""
        for name, attribute in vars(ReachableGrid).items():
            if isinstance(attribute, cached_property):
                getattr(self, name)
        return self

    @cached_property
    def shape(self) -> Index3:
        """(nx, ny, nz), the number of cells along x, y, z."""
        nx, ny, nz = self.occupancy.shape
        return int(nx), int(ny), int(nz)

    @cached_property
    def bounds(self) -> NDArray[np.float64]:
        """(3, 2) [m]: min and max cell-centre coordinate along x, y, z (of all cells, reachable or not)."""
        last = self.origin + self.resolution * (np.array(self.shape, dtype=np.float64) - 1.0)
        return read_only(np.stack([self.origin, last], axis=1))

    @cached_property
    def reachable_indices(self) -> NDArray[np.int64]:
        """(N, 3) integer indices of the reachable cells, in C order (k fastest)."""
        return read_only(np.argwhere(self.occupancy).astype(np.int64))

    @cached_property
    def reachable_points(self) -> NDArray[np.float64]:
        """(N, 3) centres of the reachable cells [m], same order as :attr:`reachable_indices`."""
        return read_only(self.origin + self.resolution * self.reachable_indices.astype(np.float64))

    @cached_property
    def reachable_count(self) -> int:
        """N, the number of reachable cells."""
        return int(self.reachable_indices.shape[0])

    @cached_property
    def flat_index(self) -> NDArray[np.int64]:
        """(nx, ny, nz) lookup: position of cell (i, j, k) in :attr:`reachable_points`, −1 if unreachable."""
        lookup = np.full(self.shape, -1, dtype=np.int64)
        lookup[self.occupancy] = np.arange(self.reachable_count, dtype=np.int64)
        return read_only(lookup)

    @cached_property
    def quadratic_features(self) -> NDArray[np.float64]:
        """(5, N) rows [x, y, z, ‖p‖², 1] of :attr:`reachable_points` [m, m², -], C-contiguous.

        With them ‖p − q‖² and any affine function of p are one (2, 5) @ (5, N) product
        (see :func:`wbc_kick.reach.retraction.retraction_point`).
        """
        points = self.reachable_points
        features = np.empty((5, self.reachable_count), dtype=np.float64)
        features[:3] = points.T
        features[3] = np.einsum("ij,ij->i", points, points)
        features[4] = 1.0
        return read_only(features)

    @cached_property
    def z_slices(self) -> tuple[GridSlice, ...]:
        """One :class:`GridSlice` per z-layer k = 0 … nz−1 (empty where a layer has no reachable cell)."""
        layer_of = self.reachable_indices[:, 2]
        # A stable sort keeps C order inside each layer, so argmax ties still break by first C index.
        order = np.argsort(layer_of, kind="stable")
        bounds = np.searchsorted(layer_of[order], np.arange(self.shape[2] + 1))
        slices = []
        for k in range(self.shape[2]):  # one iteration per layer, not per cell
            ids = read_only(order[bounds[k] : bounds[k + 1]].astype(np.int64))
            features = read_only(np.ascontiguousarray(self.quadratic_features[:, ids]))
            slices.append(GridSlice(features=features, ids=ids))
        return tuple(slices)

    @cached_property
    def graph(self) -> scipy.sparse.csr_matrix:
        """(N, N) symmetric CSR adjacency of the reachable cells, 26-neighbourhood.

        Edge weights are the Euclidean centre distances res, res·√2, res·√3 [m]. Both directions are
        stored, so use ``scipy.sparse.csgraph`` routines with ``directed=True`` (no re-symmetrisation).
        """
        return neighbour_graph(self.occupancy, self.flat_index, self.resolution, self.reachable_count)

    @cached_property
    def component_labels(self) -> NDArray[np.int32]:
        """(N,) connected-component label of each reachable cell in :attr:`graph` (equal label = a path exists)."""
        _, labels = scipy.sparse.csgraph.connected_components(self.graph, directed=False)
        return read_only(labels.astype(np.int32))

    # ---------------------------------------------------------------- point queries

    def rounded_index(self, x: float, y: float, z: float) -> tuple[int, int, int]:
        """Index (i, j, k) of the cell centre nearest (x, y, z) [m], NOT clipped to the box (may be out of range).

        Rounds half up, so a point on a cell face belongs to the cell above it.
        """
        res = self.resolution
        ox, oy, oz = self.origin.tolist()
        return (math.floor((x - ox) / res + 0.5), math.floor((y - oy) / res + 0.5), math.floor((z - oz) / res + 0.5))

    def index_of(self, point: ArrayLike) -> Index3 | None:
        """Index of the cell containing ``point`` [m] (its nearest cell centre), None outside the box of cells."""
        i, j, k = self.rounded_index(*as_vector3(point))
        nx, ny, nz = self.shape
        if 0 <= i < nx and 0 <= j < ny and 0 <= k < nz:
            return i, j, k
        return None

    def contains(self, point: ArrayLike) -> bool:
        """True iff ``point`` [m] lies inside a reachable cell."""
        index = self.index_of(point)
        return index is not None and bool(self.occupancy[index])

    def cell_center(self, index: tuple[int, int, int] | NDArray[np.integer[Any]]) -> NDArray[np.float64]:
        """Centre [m] of cell ``index`` = origin + resolution · (i, j, k)."""
        values = np.asarray(index)
        if values.shape != (3,) or values.dtype.kind not in "iu":
            raise InvalidRequestError(f"cell index must be 3 integers, got {index!r}")
        if np.any(values < 0) or np.any(values >= np.array(self.shape)):
            raise InvalidRequestError(f"cell index {tuple(values.tolist())} is outside the grid of shape {self.shape}")
        return self.origin + self.resolution * values.astype(np.float64)

    def nearest_reachable(self, point: ArrayLike, max_distance: float | None = None) -> Index3 | None:
        """Index of the reachable cell whose centre is nearest ``point`` [m], within ``max_distance`` [m].

        Only the sub-box of cells that can lie within ``max_distance`` is searched (vectorised); ties
        go to the first index in C order. None if no reachable centre is within ``max_distance``
        (None = unlimited).
        """
        return self._nearest_in(self.occupancy, point, max_distance)

    @cached_property
    def has_posture(self) -> NDArray[np.bool_]:
        """(nx, ny, nz): True where :attr:`postures` holds a joint solution (all False without postures)."""
        if self.postures is None:
            return read_only(np.zeros(self.shape, dtype=bool))
        return read_only(np.all(np.isfinite(self.postures), axis=-1))

    @cached_property
    def passable(self) -> NDArray[np.bool_]:
        """(nx, ny, nz): cells the toe may pass through: the reachable cells and, in a grid with
        stage-1 postures, the cells stage 1 reached that stage 2 did not verify."""
        return read_only(self.occupancy | self.has_posture)

    @cached_property
    def passable_boxes(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(low, high), each (nx, ny, nz, 3) [m]: every cell's box widened by one cell towards each
        :attr:`passable` face neighbour (the toe's reachable-space rows read them per tick)."""
        low, high = widened_boxes(self.passable, self.origin, self.resolution)
        return read_only(low), read_only(high)

    def nearest_posture(self, point: ArrayLike, max_distance: float) -> Index3 | None:
        """Index of the cell with a stage-1 joint solution nearest ``point`` [m], within ``max_distance``.

        Unlike :meth:`nearest_reachable` this also finds stage-1 cells that stage 2 did not keep.
        """
        return self._nearest_in(self.has_posture, point, max_distance)

    def _nearest_in(self, mask: NDArray[np.bool_], point: ArrayLike, max_distance: float | None) -> Index3 | None:
        xyz = as_vector3(point)
        p = np.array(xyz)
        if max_distance is not None and not (math.isfinite(max_distance) and max_distance >= 0.0):
            raise InvalidRequestError(f"max_distance must be a finite number >= 0 m or None, got {max_distance!r}")
        if max_distance is None:
            low, high = [0, 0, 0], list(self.shape)
        else:
            # The window's bounds in scalar arithmetic (the same IEEE operations per axis as the
            # vectorised form, a tenth of its cost: this runs in the control loop).
            reach = max_distance / self.resolution
            origin = self.origin.tolist()
            scaled = [(xyz[k] - origin[k]) / self.resolution for k in range(3)]
            low = [min(max(math.floor(scaled[k] - reach), 0), self.shape[k]) for k in range(3)]
            high = [min(max(math.ceil(scaled[k] + reach) + 1, 0), self.shape[k]) for k in range(3)]
        window = tuple(slice(a, b) for a, b in zip(low, high, strict=True))
        local = np.argwhere(mask[window])
        if local.shape[0] == 0:
            return None
        cells = local + np.array(low, dtype=np.int64)
        squared = np.sum((self.origin + self.resolution * cells - p) ** 2, axis=1)
        best = int(np.argmin(squared))
        if max_distance is not None and squared[best] > max_distance * max_distance:
            return None
        i, j, k = cells[best].tolist()
        return int(i), int(j), int(k)

    # ---------------------------------------------------------------- symmetry

    def mirrored(self) -> ReachableGrid:
        """The other foot's grid by the robot's left/right symmetry: y → −y in Σ_sup.

        Cell j maps to ny−1−j, so the new origin_y = −(origin_y + (ny−1)·res); reached y is negated.
        """
        origin = self.origin.copy()
        origin[1] = -(self.origin[1] + (self.shape[1] - 1) * self.resolution)
        return ReachableGrid(
            occupancy=self.occupancy[:, ::-1, :].copy(),
            origin=origin,
            resolution=self.resolution,
            stage=self.stage,
            foot="right" if self.foot == "left" else "left",
            model_hash=self.model_hash,
            generator_version=self.generator_version,
            reached=mirrored_reached(self.reached),
            meta=self.meta,
            postures=mirrored_postures(self.postures),
            reason=None if self.reason is None else self.reason[:, ::-1, :].copy(),
            blocked_joint=mirrored_blocked_joints(self.blocked_joint),
            required_yaw=mirrored_yaws(self.required_yaw),
        )

    def posture_at(self, index: Index3) -> NDArray[np.float64] | None:
        """Stage 1's joint solution (25 actuated coordinates) [rad] of cell ``index``, None if none."""
        if self.postures is None:
            return None
        posture = self.postures[index]
        if not np.all(np.isfinite(posture)):
            return None
        return posture.astype(np.float64)

    # ---------------------------------------------------------------- file format

    def metadata(self) -> dict[str, Any]:
        """The JSON metadata block written by :meth:`save`."""
        return {
            "format": GRID_FORMAT,
            "format_version": GRID_FORMAT_VERSION,
            "stage": self.stage,
            "foot": self.foot,
            "resolution": self.resolution,
            "origin": self.origin.tolist(),
            "shape": list(self.shape),
            "model_hash": self.model_hash,
            "generator_version": self.generator_version,
            "meta": self.meta,
        }

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the grid to ``path`` (``.npz``) atomically: a temp file in the same folder, then os.replace."""
        arrays: dict[str, NDArray[Any]] = {
            "occupancy": self.occupancy,
            "metadata": np.array(json.dumps(self.metadata(), allow_nan=False)),
        }
        for name in OPTIONAL_ARRAYS:
            if getattr(self, name) is not None:
                arrays[name] = getattr(self, name)
        return write_archive(path, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str], expected_model_hash: str | None = None) -> ReachableGrid:
        """Read a grid written by :meth:`save`; GridError for any missing, corrupt or foreign file.

        Args:
            path: the ``.npz`` file.
            expected_model_hash: if given, the hash of the current robot model; a grid made for
                another model is refused.
        """
        source = Path(path)
        archive = read_archive(source, required=("occupancy", "metadata"), optional=OPTIONAL_ARRAYS)
        occupancy, metadata_array = archive["occupancy"], archive["metadata"]
        optional = {name: archive.get(name) for name in OPTIONAL_ARRAYS}
        metadata = parse_metadata(metadata_array, source)
        shape = tuple(metadata["shape"])
        if occupancy.shape != shape:
            raise GridError(f"{source}: occupancy has shape {occupancy.shape} but the metadata says {shape}")
        if expected_model_hash is not None and metadata["model_hash"] != expected_model_hash:
            raise GridError(
                f"grid was made for model {metadata['model_hash']}, current model is {expected_model_hash}; "
                "regenerate with `wbc-kick reachable generate`"
            )
        try:
            return cls(
                occupancy=occupancy,
                origin=np.array(metadata["origin"], dtype=np.float64),
                resolution=metadata["resolution"],
                stage=metadata["stage"],
                foot=metadata["foot"],
                model_hash=metadata["model_hash"],
                generator_version=metadata["generator_version"],
                meta=metadata["meta"],
                **optional,
            )
        except (GridError, TypeError, ValueError) as exc:
            raise GridError(f"{source}: invalid grid contents: {exc}") from exc

    # ---------------------------------------------------------------- reporting

    def info_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary (for ``wbc-kick reachable info``)."""
        return grid_summary(self)
