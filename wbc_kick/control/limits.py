"""Limits of the per-tick QP over Δu: each returns a typed :class:`~wbc_kick.control.qp.Constraint`
l ≤ G Δu ≤ h (±:data:`INF` where a side is open), in Σ_sup [m, rad].
"""

from __future__ import annotations

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.qp import Constraint
from wbc_kick.control.tick import TickKinematics
from wbc_kick.model.support import SupportPolygon
from wbc_kick.reach.grid import ReachableGrid

#: The CoM polygon block always has this many rows (unused rows are inactive), so the QP keeps
#: one shape over the whole kick and the solver workspace can be reused.
POLYGON_ROWS = 16
INF = 1e20  # OSQP's infinity

#: Open sides (read-only; every constraint's bounds are copied into the assembled problem).
_OPEN_LOWER = np.full(POLYGON_ROWS, -INF)
_OPEN_UPPER = np.full(POLYGON_ROWS, INF)
_OPEN_LOWER.flags.writeable = _OPEN_UPPER.flags.writeable = False

#: A toe this close to the reachable cells [m] is held to them (farther: the rows are inactive).
REACHABLE_CAPTURE = 0.05
#: Largest inward CoM move the polygon rows demand in one tick when the CoM is outside [m].
COM_RECOVERY_STEP = 0.002


def polygon_rows(tk: TickKinematics, polygon: SupportPolygon) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(A, A J_com,xy, A c_xy) of the polygon's first POLYGON_ROWS half-planes: the CoM and the
    capture-point rows share them."""
    A = polygon.A[:POLYGON_ROWS]
    return A, A @ tk.J_com[:2], A @ tk.com[:2]


def com_polygon_constraint(tk: TickKinematics, polygon: SupportPolygon, margin: float) -> Constraint:
    """CoM ground projection inside the polygon shrunk by ``margin``: A (c + J Δu) ≤ b − margin.

    A row the CoM already violates asks for at most COM_RECOVERY_STEP of recovery per tick, so
    the rows stay feasible when a phase switches to a smaller polygon.
    """
    A, AJ, Ac = polygon_rows(tk, polygon)
    G = np.zeros((POLYGON_ROWS, tk.J_com.shape[1]))
    upper = np.full(POLYGON_ROWS, INF)
    G[: len(A)] = AJ
    upper[: len(A)] = polygon_upper(polygon, margin, Ac)
    return Constraint("com_polygon", G, _OPEN_LOWER, upper)


def polygon_upper(polygon: SupportPolygon, margin: float, Ac: FloatArray) -> FloatArray:
    """The upper bounds b − margin − A c of the polygon rows (``Ac``: A c of their half-planes) [m],
    each at least −COM_RECOVERY_STEP: a row already violated asks for a bounded recovery."""
    return np.maximum(polygon.b[: len(Ac)] - margin - Ac, -COM_RECOVERY_STEP)


#: Standard gravity [m/s²].
GRAVITY = 9.81


def capture_point_gain(tk: TickKinematics, dt: float) -> tuple[float, float]:
    """(ω, k): ω = sqrt(g / z_c) [1/s] of the linear inverted pendulum at the CoM height z_c above
    the support sole, and k = 1 + 1/(ω dt), the factor that maps the CoM's move in one tick to the
    capture point's: ξ' = c + J Δu + (J Δu / dt) / ω = c + k J Δu (ċ the commanded tick's velocity)."""
    omega = float(np.sqrt(GRAVITY / max(float(tk.com[2]), 1e-3)))
    return omega, 1.0 + 1.0 / (omega * dt)


def capture_point(tk: TickKinematics, du: FloatArray, dt: float) -> FloatArray:
    """Linearised capture point ξ = c + ċ/ω after the tick Δu, ċ ≈ J_com Δu / dt (xy) [m]."""
    _, k = capture_point_gain(tk, dt)
    return np.asarray(tk.com[:2] + k * (tk.J_com[:2] @ du))


def capture_point_constraint(tk: TickKinematics, polygon: SupportPolygon, margin: float, dt: float) -> Constraint:
    """Dynamic balance: the capture point ξ = c + ċ/ω (ω = sqrt(g/z_c), ċ ≈ J_com Δu / dt) inside
    the polygon shrunk by ``margin`` [m]: A (c + k J_com Δu) ≤ b − margin, k = 1 + 1/(ω dt).

    It limits the CoM's speed towards an edge to ω × its distance from it (the quasi-static
    ``com_polygon`` rows only keep the position). Rows the CoM already violates ask for at most
    COM_RECOVERY_STEP of capture-point recovery per tick (always feasible with the CoM rows).
    """
    _, k = capture_point_gain(tk, dt)
    A, AJ, Ac = polygon_rows(tk, polygon)
    G = np.zeros((POLYGON_ROWS, tk.J_com.shape[1]))
    upper = np.full(POLYGON_ROWS, INF)
    G[: len(A)] = k * AJ
    upper[: len(A)] = polygon_upper(polygon, margin, Ac)
    return Constraint("capture_point", G, _OPEN_LOWER, upper)


def joint_bounds(u: FloatArray, lower: FloatArray, upper: FloatArray, max_step: FloatArray) -> Constraint:
    """Position limits and velocity limits × dt: max(l − u, −v dt) ≤ Δu ≤ min(h − u, v dt).

    If u is already outside a limit, the bound moves it back at most one velocity step.
    """
    lo, hi = joint_step_bounds(u, lower, upper, max_step)
    return Constraint("joint_limits", np.eye(len(u)), lo, hi)


def joint_step_bounds(u: FloatArray, lower: FloatArray, upper: FloatArray,
                      max_step: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(lo, hi) of :func:`joint_bounds` [rad]."""
    hi = np.minimum(upper - u, max_step)
    return np.minimum(np.maximum(lower - u, -max_step), hi), hi


def clearance_constraint(tk: TickKinematics, toe_height_min: float) -> Constraint:
    """Kicking toe at least ``toe_height_min`` [m] above the floor (sole parallel: sole + 15 mm)."""
    return Constraint("clearance", tk.J_toe[2:3], np.array([toe_height_min - tk.toe[2]]), _OPEN_UPPER[:1])


def reachable_box_constraint(tk: TickKinematics, grid: ReachableGrid | None) -> Constraint:
    """Keep the toe inside reachable cells: within the current cell's box, widened by one cell
    towards each passable face neighbour (:attr:`~wbc_kick.reach.grid.ReachableGrid.passable_boxes`).
    A toe outside the passable cells is held to the box of the nearest reachable one within
    REACHABLE_CAPTURE (it may only move back in). Inactive (±inf) when ``grid`` is None or no
    reachable cell is that near.

    Passable are the reachable cells and, in a grid with stage-1 postures, the cells stage 1 reached
    that stage 2 did not verify: stage 2 leaves isolated "short" holes without a blocking joint, and
    the toe must be able to pass them on its way to a verified cell."""
    return Constraint("reachable_space", tk.J_toe, *reachable_box_bounds(tk, grid))


def reachable_box_bounds(tk: TickKinematics, grid: ReachableGrid | None) -> tuple[FloatArray, FloatArray]:
    """(lower, upper) of the toe's move J_toe Δu [m] in :func:`reachable_box_constraint`."""
    index = grid.index_of(tk.toe) if grid is not None else None
    if grid is not None and (index is None or not grid.passable[index]):
        index = grid.nearest_reachable(tk.toe, REACHABLE_CAPTURE)
    if grid is None or index is None:
        return _OPEN_LOWER[:3], _OPEN_UPPER[:3]
    low, high = grid.passable_boxes
    # Never infeasible: the toe may always stay where it is.
    return np.minimum(low[index] - tk.toe, 0.0), np.maximum(high[index] - tk.toe, 0.0)
