"""Sole footprints and the support polygon (the CoM's static-balance region).

A footprint is the outline of a sole's contact shapes (heel box + round toe, see
:mod:`wbc_kick.model.nao_data`) in that sole's frame; the support polygon is the convex hull
of the footprints of the soles on the ground. Half-planes are ``A p ≤ b`` with unit normals, so
``b - A p`` is the distance of p to each edge [m].
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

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

    @classmethod
    def from_convex_ccw(cls, vertices: FloatArray) -> SupportPolygon:
        """The polygon of vertices (K, 2) [m] already convex and counter-clockwise (no hull: a
        sole footprint mapped by a pose whose sole is not upside down); edge i runs from vertex i
        to vertex i + 1, its unit outward normal is the edge direction turned clockwise."""
        vertices = np.asarray(vertices, dtype=float)
        edges = np.roll(vertices, -1, axis=0) - vertices
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        return cls(vertices=vertices, A=normals, b=np.einsum("ij,ij->i", normals, vertices))

    def signed_distance(self, point: FloatArray) -> float:
        """Distance of ``point`` inside the polygon to its nearest edge [m]; negative outside.

        Outside it is the most violated half-plane's distance, a lower bound of the true
        negative distance that is exact along edge normals.
        """
        return float(np.min(self.b - self.A @ np.asarray(point, dtype=float)[:2]))

    def shrunk(self, margin: float) -> SupportPolygon:
        """The polygon with every edge moved inward by ``margin`` [m]."""
        return SupportPolygon(self.vertices, self.A, self.b - margin)

    @cached_property
    def centroid(self) -> FloatArray:
        """Area centroid [m] (computed once per polygon: the wrap-up asks for it every tick, and
        the four ``np.roll`` cost ~70 µs)."""
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        area = 0.5 * cross.sum()
        cx = ((x + np.roll(x, -1)) * cross).sum() / (6 * area)
        cy = ((y + np.roll(y, -1)) * cross).sum() / (6 * area)
        return np.array([cx, cy])


_FOOTPRINTS = {side: np.column_stack([sole_footprint(side), np.zeros(len(sole_footprint(side)))])
               for side in ("left", "right")}


def transform_footprint(side: str, rotation: FloatArray, translation: FloatArray) -> FloatArray:
    """Footprint of one sole mapped by a sole pose (3×3 rotation, translation) to the xy-plane."""
    return (_FOOTPRINTS[side] @ np.asarray(rotation).T + np.asarray(translation))[:, :2]


def sole_polygon(side: str, rotation: FloatArray, translation: FloatArray) -> SupportPolygon:
    """The support polygon of one sole at a pose: the mapped footprint, without a hull while the
    sole faces down (its projection is then still convex and counter-clockwise), else its hull."""
    points = transform_footprint(side, rotation, translation)
    if float(np.asarray(rotation)[2, 2]) > 1e-6:
        return SupportPolygon.from_convex_ccw(points)
    return SupportPolygon.from_points(points)
