"""The support polygon's hull (plain-Python monotone chain) against scipy's Qhull."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from wbc_kick.errors import InvalidRequestError
from wbc_kick.model.support import SupportPolygon, convex_hull_ccw, sole_footprint, transform_footprint


def _rotation_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_the_hull_has_qhulls_vertices_and_half_planes() -> None:
    """Random clouds and both feet at random poses (the wrap-up's hull): the same vertices, counter-
    clockwise from the lowest x, and the same unit half-planes A p ≤ b, to rounding."""
    rng = np.random.default_rng(5)
    for trial in range(200):
        if trial < 80:
            points = rng.normal(size=(int(rng.integers(3, 40)), 2))
        else:
            points = np.vstack([sole_footprint("left"), transform_footprint(
                "right", _rotation_z(rng.uniform(-1.0, 1.0)), rng.normal(scale=0.1, size=3))])
        polygon = SupportPolygon.from_points(points)
        hull = ConvexHull(points)
        expected = hull.points[hull.vertices]
        start = int(np.lexsort((expected[:, 1], expected[:, 0]))[0])
        np.testing.assert_array_equal(polygon.vertices, np.roll(expected, -start, axis=0))
        for a, b in zip(polygon.A, polygon.b, strict=True):
            match = np.argmin(np.linalg.norm(hull.equations[:, :2] - a, axis=1))
            np.testing.assert_allclose(hull.equations[match], [*a, -b], atol=1e-14)
        inside = polygon.vertices.mean(axis=0)
        assert polygon.signed_distance(inside) > 0.0


def test_collinear_and_repeated_points_are_dropped_and_a_line_is_refused() -> None:
    square = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [0, 2], [0, 1], [1, 0], [1, 1]], dtype=float)
    np.testing.assert_array_equal(convex_hull_ccw(square), [[0, 0], [2, 0], [2, 2], [0, 2]])
    np.testing.assert_allclose(SupportPolygon.from_points(square).centroid, [1.0, 1.0], atol=1e-15)
    with pytest.raises(InvalidRequestError, match="3 points not on one line"):
        convex_hull_ccw(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))


def test_the_footprint_is_made_once_and_read_only() -> None:
    assert sole_footprint("left") is sole_footprint("left")
    assert not sole_footprint("right").flags.writeable
