"""Sole footprints and the support polygon (the CoM's static-balance region).

A footprint is the outline of a sole's contact shapes (heel box + round toe, see
:mod:`wbc_kick.model.nao_data`) in that sole's frame; the support polygon is the convex hull
of the footprints of the soles on the ground. Half-planes are ``A p ≤ b`` with unit normals, so
``b - A p`` is the distance of p to each edge [m].
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import InvalidRequestError
from wbc_kick.model import nao_data as nd

_ARC_POINTS = 9


@cache
def sole_footprint(side: str) -> FloatArray:
    """Footprint of the ``"left"`` or ``"right"`` sole in its sole frame, (K, 2) [m], CCW (read-only,
    made once per side: the wrap-up asks for it on the tick the foot lands)."""
    sign = 1.0 if side == "left" else -1.0
    y_c = sign * nd.TOE_CENTER_Y_LEFT
    r = nd.FOOT_FRONT_RADIUS
    angles = np.linspace(-np.pi / 2, np.pi / 2, _ARC_POINTS)
    arc = np.column_stack([nd.TOE_CENTER_X + r * np.cos(angles), y_c + r * np.sin(angles)])
    heel = np.array([[nd.SOLE_BACK_X, y_c + r], [nd.SOLE_BACK_X, y_c - r]])
    footprint = np.vstack([arc, heel])
    footprint.flags.writeable = False
    return footprint


def convex_hull_ccw(points: FloatArray) -> FloatArray:
    """The convex hull's vertices of 2-D ``points`` (N, 2) [m], counter-clockwise from the lowest-x
    (then lowest-y) point, without collinear points (Andrew's monotone chain).

    In plain Python because the hulls here have ~22 points (both soles, on the tick the kicking foot
    lands): scipy's ConvexHull costs ~35–55 µs a call with its set-up, this ~17 µs (timeit).
    InvalidRequestError when the points span no area.
    """
    pts = sorted(set(map(tuple, np.asarray(points, dtype=float)[:, :2].tolist())))

    def half(sequence: list[tuple[float, float]]) -> list[tuple[float, float]]:
        chain: list[tuple[float, float]] = []
        for x, y in sequence:
            while len(chain) >= 2:
                (ax, ay), (bx, by) = chain[-2], chain[-1]
                if (bx - ax) * (y - ay) - (by - ay) * (x - ax) > 0.0:  # a left turn: b stays
                    break
                chain.pop()
            chain.append((x, y))
        return chain

    hull = half(pts)[:-1] + half(pts[::-1])[:-1]
    if len(hull) < 3:
        raise InvalidRequestError(f"a convex polygon needs 3 points not on one line, got {len(pts)} distinct points")
    return np.array(hull)


@dataclass(frozen=True)
class SupportPolygon:
    """A convex polygon: vertices (K, 2) CCW, and half-planes A p ≤ b with unit-norm rows of A."""

    vertices: FloatArray
    A: FloatArray
    b: FloatArray

    @classmethod
    def from_points(cls, points: FloatArray) -> SupportPolygon:
        """Convex hull of 2-D points [m] (:func:`convex_hull_ccw`)."""
        return cls.from_convex_ccw(convex_hull_ccw(points))

    @classmethod
    def from_convex_ccw(cls, vertices: FloatArray) -> SupportPolygon:
        """The polygon of vertices (K, 2) [m] already convex and counter-clockwise (no hull: a
        sole footprint mapped by a pose whose sole is not upside down); edge i runs from vertex i
        to vertex i + 1, its unit outward normal is the edge direction turned clockwise."""
        vertices = np.asarray(vertices, dtype=float)
        edges = np.concatenate([vertices[1:], vertices[:1]]) - vertices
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
        """Area centroid [m] (computed once per polygon: the wrap-up asks for it every tick)."""
        x, y = self.vertices.T
        x_next, y_next = np.concatenate([self.vertices[1:], self.vertices[:1]]).T  # vertex i + 1, as the edges
        cross = x * y_next - x_next * y
        area = 0.5 * cross.sum()
        cx = ((x + x_next) * cross).sum() / (6 * area)
        cy = ((y + y_next) * cross).sum() / (6 * area)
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
