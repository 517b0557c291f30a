"""Sole footprints and the support polygon (the CoM's static-balance region).

A footprint is the outline of a sole's contact shapes (heel box + round toe, see
:mod:`wbc_kick.model.nao_data`) in that sole's frame; the support polygon is the convex hull
of the footprints of the soles on the ground. Half-planes are ``A p ≤ b`` with unit normals, so
``b - A p`` is the distance of p to each edge [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from wbc_kick.arrays import FloatArray
from wbc_kick.model import nao_data as nd

_ARC_POINTS = 9


def sole_footprint(side: str) -> FloatArray:
    """Footprint of the ``"left"`` or ``"right"`` sole in its sole frame, (K, 2) [m], CCW."""
    sign = 1.0 if side == "left" else -1.0
    y_c = sign * nd.TOE_CENTER_Y_LEFT
    r = nd.FOOT_FRONT_RADIUS
    angles = np.linspace(-np.pi / 2, np.pi / 2, _ARC_POINTS)
    arc = np.column_stack([nd.TOE_CENTER_X + r * np.cos(angles), y_c + r * np.sin(angles)])
    heel = np.array([[nd.SOLE_BACK_X, y_c + r], [nd.SOLE_BACK_X, y_c - r]])
    return np.vstack([arc, heel])


@dataclass(frozen=True)
class SupportPolygon:
    """A convex polygon: vertices (K, 2) CCW, and half-planes A p ≤ b with unit-norm rows of A."""

    vertices: FloatArray
    A: FloatArray
    b: FloatArray

    @classmethod
    def from_points(cls, points: FloatArray) -> SupportPolygon:
        """Convex hull of 2-D points [m]."""
        hull = ConvexHull(np.asarray(points, dtype=float))
        vertices = hull.points[hull.vertices]  # CCW for 2-D hulls
        # hull.equations rows are [n, c] with n·p + c ≤ 0 inside, ‖n‖ = 1.
        return cls(vertices=vertices, A=hull.equations[:, :2].copy(), b=-hull.equations[:, 2].copy())

    def signed_distance(self, point: FloatArray) -> float:
        """Distance of ``point`` inside the polygon to its nearest edge [m]; negative outside.

        Outside it is the most violated half-plane's distance, a lower bound of the true
        negative distance that is exact along edge normals.
        """
        return float(np.min(self.b - self.A @ np.asarray(point, dtype=float)[:2]))

    def shrunk(self, margin: float) -> SupportPolygon:
        """The polygon with every edge moved inward by ``margin`` [m]."""
        return SupportPolygon(self.vertices, self.A, self.b - margin)

    @property
    def centroid(self) -> FloatArray:
        """Area centroid [m]."""
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        area = 0.5 * cross.sum()
        cx = ((x + np.roll(x, -1)) * cross).sum() / (6 * area)
        cy = ((y + np.roll(y, -1)) * cross).sum() / (6 * area)
        return np.array([cx, cy])


def transform_footprint(side: str, rotation: FloatArray, translation: FloatArray) -> FloatArray:
    """Footprint of one sole mapped by a sole pose (3×3 rotation, translation) to the xy-plane."""
    fp = sole_footprint(side)
    pts = np.column_stack([fp, np.zeros(len(fp))])
    return (pts @ np.asarray(rotation).T + np.asarray(translation))[:, :2]
