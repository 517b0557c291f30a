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
