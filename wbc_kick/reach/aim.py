"""Aiming with the kick model: the commanded direction whose predicted ball direction is the request.

At the start of the execution the toe's position is known, so the swing's features
(:func:`~wbc_kick.reach.kick_model.swing_features`) are known for every candidate command θ_c.
:func:`aim_kick` scans θ_c = θ* + k·``step_deg`` within ±``max_correction_deg`` of the requested
θ* and keeps the candidate whose predicted outgoing direction θ_c + e(θ_c) is closest to θ*,
among those whose foot target is reachable and whose features lie inside the model's training
range (the model is not trusted outside it). Ties go to the smallest correction. Every candidate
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
from wbc_kick.reach.kick_model import KickModel, swing_features
from wbc_kick.reach.request import KickGeometry, KickRequest, kick_geometry

#: Largest correction of the commanded direction [deg].
MAX_CORRECTION_DEG = 20.0
#: Scan step of the commanded direction [deg].
AIM_STEP_DEG = 0.5


@dataclass(frozen=True, eq=False)
class AimedKick:
    """The swing's command after aiming.

    Attributes:
        geometry: p_h, p_f, v_h of the commanded direction.
        commanded_deg: θ_c [deg] in Σ_sup.
        predicted_deg: the model's predicted outgoing direction θ_c + e(θ_c) [deg].
        precision_deg: the model's predicted precision σ̂ [deg] at θ_c.
        corrected: whether θ_c differs from the request (False also when no candidate was usable).
    """

    geometry: KickGeometry
    commanded_deg: float
    predicted_deg: float
    precision_deg: float
    corrected: bool


def _geometry(request: KickRequest, direction_deg: float, ball_radius: float, toe_lift: float) -> KickGeometry:
    turned = KickRequest(request.ball_position, direction_vector(direction_deg), request.foot)
    g = kick_geometry(turned, ball_radius)
    return KickGeometry(g.hitting_spot, g.foot_target + np.array([0.0, 0.0, toe_lift]), g.hit_direction)


def aim_kick(model: KickModel, request: KickRequest, toe: FloatArray, foot: str, ball_radius: float,
             reachable: Callable[[FloatArray], bool], toe_lift: float = 0.0,
             max_correction_deg: float = MAX_CORRECTION_DEG, step_deg: float = AIM_STEP_DEG) -> AimedKick:
    """The command for ``request`` (Σ_sup, ``foot`` kicking) from toe position ``toe`` [m] (module doc).

    ``reachable(p_f)`` says whether a foot target can be reached (the grid's test).
    """
    wanted = math.degrees(math.atan2(request.direction[1], request.direction[0]))
    side = 1.0 if foot == "left" else -1.0
    steps = round(max_correction_deg / step_deg)
    offsets = np.arange(-steps, steps + 1) * step_deg
    candidates = [wanted + float(o) for o in offsets[np.argsort(np.abs(offsets), kind="stable")]]
    geometries = [_geometry(request, c, ball_radius, toe_lift) for c in candidates]
    features = np.array([swing_features(toe, g, foot) for g in geometries])
    predicted = np.asarray(candidates) + side * model.error_deg(features)
    spread = model.spread_deg(features)
    usable = model.in_domain(features) & np.array([reachable(g.foot_target) for g in geometries])
    nominal = geometries[0]  # offset 0 comes first
    if not usable.any():
        return AimedKick(nominal, wanted, float(predicted[0]), float(spread[0]), False)
    miss = np.where(usable, np.abs(predicted - wanted), np.inf)
    best = int(np.argmin(miss))  # the first minimum: the smallest correction among equals
    return AimedKick(geometries[best], candidates[best], float(predicted[best]), float(spread[best]), best != 0)
