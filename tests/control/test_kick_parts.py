"""Parts of the kick added for its stability: toe routes, the stabiliser's FSR term, its
relaxation on both feet and the tipping sole left out of it in wrap-up, the reachable-space
capture, the toe lift, the reachable-region split."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from wbc_kick.control.config import KickConfig, StabilizerConfig
from wbc_kick.control.controller import ToeRoute
from wbc_kick.control.limits import INF, REACHABLE_CAPTURE, reachable_box_constraint
from wbc_kick.control.proprioception import Proprioception
from wbc_kick.control.stabilizer import BodyInclinationController
from wbc_kick.control.tick import tick_kinematics
from wbc_kick.errors import ConfigError, UnknownNameError
from wbc_kick.experiments.sweep import random_reachable_setups, split_reachable
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.sensors import FSR_NAMES, SensorReading
from wbc_kick.model.stance import single_support_stance
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.planner import load_grids, plan_for_foot
from wbc_kick.reach.request import KickRequest
from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup

DT = 0.01


def test_toe_route_runs_from_rest_to_rest_within_speed_and_acceleration():
    points = np.array([[0.0, 0.0, 0.04], [0.10, 0.0, 0.04], [0.10, 0.05, 0.04]])
    route = ToeRoute(points, speed=0.9, acceleration=6.0)
    speeds, positions = [0.0], [points[0]]
    for _ in range(200):
        positions.append(route.advance(DT))
        speeds.append(route.velocity)
        if route.finished:
            break
    assert route.finished and np.allclose(positions[-1], points[-1])
    speeds_arr = np.array(speeds)
    assert speeds_arr.max() <= 0.9 + 1e-12
    assert np.all(np.diff(speeds_arr) <= 6.0 * DT + 1e-12)  # speeds up no faster than a
    assert speeds_arr[-1] <= 0.2  # arrives braked (seen 0.15 m/s), not at the 0.9 m/s cruise
    steps = np.linalg.norm(np.diff(np.array(positions), axis=0), axis=1)
    assert np.all(steps <= 0.9 * DT + 1e-12)


def test_stabiliser_integrates_the_cop_error_and_relaxes_on_both_feet():
    config = StabilizerConfig(com_gain=0.0, com_damping=0.0, gains=(0.0, 0.0), cop_gain=1.0, com_limit=0.02)
    stabiliser = BodyInclinationController(config, dt=DT)
    target = np.zeros(2)
    com = np.array([0.0, 0.0, 0.25])
    for _ in range(100):  # CoP 1 cm ahead of the target for 1 s: 1 cm/s × 1 s of correction
        _, offset = stabiliser.update(com, target, cop=np.array([0.01, 0.0]))
    assert offset[0] == pytest.approx(-0.01, abs=1e-9) and offset[1] == 0.0
    for _ in range(1000):
        _, offset = stabiliser.update(com, target, cop=np.array([0.05, 0.0]))
    assert offset[0] == pytest.approx(-0.02)  # clamped at com_limit
    for _ in range(200):  # 2 s on both feet: 10 time constants
        inclination, offset = stabiliser.relax()
    assert np.abs(offset).max() < 0.02 * math.exp(-9) and np.abs(inclination).max() < 1e-6


def _grid_with(template: ReachableGrid, cells: list[tuple[int, int, int]]) -> ReachableGrid:
    occupancy = np.zeros_like(template.occupancy)
    for cell in cells:
        occupancy[cell] = True
    return replace(template, occupancy=occupancy, postures=None, reason=None, blocked_joint=None)  # only these cells


def test_a_toe_outside_the_grid_is_held_to_the_nearest_reachable_cell():
    kin = NaoKinematics()
    template = load_grids("kinematic")["left"]
    tk = tick_kinematics(kin, kin.actuated_from_q(single_support_stance(kin, "right")), "right")
    i, j, k = template.index_of(tk.toe)
    ahead = 3  # the only reachable cell lies 3 cells (3 cm) ahead of the toe
    rows = reachable_box_constraint(tk, _grid_with(template, [(i + ahead, j, k)]))
    assert np.all(np.abs(rows.lower) < INF) and np.all(np.abs(rows.upper) < INF)
    assert np.all(rows.lower <= 0.0) and np.all(rows.upper >= 0.0)  # staying put is always allowed
    assert rows.upper[0] > 0.02 and abs(rows.upper[1]) < 0.01  # it may move in, not sideways away
    empty = reachable_box_constraint(tk, _grid_with(template, []))
    assert np.all(empty.upper >= INF)  # nothing within REACHABLE_CAPTURE: inactive
    assert REACHABLE_CAPTURE > ahead * template.resolution


def test_toe_lift_raises_the_foot_target_and_is_validated():
    grid = load_grids("kinematic")["left"]
    request = KickRequest.planar(0.16, 0.10, 0.0, 0.0325, foot="left")
    flat = plan_for_foot(request, "left", grid, 0.0325, with_path=False)
    lifted = plan_for_foot(request, "left", grid, 0.0325, with_path=False, toe_lift=0.005)
    assert lifted.geometry.foot_target[2] - flat.geometry.foot_target[2] == pytest.approx(0.005)
    assert np.allclose(lifted.geometry.hitting_spot, flat.geometry.hitting_spot)
    for bad in (-0.001, 0.015, math.nan):
        with pytest.raises(ConfigError, match="toe_lift"):
            KickConfig(toe_lift=bad)


def test_reachable_region_split_and_draws_are_deterministic():
    base = KickSetup(foot="auto", grid_stage="kinematic")
    inside, outside = split_reachable([KickSetup(ball_xy=(0.16, 0.05), foot="auto", grid_stage="kinematic"),
                                       KickSetup(ball_xy=(0.16, 0.0), foot="auto", grid_stage="kinematic")])
    assert len(inside) == 1 and inside[0].ball_xy == (0.16, 0.05)  # in front of the left foot
    assert len(outside) == 1  # between the feet, straight: no foot reaches it
    first, draws = random_reachable_setups(5, seed=3, base=base)
    again, _ = random_reachable_setups(5, seed=3, base=base)
    assert first == again and len(first) == 5 and draws >= 5
    assert len({s.seed for s in first}) == 5
    assert split_reachable(first)[1] == []


def test_unknown_grid_stage_is_rejected_with_the_choices():
    with pytest.raises(UnknownNameError, match="physical"):
        KickSetup(grid_stage="dynamic")


@pytest.mark.parametrize("preset", ["default", "severe"])
def test_a_mismatched_robot_stands_still(preset: str) -> None:
    """Perturbed masses and CoMs must be followed by MuJoCo's derived constants: with them stale
    the robot of mismatch seed 7 rocked and fell within 3 s while merely standing (seen)."""
    from wbc_kick.sim.mismatch import apply_mismatch, mismatch_preset
    from wbc_kick.sim.world import SimConfig, Simulation

    for seed in (7, 0):
        sim = Simulation(SimConfig(seed=seed))
        apply_mismatch(sim.model, mismatch_preset(preset), seed=seed + 7919)
        pitch = []
        for _ in range(300):  # 3 s holding the stand setpoints
            sim.step(sim.target.copy())
            rotation, _ = sim.torso_pose()
            pitch.append(math.degrees(math.asin(-rotation[2, 0])))
        assert not sim.fallen()
        assert np.ptp(pitch[150:]) < 1.0, (seed, np.ptp(pitch[150:]))  # [deg]: no growing rocking


def test_push_is_validated_and_moves_the_robot():
    from wbc_kick.errors import InvalidRequestError
    from wbc_kick.session.kick_session import KickSession

    session = KickSession(KickSetup())
    for bad in ([math.nan, 0.0, 0.0], [1.0, 0.0]):
        with pytest.raises(InvalidRequestError, match="impulse"):
            session.push(bad)
    with pytest.raises(InvalidRequestError, match="duration"):
        session.push([0.1, 0.0, 0.0], duration_s=0.0)
    before = session.sim.com().copy()
    session.push([0.5, 0.0, 0.0], duration_s=0.05)  # 0.5 N·s forward on 5.3 kg: ~0.09 m/s
    for _ in range(10):
        session.step()
    assert session.sim.com()[0] - before[0] > 0.002
    assert not np.any(session.sim.data.xfrc_applied)  # released after 50 ms


def test_a_tick_that_raises_holds_the_command_and_breaks_off():
    """Nothing raises inside the control loop: a failing tick (here: an injected bug in the phase
    logic, once retraction runs) holds the last command, keeps the message and ends the kick."""
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    session = KickSession(KickSetup())
    controller = session.controller
    real = controller._phase_targets

    def broken(t, tk, ball):  # type: ignore[no-untyped-def]
        if controller.phase.value == "retraction":
            raise OverflowError("injected")
        return real(t, tk, ball)

    controller._phase_targets = broken  # type: ignore[method-assign]
    while session.phase != "retraction":
        session.step()
    held = controller.u.copy()
    command = controller.tick(session.reading, controller.last_ball)
    assert np.array_equal(command, held)
    assert controller.abort_reason == "error" and controller.phase.value == "wrap-up"
    result = session.run(max_ticks=50)
    assert result["controller_error"] == "OverflowError: injected" and result["controller_tick_errors"] >= 1


def _reading_with_support_loads(loads: dict[str, float]) -> SensorReading:
    fsr = np.array([loads.get(name, 0.0) for name in FSR_NAMES])
    zeros = np.zeros(len(nd.JOINT_NAMES))
    return SensorReading(time=0.0, joint_positions=zeros, joint_velocities=zeros, gyro=np.zeros(3),
                         accelerometer=np.zeros(3), imu_orientation=np.array([1.0, 0.0, 0.0, 0.0]), fsr=fsr)


def test_a_cop_pinned_at_the_fsr_edge_counts_as_the_sole_tipping():
    sensing = Proprioception(NaoKinematics(), "right")
    load = 0.3 * sensing.weight
    flat = sensing.support_cop(_reading_with_support_loads({n: load for n in FSR_NAMES if n.startswith("R")}))
    outer = sensing.support_cop(_reading_with_support_loads({"RFsrFR": 2 * load, "RFsrRR": 2 * load}))
    assert flat is not None and outer is not None
    assert not sensing.sole_tipping(flat)
    assert outer[1] == pytest.approx(-0.0299) and sensing.sole_tipping(outer)  # all on the outer edge
    inside = sensing.support_cop(_reading_with_support_loads(
        {"RFsrFR": 2 * load, "RFsrRR": 2 * load, "RFsrFL": load, "RFsrRL": load}))
    assert inside is not None and not sensing.sole_tipping(inside)


def test_the_sweep_kick_that_rocked_the_sole_over_now_stands():
    # (0.21, 0.09) stand frame, −30°: the follow-through rocked the support sole onto its inner edge,
    # the stabiliser integrated the pinned CoP and threw the robot over the outer edge (session 5's sweep).
    result = run_kick(KickSetup(ball_xy=(0.21, 0.09), direction_deg=-30.0, foot="auto", vision="truth"))
    assert result["outcome"] == "kicked" and not result["fell"]
    assert result["com_margin_min_m"] > 0.0
