"""Percentile summaries, as every report of the package writes them."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

#: The summary of a latency or error distribution: name → percentile.
PERCENTILES: tuple[tuple[str, float], ...] = (("p50", 50.0), ("p90", 90.0), ("p99", 99.0), ("max", 100.0))


def percentiles(samples: Iterable[float], scale: float = 1.0, digits: int | None = None,
                levels: Sequence[tuple[str, float]] = PERCENTILES) -> dict[str, float | None]:
    """``{"p50": …, "p90": …, "p99": …, "max": …}`` of the finite ``samples`` times ``scale``;
    every value None when there are none. ``digits`` rounds."""
    values = np.asarray([v for v in samples if np.isfinite(v)], dtype=float) * scale
    if not values.size:
        return {name: None for name, _ in levels}
    out = {name: float(np.percentile(values, q)) for name, q in levels}
    if digits is not None:
        out = {name: round(v, digits) for name, v in out.items()}
    return out  # type: ignore[return-value]


def finite_median(values: Iterable[float]) -> float | None:
    """Median of the finite ``values``; None when there are none."""
    array = np.asarray(list(values), dtype=float)
    array = array[np.isfinite(array)]
    return float(np.median(array)) if array.size else None


def finite_max(values: Iterable[float]) -> float | None:
    """Largest finite value; None when there are none."""
    array = np.asarray(list(values), dtype=float)
    array = array[np.isfinite(array)]
    return float(np.max(array)) if array.size else None


def percentiles_us(samples_s: Iterable[float]) -> dict[str, float | None]:
    """:func:`percentiles` of times in seconds, reported in microseconds."""
    return percentiles(samples_s, scale=1e6)
