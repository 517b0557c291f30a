"""The two SPL balls (facts sheet §7)."""

from __future__ import annotations

from dataclasses import dataclass

from wbc_kick.errors import UnknownNameError


@dataclass(frozen=True)
class Ball:
    """A kickable ball.

    Attributes:
        name: registry name.
        radius: r_b [m].
        mass: [kg].
        rolling_friction: MuJoCo rolling-friction coefficient [m], chosen so a
            rolling ball decelerates by about 0.35 m/s² on the carpet (B-Human's
            ballSpecification); a ≈ μ_r g / (r (1 + 2/3)) for a thin shell.
    """

    name: str
    radius: float
    mass: float
    rolling_friction: float


BALLS: dict[str, Ball] = {
    # ~2010 orange SPL ball: 65 mm, 55 g.
    "orange": Ball("orange", radius=0.0325, mass=0.055, rolling_friction=0.0019),
    # current black-and-white SPL ball: 100 mm, 45 g.
    "spl": Ball("spl", radius=0.050, mass=0.045, rolling_friction=0.0029),
}
DEFAULT_BALL = "orange"


def get_ball(name: str) -> Ball:
    """Return the ball called ``name``; raise :class:`UnknownNameError` otherwise."""
    try:
        return BALLS[name]
    except KeyError:
        raise UnknownNameError("ball", name, BALLS) from None
