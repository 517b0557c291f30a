"""Array types and the one validator of 3-vectors, shared by every layer."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import lapack

from wbc_kick.errors import InvalidRequestError

#: A float64 array (points [m], joint vectors [rad], matrices).
FloatArray = NDArray[np.float64]
#: An 8-bit image (H, W, 3) RGB or a mask.
ImageArray = NDArray[np.uint8]


def as_vector3(value: ArrayLike, name: str = "point") -> tuple[float, float, float]:
    """``value`` as three finite floats; InvalidRequestError naming ``name`` otherwise.

    Cheap (about 1 µs), for validating inputs of control-loop functions.
    """
    try:
        values = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidRequestError(f"{name} must be a 3-vector of numbers, got {value!r}") from exc
    if values.shape != (3,):
        raise InvalidRequestError(f"{name} must have shape (3,), got shape {values.shape}")
    x, y, z = values.tolist()
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise InvalidRequestError(f"{name} must be finite (no NaN or inf), got {[x, y, z]}")
    return x, y, z


def clip(value: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> FloatArray:
    """``np.clip(value, lower, upper)`` as the two ufuncs it is defined by, min(max(value, lower),
    upper): the same numbers (NaN kept) without np.clip's dispatch, which costs several µs a call
    in the control loop. Only a bound of exactly ±0 could differ in the sign of a zero result."""
    return np.minimum(np.maximum(value, lower), upper)  # type: ignore[no-any-return]


def solve(matrix: FloatArray, rhs: FloatArray) -> FloatArray:
    """``np.linalg.solve(matrix, rhs)`` for a small square system (LU with partial pivoting,
    LAPACK ``dgesv``) called directly: the same factorisation without numpy's generalised-ufunc
    wrapper, which costs about three times the 6×6 solve itself. A singular matrix raises
    ``np.linalg.LinAlgError``, as numpy's does."""
    _, _, x, info = lapack.dgesv(matrix, rhs)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular matrix (dgesv info {info})")
    return x  # type: ignore[no-any-return]
