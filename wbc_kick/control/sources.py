"""Where targets come from when not from the kick's own plan.

The stage-2 grid generator and the experiments hold the foot at points of their own (cell by
cell, or the one-leg stance) instead of a planned retraction; a camera observer points the head
at the ball. They hand the controller a source at construction instead of setting its state.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from wbc_kick.arrays import FloatArray, as_vector3

#: (HeadYaw, HeadPitch) [rad] the head should turn to, asked once per tick.
HeadTargetSource = Callable[[], tuple[float, float]]


class ToeTargetSource(Protocol):
    """Replaces the planned retraction: in retraction the toe goes where the source says, and no
    ball is planned for (the request is not checked)."""

    def toe_target(self, stance_toe: FloatArray) -> FloatArray:
        """The toe target [m] in Σ_sup at this tick; ``stance_toe`` is the one-leg stance's toe."""
        ...


@dataclass
class HeldToeTarget:
    """A toe target [m] in Σ_sup that its owner moves; None holds the one-leg stance's toe."""

    point: FloatArray | None = None

    def move_to(self, point: FloatArray) -> None:
        """Hold the toe at ``point`` [m] from the next tick on."""
        self.point = np.array(as_vector3(point, "toe target"))

    def toe_target(self, stance_toe: FloatArray) -> FloatArray:
        return stance_toe if self.point is None else self.point
