"""The reference solver end to end: request → p_h, p_f → p_r → path, with the committed grids."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from wbc_kick.cli.main import main
from wbc_kick.model.balls import get_ball
from wbc_kick.model.frames import stand_to_support, support_from_torso, transform_point
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import single_support_stance
from wbc_kick.reach.planner import grid_file, load_grids, plan_kick
from wbc_kick.reach.request import KickRequest

R_B = get_ball("orange").radius


@pytest.fixture(scope="module")
def grids():
    return load_grids("kinematic")


def test_straight_kick_in_front_of_the_left_foot(grids):
    request = KickRequest.planar(0.16, 0.10, 0.0, R_B, foot="left")
    plan = plan_kick(request, grids, R_B)
    assert plan.reachable, plan.reason
    assert plan.retraction.g_hat > 0.99
    assert plan.retraction.point[0] < plan.geometry.foot_target[0]  # retracted behind the target
    waypoints = plan.path.waypoints
    assert all(grids["left"].contains(w) for w in waypoints)
    assert np.linalg.norm(waypoints[-1] - plan.geometry.foot_target) <= grids["left"].resolution * np.sqrt(3)


def test_far_ball_is_unreachable_not_an_exception(grids):
    plan = plan_kick(KickRequest.planar(0.8, 0.1, 0.0, R_B, foot="left"), grids, R_B)
    assert not plan.reachable and plan.reason.startswith("unreachable")


def test_auto_picks_the_foot_on_the_ball_side(grids):
    left = plan_kick(KickRequest.planar(0.17, 0.06, 0.0, R_B, foot="auto"), grids, R_B)
    right = plan_kick(KickRequest.planar(0.17, -0.06, 0.0, R_B, foot="auto"), grids, R_B)
    assert left.reachable and right.reachable
    assert left.foot == "left" and right.foot == "right"


def test_frames_round_trip():
    kin = NaoKinematics()
    q = single_support_stance(kin, "right")
    T = support_from_torso(kin, q, "right")
    kin.forward(q)  # q is rooted at the right sole, so world = Σ_sup
    torso_point = np.array([0.01, 0.02, 0.03])
    world = kin.frame_placement("torso").act(torso_point)
    assert np.allclose(transform_point(T, torso_point), world, atol=1e-12)
    assert np.allclose(stand_to_support([0.1, 0.0, 0.0], "right"), [0.1, 0.05, 0.0])


def test_retract_cli_json(capsys):
    assert main(["retract", "--ball", "0.16,0.10", "--direction", "0", "--foot", "left", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in ("hitting_spot_m", "foot_target_m", "retraction_point_m", "f_delta", "g_hat", "reachable",
                "path_length_m"):
        assert key in result
    assert result["reachable"] is True
    assert result["hitting_spot_m"] == pytest.approx([0.16 - R_B, 0.10, R_B], abs=1e-6)


def test_reachable_info_cli_json(capsys):
    assert main(["reachable", "info", str(grid_file("kinematic", "left")), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {"stage", "foot", "resolution_m", "reachable_cells", "bounds_m"} <= set(info)
    assert len(info["bounds_m"]) == 3 and all(len(b) == 2 for b in info["bounds_m"])


def test_reachable_plot_cli(tmp_path):
    out = tmp_path / "grid.png"
    assert main(["reachable", "plot", str(grid_file("kinematic", "left")), "--out", str(out),
                 "--ball", "0.16,0.1", "--direction", "-20"]) == 0
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize(("argv", "message"), [
    (["retract", "--ball", "0.1,nan", "--direction", "0"], "finite"),
    (["retract", "--ball", "0.1", "--direction", "0"], "X,Y or X,Y,Z"),
    (["retract", "--ball", "0.1,0.1,-0.2", "--direction", "0"], "below the ground"),
    (["retract", "--ball", "0.1,0.1", "--direction", "inf"], "finite"),
    (["retract", "--ball", "0.1,0.1", "--direction", "0", "--delta", "2"], "within [0, 1]"),
    (["reachable", "info", "missing.npz"], "missing.npz"),
])
def test_retract_bad_input(argv, message, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "wbc_kick.cli", *argv], capture_output=True, text=True,
                          cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert message in proc.stderr


def test_corrupt_grid_file_cli(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file at all")
    proc = subprocess.run([sys.executable, "-m", "wbc_kick.cli", "reachable", "info", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "bad.npz" in proc.stderr
