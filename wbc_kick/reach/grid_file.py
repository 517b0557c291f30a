"""The ``.npz`` file format of reachable grids: an archive of named arrays plus a JSON metadata block.

Files are written atomically (a temp file in the same folder, then ``os.replace``), and every
missing, corrupt, truncated or foreign file is refused with a :class:`GridError` naming the file
and what is wrong with it.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import zipfile
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from wbc_kick.errors import GridError
from wbc_kick.model import nao_data as nd

GRID_FORMAT = "wbc_kick.reachable_grid"
GRID_FORMAT_VERSION = 2
#: Why a cell is (not) reachable, one code per cell in the ``reason`` array (uint8, index into this tuple).
#: Stage 1: "beyond_reach" (farther than the leg can stretch), "no_ik_solution" (the IK did not
#: converge within the joint limits from any start), "collision" (a converged posture came closer than
#: the clearance to the support leg), "below_floor" (sole under the floor). Stage 2: "not_kinematic"
#: (rejected in stage 1, not visited), "fell", "com_margin" (the controller's balance break-off),
#: "qp_failure", "collision" (the kicking leg touched the support leg in MuJoCo), "short" (balance
#: held but the measured toe stayed farther than the tolerance; ``blocked_joint`` names the joint limit
#: that stopped it, if one did).
CELL_REASONS = ("untested", "ok", "beyond_reach", "no_ik_solution", "collision", "below_floor",
                "not_kinematic", "fell", "com_margin", "qp_failure", "short")
#: The joints of ``postures`` (the 25 actuated coordinates, NAOqi names) and of ``blocked_joint``.
POSTURE_JOINTS = nd.ACTUATED_JOINT_NAMES
_METADATA_KEYS = (
    "format",
    "format_version",
    "stage",
    "foot",
    "resolution",
    "origin",
    "shape",
    "model_hash",
    "generator_version",
    "meta",
)


def write_archive(path: str | os.PathLike[str], arrays: dict[str, NDArray[Any]]) -> Path:
    """Write ``arrays`` to ``path`` (``.npz``, compressed) atomically; the path written."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            np.savez_compressed(stream, **arrays)  # type: ignore[arg-type]
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temp_name, 0o644)  # mkstemp makes 0600; a grid is an ordinary data file
        os.replace(temp_name, target)
    except BaseException:
        Path(temp_name).unlink(missing_ok=True)
        raise
    return target


def read_archive(source: Path, required: Sequence[str], optional: Sequence[str] = ()) -> dict[str, NDArray[Any]]:
    """The ``required`` (and present ``optional``) arrays of the ``.npz`` file ``source``."""
    if not source.is_file():
        raise GridError(f"grid file not found: {source}")
    try:
        loaded = np.load(source, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise GridError(f"{source} is not a reachable-grid .npz archive (it holds a single array)")
        with loaded as archive:
            missing = [key for key in required if key not in archive.files]
            if missing:
                raise GridError(f"{source} is missing required array(s) {missing}; found {sorted(archive.files)}")
            return {key: archive[key] for key in (*required, *optional) if key in archive.files}
    except GridError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error, KeyError) as exc:
        raise GridError(f"{source} is not a readable reachable-grid .npz file (corrupt or truncated): {exc}") from exc


def parse_metadata(metadata_array: NDArray[Any], source: Path) -> dict[str, Any]:
    """Decode and check the JSON metadata block of a grid file; GridError naming the bad field."""
    if metadata_array.ndim != 0 or metadata_array.dtype.kind != "U":
        raise GridError(f"{source}: metadata must be a JSON string, got dtype {metadata_array.dtype}")
    try:
        metadata = json.loads(str(metadata_array[()]))
    except json.JSONDecodeError as exc:
        raise GridError(f"{source}: metadata is not valid JSON: {exc}") from exc
    if not isinstance(metadata, dict):
        raise GridError(f"{source}: metadata must be a JSON object, got {type(metadata).__name__}")
    missing = [key for key in _METADATA_KEYS if key not in metadata]
    if missing:
        raise GridError(f"{source}: metadata is missing key(s) {missing}")
    if metadata["format"] != GRID_FORMAT:
        raise GridError(f"{source}: format is {metadata['format']!r}, expected {GRID_FORMAT!r}")
    if metadata["format_version"] == 1:
        stage, foot = metadata.get("stage", "STAGE"), metadata.get("foot", "FOOT")
        raise GridError(
            f"{source}: grid format_version 1 is no longer read (version {GRID_FORMAT_VERSION} adds the per-cell "
            f"joint postures and failure reasons); regenerate it with "
            f"`wbc-kick reachable generate --stage {stage} --foot {foot}`"
        )
    if metadata["format_version"] != GRID_FORMAT_VERSION:
        raise GridError(
            f"{source}: unsupported grid format_version {metadata['format_version']!r}; "
            f"this wbc_kick reads version {GRID_FORMAT_VERSION}"
        )
    shape = metadata["shape"]
    if not (isinstance(shape, list) and len(shape) == 3 and all(isinstance(n, int) and n >= 1 for n in shape)):
        raise GridError(f"{source}: metadata shape must be 3 positive integers, got {shape!r}")
    numbers = [metadata["resolution"], *metadata["origin"]] if isinstance(metadata["origin"], list) else None
    if numbers is None or len(numbers) != 4:
        raise GridError(f"{source}: metadata origin must be a list of 3 numbers, got {metadata['origin']!r}")
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in numbers):
        raise GridError(f"{source}: resolution and origin must be finite numbers, got {numbers!r}")
    return metadata
