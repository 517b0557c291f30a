"""The wrap-up's landing: a foot that came down off its stand place stays where it is."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from wbc_kick.control.config import KickConfig
from wbc_kick.control.wrapup import LANDED_HEIGHT, BothFeetPolygon, WrapUp
from wbc_kick.model.support import SupportPolygon, sole_footprint

TOE0 = np.array([0.054, -0.106, 0.015])  # the right toe's stand place in the left sole's frame [m]
SOLE_TO_TOE = np.array([0.0994, -0.0056, 0.015])  # a flat right sole's toe from its origin [m] (near enough)


def _wrapup() -> WrapUp:
    wrapup = WrapUp(KickConfig(), "right", 0.01, toe_stance=TOE0 + np.array([0.0, 0.0, 0.03]), com_support=np.zeros(2),
                    support_polygon=SupportPolygon.from_points(sole_footprint("left")),
                    both_feet=BothFeetPolygon("left", "right"))
    wrapup.stage, wrapup.stage_start = 1, 0.0  # the foot is going down
    return wrapup


def _kinematics(toe: np.ndarray) -> SimpleNamespace:
    """What the wrap-up reads of a tick: the toe, and the kicking sole's pose for the feet's hull."""
    return SimpleNamespace(toe=toe, kick_rotation=np.eye(3), kick_sole=toe - SOLE_TO_TOE)


@pytest.mark.parametrize(("offset", "lands_where_it_is"), [
    ((0.003, 0.015, 0.001), True),                     # down, 15 mm inside its place: stays there
    ((0.003, 0.015, LANDED_HEIGHT + 0.01), False),     # still in the air when the time is up
    ((0.001, 0.002, 0.0), False),                      # reached its place
])
def test_a_foot_down_off_its_place_is_not_dragged_there(offset: tuple[float, float, float],
                                                         lands_where_it_is: bool) -> None:
    wrapup = _wrapup()
    toe = TOE0 + np.array(offset)
    _, done = wrapup.targets(1.01, _kinematics(toe), TOE0, np.zeros(2))  # type: ignore[arg-type]
    assert not done and wrapup.stage == 2
    targets, _ = wrapup.targets(1.02, _kinematics(toe), TOE0, np.zeros(2))  # type: ignore[arg-type]
    if lands_where_it_is:
        np.testing.assert_allclose(wrapup.landing, [toe[0], toe[1], TOE0[2]])
        np.testing.assert_allclose(targets.toe, wrapup.landing)
        feet = SupportPolygon.from_points(np.vstack([sole_footprint("left"), sole_footprint("right")[:, :2]
                                                     + (toe - SOLE_TO_TOE)[:2]]))
        np.testing.assert_allclose(targets.polygon.centroid, feet.centroid, atol=1e-12)  # the feet as they are
    else:
        assert wrapup.landing is None
        np.testing.assert_allclose(targets.toe, TOE0)
