"""Aiming with the kick model: the commanded direction whose predicted ball direction is the request.

At the start of the execution the toe's position is known, so the swing's features
(:func:`~wbc_kick.reach.kick_model.swing_features`) are known for every candidate command θ_c.
:func:`aim_kick` scans θ_c = θ* + k·``step_deg`` within ±``max_correction_deg`` of the requested
θ* and keeps the candidate whose predicted outgoing direction θ_c + e(θ_c) is closest to θ*,
among those whose swing is reachable, no more crooked than the request's own (its start at most
:data:`MAX_EXTRA_OFFSET` farther beside the hit line), whose p_f keeps its distance from the
support sole (at least :data:`MIN_SUPPORT_CLEARANCE`, or the request's own where that is less)
and whose features lie inside the model's training range (the model is not trusted outside it).
Ties go to the smallest correction. Where the request's own swing lies outside the training range, a
candidate is taken only where its predicted miss is within its σ̂: one the model expects to miss is
no better than the request, whose outcome it cannot tell. Without that, the map's balls outside the
kicking foot kicked 45° across were turned 12–13° back into the range, predicted 12° off, and left
11.1–11.6° off (session 21's run), where the request itself leaves 0.0–2.1° off; on development
seeds 7 and 8 it changed 17 of 400 commands, 15 of them for the better (1.05° / 5.82° → 0.93° / 5.72°
and 0.95° / 9.52° → 0.98° / 9.02°).
The reachability test covers the whole swing, not p_f alone: turning v_h about the ball moves p_f
and the follow-through, and a follow-through that ends outside the verified space (e.g. against
the support foot, for a ball between the feet kicked inward) tipped the robot over in wrap-up. Every candidate
keeps the ball point p_b: only the hitting spot, the foot target and v_h turn about it (eqs 1–3
with v_b = (cos θ_c, sin θ_c, 0)).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.geometry import direction_vector
from wbc_kick.model.stance import other_foot
from wbc_kick.model.support import sole_footprint
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.kick_model import FEATURES, KickModel, swing_features
from wbc_kick.reach.request import KickGeometry, KickRequest, kick_geometry

#: Largest correction of the commanded direction [deg].
MAX_CORRECTION_DEG = 20.0
#: Scan step of the commanded direction [deg].
AIM_STEP_DEG = 0.5
#: A candidate may start its swing at most this much farther beside its hit line than the
#: request's own swing does [m]. A correction that makes the swing crooked (a sideways step at
#: speed just before the ball) tipped the robot over after the kick (session 9, 5 mm then). With
#: the retraction planned for the aimed line (``KickConfig.aim_in_planning``) the toe waits near it,
#: and 15 mm let 17 of the 36 development kicks whose best command missed by more than 1° reach the
#: request (``nominal_set.py --seed 7``: 1.74° / 6.16° → 1.55° / 5.65°, median / p90, no fall;
#: 30 mm and no limit gave the same).
MAX_EXTRA_OFFSET = 0.015
#: A candidate's p_f (the toe centre at contact) stays at least this far from the support sole's
#: outline [m], or as far as the request's own p_f where that is less. Aiming a kick across the body
#: turns v_h outward and so moves p_f towards the support foot. In the 900 training kicks the five
#: that fell had p_f 43–55 mm from the support sole (5 of the 116 under 60 mm, none of the 784
#: farther out); in the one traced, the correction had moved p_f 8 mm inward, and the follow-through
#: and the servos' overshoot put the kicking foot on the support foot's toe. Since the sole turns
#: in near the support foot (session 11) 50 mm kicked both development draws without a fall
#: (``nominal_set.py --seed 7``: 1.55° / 5.65° → 1.41° / 4.85°; seed 8: 1.45° / 5.34°, against
#: 1.82° / 6.07° with session 14's aim); 40 mm gained little more (1.37° / 4.85°).
MIN_SUPPORT_CLEARANCE = 0.05


@dataclass(frozen=True, eq=False)
class AimedKick:
    """The swing's command after aiming.

    Attributes:
        geometry: p_h, p_f, v_h of the commanded direction.
        commanded_deg: θ_c [deg] in Σ_sup.
        predicted_deg: the model's predicted outgoing direction θ_c + e(θ_c) [deg].
        precision_deg: the model's predicted precision σ̂ [deg] at θ_c (its expected |residual|).
        corrected: whether θ_c differs from the request (False also when no candidate was usable).
        requested_deg: the requested direction θ* [deg].
    """

    geometry: KickGeometry
    commanded_deg: float
    predicted_deg: float
    precision_deg: float
    corrected: bool
    requested_deg: float

    @property
    def error_deg(self) -> float:
        """The predicted |direction error| [deg]: √((θ_pred − θ*)² + σ̂²), the miss the model expects
        when no usable command reaches the request, and its scatter. Over the nominal set its Spearman ρ
        against the real |error| is 0.74, σ̂'s alone 0.23 and ĝ(p_r)'s −0.39 (session 9)."""
        return math.hypot(self.predicted_deg - self.requested_deg, self.precision_deg)


def support_clearance(point: FloatArray, footprint: FloatArray) -> float:
    """Distance [m] of ``point``'s (x, y) from the convex ``footprint`` outline (K, 2) [m], 0 inside."""
    return float(support_clearances(np.asarray(point, dtype=float)[None, :2], footprint)[0])


def support_clearances(points: FloatArray, footprint: FloatArray) -> FloatArray:
    """:func:`support_clearance` of each row (x, y) of ``points`` (N, 2) [m]; (N,)."""
    p = np.asarray(points, dtype=float)[:, None, :2]  # (N, 1, 2) against the K edges
    a = np.asarray(footprint, dtype=float)
    edge = np.roll(a, -1, axis=0) - a
    d = p - a  # (N, K, 2)
    s = np.clip((d[..., 0] * edge[:, 0] + d[..., 1] * edge[:, 1]) / (edge[:, 0] * edge[:, 0] + edge[:, 1] * edge[:, 1]),
                0.0, 1.0)
    gap = a + s[..., None] * edge - p
    nearest = np.min(np.sqrt(gap[..., 0] * gap[..., 0] + gap[..., 1] * gap[..., 1]), axis=1)
    cross = edge[:, 0] * d[..., 1] - edge[:, 1] * d[..., 0]  # CCW: all ≥ 0 inside
    return np.where(np.all(cross >= 0.0, axis=1), 0.0, nearest)


def _geometry(request: KickRequest, direction_deg: float, ball_radius: float, toe_lift: float) -> KickGeometry:
    turned = KickRequest(request.ball_position, direction_vector(direction_deg), request.foot)
    return kick_geometry(turned, ball_radius, toe_lift=toe_lift)


@dataclass(frozen=True, eq=False)
class AimScan:
    """The candidates of one aim (:func:`scan_aim`), smallest correction first (index 0: the request).

    Attributes:
        commanded_deg: θ_c [deg] of each candidate (C,).
        geometries: p_h, p_f, v_h of each.
        predicted_deg: the model's predicted outgoing direction θ_c + e(θ_c) [deg] (C,).
        spread_deg: the model's σ̂ [deg] (C,).
        in_domain: the candidate's features lie inside the training range (C,).
        straight: its swing starts at most ``max_extra_offset`` farther beside its line (C,).
        clear: its p_f keeps its distance from the support sole (C,).
        requested_deg: θ* [deg].
    """

    commanded_deg: FloatArray
    geometries: list[KickGeometry]
    predicted_deg: FloatArray
    spread_deg: FloatArray
    in_domain: np.ndarray
    straight: np.ndarray
    clear: np.ndarray
    requested_deg: float

    @property
    def miss_deg(self) -> FloatArray:
        """|predicted − requested| [deg] of each candidate."""
        return np.abs(self.predicted_deg - self.requested_deg)

    @property
    def usable(self) -> np.ndarray:
        """Candidates that meet every condition but the swing's reachability (with the request's own
        swing outside the training range, only those predicted within their σ̂ of it: module doc)."""
        miss = self.miss_deg
        trusted = self.in_domain[0] | (miss <= self.spread_deg)
        return self.in_domain & self.straight & self.clear & np.isfinite(miss) & trusted


def scan_aim(model: KickModel, request: KickRequest, toe: FloatArray, foot: str, ball_radius: float,
             toe_lift: float = 0.0, max_correction_deg: float = MAX_CORRECTION_DEG, step_deg: float = AIM_STEP_DEG,
             max_extra_offset: float = MAX_EXTRA_OFFSET,
             min_support_clearance: float = MIN_SUPPORT_CLEARANCE) -> AimScan:
    """Every candidate θ_c for ``request`` (Σ_sup, ``foot`` kicking) from toe position ``toe`` [m],
    with its prediction and the conditions of the module doc but reachability."""
    wanted = math.degrees(math.atan2(request.direction[1], request.direction[0]))
    side = 1.0 if foot == "left" else -1.0
    steps = round(max_correction_deg / step_deg)
    offsets = np.arange(-steps, steps + 1) * step_deg
    candidates = wanted + offsets[np.argsort(np.abs(offsets), kind="stable")]
    geometries = [_geometry(request, float(c), ball_radius, toe_lift) for c in candidates]
    features = np.array([swing_features(toe, g, foot) for g in geometries])
    lateral = np.abs(features[:, FEATURES.index("lateral_offset_m")])
    clearance = support_clearances(np.array([g.foot_target for g in geometries]), sole_footprint(other_foot(foot)))
    return AimScan(candidates, geometries, candidates + side * model.error_deg(features), model.spread_deg(features),
                   model.in_domain(features), lateral <= lateral[0] + max_extra_offset,
                   clearance >= min(float(clearance[0]), min_support_clearance), wanted)


def aim_kick(model: KickModel, request: KickRequest, toe: FloatArray, foot: str, ball_radius: float,
             reachable: Callable[[KickGeometry], bool], toe_lift: float = 0.0,
             max_correction_deg: float = MAX_CORRECTION_DEG, step_deg: float = AIM_STEP_DEG,
             max_extra_offset: float = MAX_EXTRA_OFFSET,
             min_support_clearance: float = MIN_SUPPORT_CLEARANCE) -> AimedKick:
    """The command for ``request`` (Σ_sup, ``foot`` kicking) from toe position ``toe`` [m] (module doc).

    ``reachable(geometry)`` says whether a candidate's swing stays in the reachable space (the
    controller checks p_f and the end of the follow-through against its grid).
    """
    scan = scan_aim(model, request, toe, foot, ball_radius, toe_lift, max_correction_deg, step_deg,
                    max_extra_offset, min_support_clearance)
    usable, miss = scan.usable, scan.miss_deg
    # The swing's reachability (two grid look-ups) is asked in the order of the predicted miss,
    # smallest correction first among equals, until one passes: that one is the best usable.
    for best in np.argsort(np.where(usable, miss, np.inf), kind="stable"):
        if not usable[best]:
            break
        if reachable(scan.geometries[best]):
            return _aimed(scan, int(best))
    return _aimed(scan, 0)  # offset 0 first


def _aimed(scan: AimScan, index: int) -> AimedKick:
    return AimedKick(scan.geometries[index], float(scan.commanded_deg[index]), float(scan.predicted_deg[index]),
                     float(scan.spread_deg[index]), index != 0, scan.requested_deg)


def aim_in_grid(model: KickModel, request: KickRequest, toe: FloatArray, foot: str, ball_radius: float,
                grid: ReachableGrid, follow_through: float, toe_lift: float = 0.0,
                max_extra_offset: float = MAX_EXTRA_OFFSET) -> AimedKick:
    """:func:`aim_kick` with the swing checked against ``grid``: p_f and the follow-through's end
    (``follow_through`` [m] past p_f along v_h) each within a cell diagonal of a reachable cell."""
    near = grid.resolution * math.sqrt(3.0)

    def swing_reachable(g: KickGeometry) -> bool:
        ends = (g.foot_target, g.foot_target + follow_through * g.hit_direction)
        return all(grid.nearest_reachable(p, near) is not None for p in ends)

    return aim_kick(model, request, toe, foot, ball_radius, swing_reachable, toe_lift=toe_lift,
                    max_extra_offset=max_extra_offset)


def planning_turn(model: KickModel, request: KickRequest, retraction_point: FloatArray, foot: str,
                  ball_radius: float, grid: ReachableGrid, follow_through: float, toe_lift: float = 0.0) -> float:
    """The correction [deg] of the request's direction to plan the retraction for.

    The aim at the start of the execution may only turn v_h a little: the toe waits at p_r on the
    request's hit line, and a larger turn would start the swing beside the new line
    (:data:`MAX_EXTRA_OFFSET`). Aimed here, at planning, the retraction is planned for the turned
    line and the toe waits on it. The toe's place is not known yet: it is taken as the request's
    p_r turned about the ball with the line (twice: the turn found first places the toe for the
    second), and the swing's straightness is not asked (the toe will be on the line it aims for).
    """
    ball = np.asarray(request.ball_position, dtype=float)
    arm = np.asarray(retraction_point, dtype=float) - ball
    turn = 0.0
    for _ in range(2):
        c, s = math.cos(math.radians(turn)), math.sin(math.radians(turn))
        toe = ball + np.array([c * arm[0] - s * arm[1], s * arm[0] + c * arm[1], arm[2]])
        aimed = aim_in_grid(model, request, toe, foot, ball_radius, grid, follow_through, toe_lift,
                            max_extra_offset=math.inf)
        turn = aimed.commanded_deg - aimed.requested_deg if aimed.corrected else 0.0
    return turn
