"""Per-cell data of a reachable grid: the toe points stage 2 reached, stage 1's joint postures (file
format 2), why each cell was kept or dropped, and which joint limit stopped the toe; their checks,
their left/right mirror, the 26-neighbour graph of the reachable cells, the toe boxes of the
reachable-space rows and the grid's summary.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse
from numpy.typing import NDArray

from wbc_kick.errors import GridError
from wbc_kick.reach.grid_file import CELL_REASONS, GRID_FORMAT, GRID_FORMAT_VERSION, POSTURE_JOINTS

if TYPE_CHECKING:
    from wbc_kick.reach.grid import ReachableGrid


def read_only(array: NDArray[Any]) -> NDArray[Any]:
    """``array``, made read-only (the grid's arrays are shared by every caller)."""
    array.flags.writeable = False
    return array


# The 13 neighbour offsets whose first non-zero component is positive: with their negatives they are
# the 26-neighbourhood, so each undirected edge is generated exactly once.
_HALF_OFFSETS = tuple(
    offset
    for offset in itertools.product((-1, 0, 1), repeat=3)
    if any(offset) and next(c for c in offset if c != 0) > 0
)



def neighbour_graph(occupancy: NDArray[np.bool_], lookup: NDArray[np.int64], resolution: float,
                    count: int) -> scipy.sparse.csr_matrix:
    """(N, N) symmetric CSR adjacency of the N reachable cells (``lookup``: cell → index), 26-neighbourhood,
    weighted by the centre distances res, res·√2, res·√3 [m]; both directions are stored."""
    sources, targets, weights = [], [], []
    shape = occupancy.shape
    for offset in _HALF_OFFSETS:  # 13 shifted views of the whole grid, vectorised over cells
        source_view = tuple(slice(max(0, -o), n - max(0, o)) for o, n in zip(offset, shape, strict=True))
        target_view = tuple(slice(max(0, o), n - max(0, -o)) for o, n in zip(offset, shape, strict=True))
        both = occupancy[source_view] & occupancy[target_view]
        a = lookup[source_view][both]
        b = lookup[target_view][both]
        sources += [a, b]
        targets += [b, a]
        weights.append(np.full(2 * a.size, resolution * math.sqrt(sum(o * o for o in offset))))
    matrix = scipy.sparse.csr_matrix((np.concatenate(weights), (np.concatenate(sources), np.concatenate(targets))),
                                     shape=(count, count))
    matrix.sort_indices()
    return matrix


def _checked_floats(value: Any, shape: tuple[int, ...], name: str, dtype: Any, missing: str) -> NDArray[Any] | None:
    """``value`` as a read-only float array of ``shape`` (NaN = ``missing``), or None."""
    if value is None:
        return None
    try:
        array = np.array(value, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise GridError(f"{name} must be a float array of shape {shape}") from exc
    if array.shape != shape:
        raise GridError(f"{name} must have shape {shape}, got shape {array.shape}")
    if np.any(np.isinf(array)):
        raise GridError(f"{name} must be finite or NaN (NaN = {missing}), found inf")
    return read_only(array)


def checked_reached(value: Any, shape: tuple[int, ...]) -> NDArray[np.float64] | None:
    """``value`` as a read-only (nx, ny, nz, 3) array of reached toe points [m] (NaN = not reached), or None."""
    return _checked_floats(value, (*shape, 3), "reached", np.float64, "not reached")


def checked_postures(value: Any, shape: tuple[int, ...]) -> NDArray[np.float32] | None:
    """``value`` as a read-only (nx, ny, nz, 25) float32 array [rad] (NaN = no solution), or None."""
    return _checked_floats(value, (*shape, len(POSTURE_JOINTS)), "postures", np.float32, "no solution")


def checked_yaws(value: Any, shape: tuple[int, ...]) -> NDArray[np.float32] | None:
    """``value`` as a read-only (nx, ny, nz) float32 array of required sole yaws [rad] (NaN = free), or None."""
    if value is None:
        return None
    return _checked_floats(value, shape, "required_yaw", np.float32, "free")


def checked_codes(name: str, value: Any, shape: tuple[int, ...]) -> NDArray[Any] | None:
    """The ``reason`` (uint8, into CELL_REASONS) or ``blocked_joint`` (int8, ±(joint + 1)) array, or None."""
    if value is None:
        return None
    dtype, top = (np.uint8, len(CELL_REASONS) - 1) if name == "reason" else (np.int8, len(POSTURE_JOINTS))
    array = np.array(value)
    if array.shape != shape or array.dtype.kind not in "iu":
        raise GridError(f"{name} must be an integer array of shape {shape}, got {array.dtype} {array.shape}")
    if array.size and (int(np.abs(array).max()) > top or (dtype is np.uint8 and int(array.min()) < 0)):
        raise GridError(f"{name} codes must be within {'0' if dtype is np.uint8 else -top}..{top}")
    return read_only(array.astype(dtype))


def reason_counts(reason: NDArray[Any] | None) -> dict[str, int] | None:
    """Cells per CELL_REASONS entry (only those that occur), None without reasons."""
    if reason is None:
        return None
    counts = np.bincount(reason.ravel(), minlength=len(CELL_REASONS))
    return {name: int(n) for name, n in zip(CELL_REASONS, counts, strict=True) if n}


def turned_in_count(occupancy: NDArray[np.bool_], required_yaw: NDArray[np.float32] | None) -> int:
    """Reachable cells that need a turned-in sole (a finite required yaw)."""
    return 0 if required_yaw is None else int(np.sum(occupancy & np.isfinite(required_yaw)))


def blocked_joint_counts(blocked: NDArray[Any] | None) -> dict[str, int] | None:
    """Short cells per blocking joint limit ("LAnkleRoll lower": n), most frequent first."""
    if blocked is None:
        return None
    values, counts = np.unique(blocked[blocked != 0], return_counts=True)
    named = {f"{POSTURE_JOINTS[abs(int(v)) - 1]} {'upper' if v > 0 else 'lower'}": int(n)
             for v, n in zip(values, counts, strict=True)}
    return dict(sorted(named.items(), key=lambda item: -item[1]))


def _mirror_tables() -> tuple[NDArray[np.int64], NDArray[np.float32]]:
    """Joint permutation and sign of the left/right mirror (y → −y) of a posture vector."""
    index, sign = [], []
    for name in POSTURE_JOINTS:
        swapped = name if name == "LHipYawPitch" else (
            "R" + name[1:] if name[0] == "L" else "L" + name[1:] if name[0] == "R" else name)
        index.append(POSTURE_JOINTS.index(swapped))
        sign.append(-1.0 if name != "LHipYawPitch" and ("Roll" in name or "Yaw" in name) else 1.0)
    return np.array(index, dtype=np.int64), np.array(sign, dtype=np.float32)


_MIRROR_INDEX, _MIRROR_SIGN = _mirror_tables()


def mirrored_postures(postures: NDArray[np.float32] | None) -> NDArray[np.float32] | None:
    """The postures of the y → −y mirrored grid (left and right joints swapped, rolls and yaws negated)."""
    if postures is None:
        return None
    return np.asarray(postures[:, ::-1, :, :][..., _MIRROR_INDEX] * _MIRROR_SIGN, dtype=np.float32)


def mirrored_reached(reached: NDArray[np.float64] | None) -> NDArray[np.float64] | None:
    """The reached points of the y → −y mirrored grid (cells and y coordinates mirrored)."""
    if reached is None:
        return None
    out = reached[:, ::-1, :, :].copy()
    out[..., 1] *= -1.0
    return out


def mirrored_yaws(yaws: NDArray[np.float32] | None) -> NDArray[np.float32] | None:
    """The required yaws of the mirrored grid (cells mirrored, yaws negated; NaN stays NaN)."""
    return None if yaws is None else -yaws[:, ::-1, :]


def mirrored_blocked_joints(blocked: NDArray[np.int8] | None) -> NDArray[np.int8] | None:
    """The blocking joints of the mirrored grid."""
    if blocked is None:
        return None
    flipped = blocked[:, ::-1, :].astype(np.int64)
    joint = np.abs(flipped) - 1
    mapped = _MIRROR_INDEX[np.maximum(joint, 0)] + 1
    # A mirrored roll/yaw joint at its upper limit is the other one at its lower limit.
    sign = np.sign(flipped) * _MIRROR_SIGN[_MIRROR_INDEX[np.maximum(joint, 0)]]
    return np.where(flipped == 0, 0, sign * mapped).astype(np.int8)


def widened_boxes(passable: NDArray[np.bool_], origin: NDArray[np.float64],
                  resolution: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(low, high) corners [m], each (nx, ny, nz, 3), of every cell's box (centre ± resolution/2)
    widened by one cell along each axis towards a ``passable`` face neighbour."""
    centres = origin + resolution * np.moveaxis(np.indices(passable.shape), 0, -1).astype(np.float64)
    low, high = centres - 0.5 * resolution, centres + 0.5 * resolution
    padded = np.pad(passable, 1)
    inner = tuple(slice(1, n + 1) for n in passable.shape)
    for axis in range(3):
        below, above = list(inner), list(inner)
        below[axis] = slice(0, passable.shape[axis])
        above[axis] = slice(2, passable.shape[axis] + 2)
        low[..., axis] -= resolution * padded[tuple(below)]
        high[..., axis] += resolution * padded[tuple(above)]
    return low, high


def grid_summary(grid: ReachableGrid) -> dict[str, Any]:
    """The JSON-serialisable summary of :meth:`~wbc_kick.reach.grid.ReachableGrid.info_dict`."""
    if grid.reachable_count:
        points = grid.reachable_points
        reachable_bounds: list[list[float]] | None = np.stack(
            [points.min(axis=0), points.max(axis=0)], axis=1
        ).tolist()
    else:
        reachable_bounds = None
    return {
        "format": GRID_FORMAT,
        "format_version": GRID_FORMAT_VERSION,
        "stage": grid.stage,
        "foot": grid.foot,
        "resolution_m": grid.resolution,
        "shape": list(grid.shape),
        "total_cells": int(grid.occupancy.size),
        "reachable_cells": grid.reachable_count,
        "origin_m": grid.origin.tolist(),
        "bounds_m": grid.bounds.tolist(),
        "reachable_bounds_m": reachable_bounds,
        "model_hash": grid.model_hash,
        "generator_version": grid.generator_version,
        "has_reached": grid.reached is not None,
        "has_postures": grid.postures is not None,
        "turned_in_cells": turned_in_count(grid.occupancy, grid.required_yaw),
        "reason_counts": reason_counts(grid.reason),
        "blocked_joint_counts": blocked_joint_counts(grid.blocked_joint),
        "meta": grid.meta,
    }
