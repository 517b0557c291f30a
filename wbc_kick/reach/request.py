"""Kick request (p_b, v_b) and the kick geometry derived from it (paper §II.B and §II.E, eqs 1–3).

All vectors are in the support-foot frame Σ_sup: origin at the support sole, x forward,
y to the left, z up (paper §II.D: the ball does not move in this frame while the body does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wbc_kick.arrays import as_vector3
from wbc_kick.errors import InvalidRequestError
from wbc_kick.geometry import direction_vector
from wbc_kick.model.nao_data import FOOT_FRONT_RADIUS

#: Shortest direction vector accepted before normalisation [-]; shorter ones have no reliable direction.
MIN_DIRECTION_NORM = 1e-6
#: Valid values of :attr:`KickRequest.foot` (the KICKING foot; "auto" lets the planner choose).
KICK_FEET = ("left", "right", "auto")


def _frozen_vector(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """``value`` as a read-only float (3,) array; InvalidRequestError if it is not a finite 3-vector."""
    vector = np.array(as_vector3(value, name), dtype=np.float64)
    vector.flags.writeable = False
    return vector


@dataclass(frozen=True, eq=False)
class KickRequest:
    """A kick request (p_b, v_b) of the paper's §II.B.

    Attributes:
        ball_position: p_b ∈ R³ [m], the ball centre in Σ_sup; z ≥ 0 (not below the ground).
        direction: v_b ∈ R³, the intended ball direction; normalised here to ‖v_b‖ = 1.
        foot: the kicking foot, one of :data:`KICK_FEET`.

    Arrays are stored read-only. Equality is identity (numpy arrays have no scalar ``==``).
    """

    ball_position: NDArray[np.float64]
    direction: NDArray[np.float64]
    foot: str = "auto"

    def __post_init__(self) -> None:
        position = _frozen_vector(self.ball_position, "ball_position")
        direction = _frozen_vector(self.direction, "direction")
        norm = float(np.linalg.norm(direction))
        if norm < MIN_DIRECTION_NORM:
            raise InvalidRequestError(
                f"direction must be a non-zero vector, got {direction.tolist()} "
                f"(norm {norm:.3g} < {MIN_DIRECTION_NORM:g})"
            )
        if position[2] < 0.0:
            raise InvalidRequestError(
                f"ball centre is below the ground: ball_position z = {position[2]:.6g} m, must be >= 0"
            )
        if not isinstance(self.foot, str) or self.foot not in KICK_FEET:
            raise InvalidRequestError(f"unknown kicking foot {self.foot!r}; valid feet: {', '.join(KICK_FEET)}")
        unit = direction / norm
        unit.flags.writeable = False
        object.__setattr__(self, "ball_position", position)
        object.__setattr__(self, "direction", unit)

    @classmethod
    def planar(cls, x: float, y: float, direction_deg: float, ball_radius: float, foot: str = "auto") -> KickRequest:
        """A ball lying on the ground at (x, y) [m], kicked horizontally.

        The ball centre is p_b = (x, y, r_b) and v_b = (cos θ, sin θ, 0) with θ = ``direction_deg``
        [deg]: 0 is straight ahead (+x), positive turns to the left (+y).
        """
        for name, value in (("x", x), ("y", y), ("direction_deg", direction_deg), ("ball_radius", ball_radius)):
            if not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value):
                raise InvalidRequestError(f"{name} must be a finite number, got {value!r}")
        if ball_radius <= 0.0:
            raise InvalidRequestError(f"ball_radius must be > 0 m, got {ball_radius!r}")
        return cls(
            ball_position=np.array([x, y, ball_radius], dtype=np.float64),
            direction=direction_vector(direction_deg),
            foot=foot,
        )


@dataclass(frozen=True, eq=False)
class KickGeometry:
    """Where the foot must meet the ball (paper Fig. 1).

    Attributes:
        hitting_spot: p_h [m], the contact point on the ball surface (eq 1).
        foot_target: p_f [m], the centre of the foot's round front at contact (eq 2).
        hit_direction: v_h (unit), the direction the foot must push at p_h (eq 3).
    """

    hitting_spot: NDArray[np.float64]
    foot_target: NDArray[np.float64]
    hit_direction: NDArray[np.float64]


def _positive_radius(value: float, name: str) -> float:
    if not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value) or value <= 0.0:
        raise InvalidRequestError(f"{name} must be a finite number > 0 m, got {value!r}")
    return float(value)


def kick_geometry(
    request: KickRequest, ball_radius: float, foot_front_radius: float = FOOT_FRONT_RADIUS, toe_lift: float = 0.0
) -> KickGeometry:
    """Hitting spot, foot target and hit direction of a request (eqs 1–3).

    Ball and round foot front are treated as two spheres touching along v_b::

        p_h = p_b − v_b · r_b      (1)
        p_f = p_h − v_b · r_f      (2)
        v_h = v_b                  (3)

    Args:
        request: the kick request (p_b, v_b).
        ball_radius: r_b [m], > 0.
        foot_front_radius: r_f [m], > 0, half the sole width (round front of the NAO foot).
        toe_lift: p_f is raised this much [m] above the hitting line (the toe meets the ball above
            its centre; see :func:`~wbc_kick.reach.planner.plan_for_foot`).
    """
    r_b = _positive_radius(ball_radius, "ball_radius")
    r_f = _positive_radius(foot_front_radius, "foot_front_radius")
    v_b = request.direction
    hitting_spot = request.ball_position - v_b * r_b
    foot_target = hitting_spot - v_b * r_f + np.array([0.0, 0.0, float(toe_lift)])
    hit_direction = v_b.copy()
    for vector in (hitting_spot, foot_target, hit_direction):
        vector.flags.writeable = False
    return KickGeometry(hitting_spot=hitting_spot, foot_target=foot_target, hit_direction=hit_direction)
