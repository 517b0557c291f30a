"""The wrap-up phase (paper §II.A): the foot back over its stand place, down, the CoM back between the feet.

A break-off on lost balance instead puts the foot down right below it (:meth:`WrapUp.land_here`),
to widen the support polygon at once; a foot that comes down off its stand place (its sole caught
the floor on the way) stays where it landed too.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.control.phase import Targets
from wbc_kick.control.tick import TickKinematics
from wbc_kick.control.toe_route import ToeRoute, smooth
from wbc_kick.model.nao_data import FOOT_HEIGHT, TOE_LEFT
from wbc_kick.model.support import SupportPolygon, sole_footprint, transform_footprint

#: Toe height of the kick point above the sole [m].
TOE_ABOVE_SOLE = TOE_LEFT[2] + FOOT_HEIGHT


class BothFeetPolygon:
    """Both soles' hull in Σ_sup. The kicking sole is on the ground only where it stands (or where
    a break-off put it down), so the hull is computed once per landing."""

    def __init__(self, support: str, foot: str) -> None:
        self.support, self.foot = support, foot
        self._polygon: SupportPolygon | None = None

    def at(self, tk: TickKinematics) -> SupportPolygon:
        if self._polygon is None:
            pts = np.vstack([sole_footprint(self.support),
                             transform_footprint(self.foot, tk.kick_rotation, tk.kick_sole)])
            self._polygon = SupportPolygon.from_points(pts)
        return self._polygon

    def forget(self) -> None:
        """The kicking foot landed elsewhere: the next call computes the hull anew."""
        self._polygon = None


#: A toe this close above its stand height [m] is down (its sole on the floor).
LANDED_HEIGHT = 0.005


@dataclass
class WrapUp:
    """The wrap-up's stages: 0 back over the stand place (first away from the support leg), 1 down,
    2 the CoM back between the feet; then done.

    Attributes:
        config: the kick's settings (speeds [m/s], times [s], clearance [m]).
        foot: the kicking foot.
        dt: control period [s].
        toe_stance: the lifted one-leg stance's toe [m].
        com_support: the one-leg stance's CoM target [m].
        support_polygon: the support sole's polygon (the controller tells single support by this object).
        both_feet: the double-support polygon.
    """

    config: KickConfig
    foot: str
    dt: float
    toe_stance: FloatArray
    com_support: FloatArray
    support_polygon: SupportPolygon
    both_feet: BothFeetPolygon
    stage: int = 0
    stage_start: float = 0.0
    com_start: FloatArray = field(default_factory=lambda: np.zeros(2))
    landing: FloatArray | None = None
    #: The posture the kick started from [rad] (25): the foot goes down and the CoM back into it.
    stand_posture: FloatArray | None = None
    _hold: FloatArray | None = None
    _return_route: ToeRoute | None = None

    def begin(self, t: float, tk: TickKinematics | None, toe0: FloatArray) -> None:
        """Enter wrap-up at ``t`` [s] with the toe where ``tk`` has it; ``toe0`` is its stand place."""
        self.stage, self.stage_start, self._return_route = 0, t, None
        self.com_start = self.com_support.copy()
        self._hold = tk.toe.copy() if tk is not None else self.toe_stance
        if tk is not None and tk.toe[2] < toe0[2] + 0.005:
            # Broken off before the foot left the ground: only bring the CoM back.
            self.stage = 2
            self.com_start = tk.com[:2].copy()

    def land_here(self, t: float, toe: FloatArray, toe0: FloatArray) -> None:
        """Put the foot down right below ``toe`` (balance is being lost), skipping the return."""
        self.landing = np.array([toe[0], toe[1], toe0[2]])
        self._next_stage(t, 1)

    def targets(self, t: float, tk: TickKinematics, toe0: FloatArray, com0: FloatArray) -> tuple[Targets, bool]:
        """This tick's targets, and whether the wrap-up has ended."""
        c = self.config
        step = c.wrapup_speed * self.dt
        clear = TOE_ABOVE_SOLE + c.clearance
        lifted_over_stand = np.array([toe0[0], toe0[1], self.toe_stance[2]])
        elapsed = t - self.stage_start
        if self.stage == 0 and elapsed < c.wrapup_settle_time:  # let the body settle after the kick
            hold = self._hold if self._hold is not None else self.toe_stance
            return Targets(toe=hold, com_xy=self.com_support, polygon=self.support_polygon, toe_step=step,
                           toe_height_min=clear, posture_legs=c.weights.posture_wrapup), False
        if self.stage == 0:  # back over the stand place, lifted: first away from the support leg
            if self._return_route is None:
                outward = 1.0 if self.foot == "left" else -1.0
                aside_y = toe0[1] if outward * (toe0[1] - tk.toe[1]) > 0 else tk.toe[1]
                aside = np.array([tk.toe[0], aside_y, max(tk.toe[2], self.toe_stance[2])])
                self._return_route = ToeRoute(np.array([tk.toe, aside, lifted_over_stand]), c.wrapup_speed,
                                              c.execution_acceleration)
            target = self._return_route.advance(self.dt)
            if np.linalg.norm(tk.toe - lifted_over_stand) < 0.01 or elapsed > 2.0 + c.wrapup_settle_time:
                self._next_stage(t)
            return Targets(toe=target, com_xy=self.com_support, polygon=self.support_polygon, toe_step=step,
                           toe_height_min=clear, posture_legs=c.weights.posture_wrapup), False
        if self.stage == 1:  # foot down (where it is, when balance was lost)
            landing = toe0 if self.landing is None else self.landing
            reached = bool(np.linalg.norm(tk.toe - landing) < 0.003)
            if reached or elapsed > 1.0:
                if not reached and self.landing is None and tk.toe[2] < landing[2] + LANDED_HEIGHT:
                    # Down but off its stand place (the sole caught the floor on the way): it stays
                    # where it is. Dragged on towards the stand place while the CoM comes onto it,
                    # the loaded sole pushed the body over the support sole's outer edge (VI.C, a
                    # ball at (0.19, −0.045) kicked 18° across: the toe 15 mm inside its place).
                    self.landing = np.array([tk.toe[0], tk.toe[1], landing[2]])
                if self.landing is not None:
                    self.both_feet.forget()
                self._next_stage(t)
            return Targets(toe=landing, com_xy=self.com_support, polygon=self.support_polygon,
                           toe_step=step if self.landing is not None else step * 0.5,
                           posture_legs=c.weights.posture_wrapup, posture_reference=self._stand()), False
        s = smooth(elapsed / c.shift_time)  # CoM back between the feet
        polygon = self.both_feet.at(tk)
        feet = com0 if self.landing is None else polygon.centroid
        landing = toe0 if self.landing is None else self.landing
        done = elapsed >= c.shift_time + 0.2
        return Targets(toe=landing, com_xy=(1 - s) * self.com_start + s * feet, polygon=polygon,
                       posture_legs=c.weights.posture_wrapup, posture_reference=self._stand()), done

    def _stand(self) -> FloatArray | None:
        """The stand posture to go back to, once the foot is over its stand place (None: not known)."""
        return None if self.landing is not None else self.stand_posture

    def _next_stage(self, t: float, stage: int | None = None) -> None:
        self.stage = self.stage + 1 if stage is None else stage
        self.stage_start = t
        if self.stage == 2:
            self.com_start = self.com_support.copy()
