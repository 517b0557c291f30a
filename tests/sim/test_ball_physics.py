"""The balls on the carpet, and the ball against the foot, kept to the figures teams model.

SPL carpet: a rolling ball decelerates at 0.27 m/s² (NaoTH, μ = 0.0275) to 0.35 m/s² (B-Human,
``ballSpecification.cfg``); ``shared/reference/kick_facts.md`` names the sources.
"""

from __future__ import annotations

import numpy as np
import pytest

from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup
from wbc_kick.sim.world import SimConfig, Simulation

#: Rolling deceleration band of the SPL teams' ball models [m/s²].
DECELERATION_BAND = (0.27, 0.35)


def _rolling_deceleration(ball: str, speed: float) -> float:
    """Fit of the speed decay of a ball set rolling (no slip) at ``speed`` [m/s], far from the robot."""
    sim = Simulation(SimConfig(ball=ball))
    radius = float(sim.ball_position()[2])
    sim.set_ball(np.array([0.5, 1.0, radius]), np.array([speed, 0.0, 0.0]), rolling=True)
    times, speeds = [], []
    for _ in range(100):  # 1 s
        sim.step(sim.target)
        times.append(sim.time)
        speeds.append(float(np.linalg.norm(sim.ball_velocity()[:2])))
    assert min(speeds) > 0.2, "the ball stopped within the fit window"
    return float(-np.polyfit(times, speeds, 1)[0])


@pytest.mark.parametrize("speed", [1.0, 2.0])
@pytest.mark.parametrize("ball", ["orange", "spl"])
def test_rolling_ball_decelerates_like_on_spl_carpet(ball, speed):
    deceleration = _rolling_deceleration(ball, speed)
    assert DECELERATION_BAND[0] <= deceleration <= DECELERATION_BAND[1], deceleration


@pytest.mark.parametrize("rolling", [True, False])
@pytest.mark.parametrize("direction_deg", [10.0, 20.0, 30.0])
def test_a_free_ball_keeps_its_direction(direction_deg, rolling):
    """Off the floor's axes a ball rolls, and slides, straight: the friction cone is elliptic. With
    MuJoCo's default pyramidal cone the friction is anisotropic, and a ball started sliding at 20°
    drifted about 9° towards the pyramid's diagonal, 20 cm off its line within 2 m."""
    sim = Simulation(SimConfig())
    radius = float(sim.ball_position()[2])
    start = np.array([0.5, 1.0, radius])
    heading = np.radians(direction_deg)
    sim.set_ball(start, 2.0 * np.array([np.cos(heading), np.sin(heading), 0.0]), rolling=rolling)
    for _ in range(300):  # 3 s: past the slide into the roll
        sim.step(sim.target)
    travelled = sim.ball_position()[:2] - start[:2]
    assert np.linalg.norm(travelled) > 1.5
    assert np.degrees(np.arctan2(travelled[1], travelled[0])) == pytest.approx(direction_deg, abs=0.2)


def test_rolling_start_does_not_slide():
    """A ball set rolling keeps its speed within the rolling loss (a sliding start loses ~40 %)."""
    sim = Simulation(SimConfig())
    radius = float(sim.ball_position()[2])
    sim.set_ball(np.array([0.5, 1.0, radius]), np.array([1.0, 0.0, 0.0]), rolling=True)
    for _ in range(10):
        sim.step(sim.target)
    assert np.linalg.norm(sim.ball_velocity()[:2]) == pytest.approx(1.0 - 0.1 * 0.35, abs=0.03)


def test_ball_leaves_the_toe_at_the_toes_speed():
    """The default kick: the ball's speed just after contact against the real toe's speed when it
    met the ball. A light ball (55 g) hit by a much heavier foot leaves at about (1 + e) v_toe for
    a restitution e. Measured 2.28 / 2.13 m/s = 1.07: e ≈ 0.07, a nearly plastic toe–ball contact
    (soft contact, damping ratio 0.5). No published restitution of the SPL ball against a NAO foot
    was found; B-Human's 1.8 m/s ball from its strongest kick is in the same range as the foot
    speeds NaoTH reports (≈ 1.8 m/s), which also implies a ratio near 1."""
    result = run_kick(KickSetup(vision="truth"))
    assert result["outcome"] == "kicked"
    ratio = result["ball_speed_mps"] / result["foot_speed_at_contact_mps"]
    assert 0.95 <= ratio <= 1.3, ratio
