"""Bad input at the API edge gives a clear error naming what is wrong and what is allowed."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from wbc_kick.errors import ConfigError, InvalidRequestError, ModelError, UnknownNameError, WbcKickError
from wbc_kick.model.balls import get_ball
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.session.setup import KickSetup
from wbc_kick.sim.loop import run_closed_loop
from wbc_kick.sim.stand import HoldPose
from wbc_kick.sim.world import NoiseConfig, SimConfig, Simulation


def test_missing_model_file(tmp_path):
    with pytest.raises(ModelError, match="does not exist"):
        NaoKinematics(tmp_path / "nope.urdf")
    with pytest.raises(ModelError, match="does not exist"):
        Simulation(scene_path=tmp_path / "nope.xml")


def test_corrupt_model_files(tmp_path):
    urdf = tmp_path / "bad.urdf"
    urdf.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ModelError, match="cannot parse URDF"):
        NaoKinematics(urdf)
    xml = tmp_path / "bad.xml"
    xml.write_text("<mujoco><worldbody><geom type='sphere'/></mujoco>")
    with pytest.raises(ModelError, match="cannot load scene"):
        Simulation(scene_path=xml)


def test_model_without_nao_joints(tmp_path):
    urdf = tmp_path / "other.urdf"
    urdf.write_text("<robot name='x'><link name='a'/></robot>")
    with pytest.raises(ModelError, match="lacks NAO joints"):
        NaoKinematics(urdf)


def test_unknown_names_list_the_valid_ones():
    kin = NaoKinematics()
    with pytest.raises(UnknownNameError, match=r"unknown joint 'LKnee'.*LKneePitch"):
        kin.q_from_joints({"LKnee": 0.1})
    with pytest.raises(UnknownNameError, match=r"unknown frame 'l_foot'.*l_sole"):
        kin.frame_id("l_foot")
    with pytest.raises(UnknownNameError, match=r"unknown ball 'tennis'.*orange, spl"):
        get_ball("tennis")
    with pytest.raises(UnknownNameError, match="unknown ball"):
        SimConfig(ball="tennis")
    sim = Simulation()
    with pytest.raises(UnknownNameError, match=r"unknown keyframe 'sit'.*stand"):
        sim.reset("sit")
    with pytest.raises(UnknownNameError, match="unknown joint"):
        sim.read_sensors().joint("Knee")
    assert issubclass(UnknownNameError, WbcKickError)


@pytest.mark.parametrize("duration", [-1.0, float("nan"), float("inf")])
def test_bad_durations(duration):
    sim = Simulation()
    with pytest.raises(ConfigError, match="duration"):
        run_closed_loop(sim, HoldPose(sim.target), duration)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"physics_dt": 0.005}, "physics_dt"),
    ({"physics_dt": 0.0}, "physics_dt"),
    ({"control_dt": 0.003}, "whole multiple"),
])
def test_bad_sim_config(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        SimConfig(**kwargs)


def test_bad_noise():
    with pytest.raises(ConfigError, match="noise gyro"):
        NoiseConfig(gyro=-1.0)


def test_bad_commands_never_raise_inside_the_loop_but_wrong_shapes_do():
    sim = Simulation()
    command = sim.target.copy()
    command[3] = float("nan")
    before = sim.target.copy()
    sim.step(command)  # a NaN target holds the previous target
    assert sim.target[3] == pytest.approx(before[3])
    with pytest.raises(ConfigError, match="25 entries"):
        sim.step(command[:10])


# ---------------------------------------------------------------------------- the command line's edges

def _cli(argv, capsys):
    """Run ``wbc-kick argv``; (exit status, stderr). argparse's exit and a handler's return alike."""
    from wbc_kick.cli.main import main

    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


def test_negative_numbers_parse_for_every_number_option(capsys):
    from wbc_kick.cli.args import join_negative_values
    from wbc_kick.cli.main import build_parser

    parser = build_parser()
    args = parser.parse_args(join_negative_values(["kick", "--ball", "-0.1,0.1", "--direction", "-1e1"]))
    assert args.ball == (-0.1, 0.1) and args.direction == -10.0
    args = parser.parse_args(join_negative_values(["kick", "--obstacle", "-0.2,-0.1,0.05"]))
    assert args.obstacle == (-0.2, -0.1, 0.05)
    args = parser.parse_args(join_negative_values(["reachable", "plot", "g.npz", "--out", "x.png",
                                                   "--ball", "-0.1,-0.2", "--direction", "-.5"]))
    assert args.ball == (-0.1, -0.2) and args.direction == -0.5
    code, _ = _cli(["retract", "--ball", "0.16,-0.05", "--direction", "-20", "--foot", "right", "--json"], capsys)
    assert code == 0


@pytest.mark.parametrize(("argv", "match"), [
    (["kick", "--seed", "-1"], r"--seed: expected an integer ≥ 0, got '-1'"),
    (["stand", "--seed", "x"], r"--seed: expected an integer, got 'x'"),
    (["experiment", "accuracy", "--jobs", "0"], r"--jobs: expected -1 \(all cores\) or an integer ≥ 1, got '0'"),
    (["experiment", "map", "--jobs", "-5"], r"--jobs: expected -1 \(all cores\) or an integer ≥ 1, got '-5'"),
    (["reachable", "generate", "--jobs", "0"], r"--jobs: expected -1"),
    (["experiment", "accuracy", "--kicks", "-1"], r"--kicks: expected an integer ≥ 1, got '-1'"),
    (["bench", "--kicks", "-1"], r"--kicks: expected an integer ≥ 0, got '-1'"),
    (["tune", "--trials", "0"], r"--trials: expected an integer ≥ 1, got '0'"),
    (["kick", "--power", "abc"], r"--power: expected a number within \(0, 1\], got 'abc'"),
    (["kick", "--power", "0"], r"--power: expected a number within \(0, 1\], got '0'"),
    (["kick", "--arm-abduction", "1"], r"--arm-abduction: expected a number within \[0, 0.8\], got '1'"),
    (["experiment", "map", "--yaw-momentum", "-2"], r"--yaw-momentum: expected a number within \[0, 1000\]"),
    (["kick", "--max-foot-yaw-in", "1"], r"--max-foot-yaw-in: expected a number within \[0, 0.8\], got '1'"),
    (["kickmodel", "fit", "--arm-abduction", "x"], r"--arm-abduction: expected a number within \[0, 0.8\]"),
])
def test_bad_cli_values_name_what_is_allowed(argv, match, capsys):
    code, err = _cli(argv, capsys)
    assert code == 2
    assert re.search(match, err), err


@pytest.mark.parametrize(("argv", "match"), [
    (["tune", "--storage", "nosuch://host/db"], r"unknown database kind 'nosuch'.*'nosuch://host/db'"),
    (["tune", "--storage", "not a url"], r"cannot parse the storage URL 'not a url'"),
    (["tune", "--storage", "postgresql://u:secret@127.0.0.1:1/db"],
     r"cannot reach the storage database at 'postgresql://u:\*\*\*@127.0.0.1:1/db'"),
    (["experiment", "accuracy", "--kicks", "1", "--backend", "dask", "--scheduler", "tcp://127.0.0.1:1"],
     r"cannot reach the Dask scheduler at 'tcp://127.0.0.1:1'"),
    (["experiment", "accuracy", "--kicks", "1", "--backend", "dask", "--scheduler", "http://host:x"],
     r"malformed Dask scheduler address 'http://host:x'"),
    (["experiment", "accuracy", "--kicks", "1", "--backend", "dask"], r"needs --scheduler"),
])
def test_unreachable_services_fail_fast_naming_the_url(argv, match, capsys):
    start = time.perf_counter()
    code, err = _cli(argv, capsys)
    assert time.perf_counter() - start < 5.0
    assert code == 2
    assert re.search(match, err), err
    assert "secret" not in err


@pytest.mark.parametrize("option", ["--json", "--plot", "--video", "--trajectory", "--camera-video"])
def test_output_paths_are_checked_before_the_simulation(option, tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    good = {"--json": ".json", "--plot": ".png", "--video": ".mp4", "--trajectory": ".npz",
            "--camera-video": ".gif"}[option]
    start = time.perf_counter()
    for path, match in [(tmp_path / "x.unknown", "unknown extension '.unknown'; allowed: "),
                        (tmp_path, "is a directory"),
                        (blocker / f"x{good}", "is not a directory")]:
        code, err = _cli(["kick", option, str(path)], capsys)
        assert code == 2
        assert f"argument {option}" in err and match in err, err
    assert time.perf_counter() - start < 5.0  # no kick ran


def test_output_path_without_write_access(tmp_path, monkeypatch):
    from wbc_kick.paths import check_output_path

    monkeypatch.setattr("os.access", lambda path, mode: False)
    with pytest.raises(ValueError, match="no write access"):
        check_output_path(tmp_path / "new" / "x.csv", (".csv",))
    with pytest.raises(ValueError, match="not writable"):
        existing = tmp_path / "x.csv"
        existing.write_text("")
        check_output_path(existing, (".csv",))


# ---------------------------------------------------------------------------- resuming a sweep from its CSV

def _fake_row(setup):
    from wbc_kick.experiments.sweep import COLUMNS, trial_id

    row = dict.fromkeys(COLUMNS, 0.0)
    row.update(trial=trial_id(setup), foot="left", formulation="osqp", outcome="kicked", abort_reason=None,
               fell=False, rolled_2m=True, turned_in_needed=False, kick_model=None, ball_x=setup.ball_xy[0],
               ball_y=setup.ball_xy[1])
    return row


def test_a_sweep_csv_reads_back_what_was_written(tmp_path):
    from wbc_kick.experiments.sweep import grid_setups, read_rows, run_sweep

    setups = grid_setups([(0.16, 0.10), (0.17, 0.10)], [0.0])
    csv_path = tmp_path / "sweep.csv"
    written = run_sweep(setups, jobs=1, progress=False, csv_path=csv_path, backend="threading", row=_fake_row)
    read = read_rows(csv_path)
    assert read == written and read[0]["rolled_2m"] is True and read[0]["fell"] is False


def test_resume_from_a_csv_drops_a_truncated_line_refuses_garbage_and_bad_cells(tmp_path):
    from wbc_kick.experiments.sweep import grid_setups, read_rows, run_sweep

    setups = grid_setups([(0.16, 0.10), (0.17, 0.10), (0.18, 0.10)], [0.0])
    csv_path = tmp_path / "sweep.csv"
    ran = []

    def row(setup):
        ran.append(setup.ball_xy)
        return _fake_row(setup)

    run_sweep(setups, jobs=1, progress=False, csv_path=csv_path, backend="threading", row=row)
    text = csv_path.read_text()
    csv_path.write_text(text[:-25])  # killed while writing the last row
    with pytest.warns(UserWarning, match="truncated last line"):
        assert len(read_rows(csv_path)) == 2
    ran.clear()
    with pytest.warns(UserWarning, match="truncated last line"):
        rows = run_sweep(setups, jobs=1, progress=False, csv_path=csv_path, backend="threading", row=row,
                         resume=True)
    assert ran == [(0.18, 0.10)] and len(rows) == 3
    assert len(read_rows(csv_path)) == 3 and csv_path.read_text().endswith("\n")

    foreign = tmp_path / "foreign.csv"
    foreign.write_text("name,score\nbob,3\n")
    with pytest.raises(ConfigError, match=r"foreign.csv' is not a sweep CSV"):
        run_sweep(setups, jobs=1, progress=False, csv_path=foreign, backend="threading", row=row, resume=True)
    garbage = tmp_path / "garbage.csv"
    garbage.write_bytes(b"\x00\xff\xfe garbage\n")
    with pytest.raises(ConfigError, match=r"garbage\.csv"):
        read_rows(garbage)
    lines = text.splitlines()
    header = lines[0].split(",")
    cells = lines[1].split(",")
    cells[header.index("g_hat")] = "lots"
    bad = tmp_path / "bad_cell.csv"
    bad.write_text("\n".join([lines[0], ",".join(cells)]) + "\n")
    with pytest.raises(ConfigError, match=r"bad_cell.csv:2: column g_hat holds 'lots', expected a number"):
        read_rows(bad)
    short = tmp_path / "short.csv"
    short.write_text("\n".join([lines[0], "abc,1"]) + "\n")
    with pytest.raises(ConfigError, match=r"short.csv:2: 2 cells"):
        read_rows(short)


# ---------------------------------------------------------------------------- the Python API's edges

@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"seed": -1}, ConfigError, "seed must be an integer ≥ 0"),
    ({"seed": 1.5}, ConfigError, "seed must be an integer"),
    ({"seed": True}, ConfigError, "seed must be an integer"),
    ({"mismatch": "heavy"}, UnknownNameError, "unknown mismatch preset 'heavy'.*default, none, severe"),
    ({"mismatch": 3}, ConfigError, "mismatch must be a preset name or a MismatchConfig"),
    ({"config": {}}, ConfigError, "config must be a wbc_kick.control.config.KickConfig"),
    ({"noise": None}, ConfigError, "noise must be a wbc_kick.sim.world.NoiseConfig"),
    ({"camera": 1}, ConfigError, "camera must be a .*CameraConfig"),
    ({"vision": "radar"}, UnknownNameError, "unknown vision 'radar'"),
    ({"ball": 3}, InvalidRequestError, "ball must be a name"),
    ({"ball_xy": ("a", 0.1)}, InvalidRequestError, "ball_xy x .* must be a finite number"),
    ({"ball_xy": (0.16,)}, InvalidRequestError, "ball_xy must be two numbers"),
    ({"direction_deg": "10"}, InvalidRequestError, "direction_deg must be a finite number"),
])
def test_kick_setup_validates_every_field(kwargs, error, match):
    with pytest.raises(error, match=match) as exc:
        KickSetup(**kwargs)
    assert isinstance(exc.value, WbcKickError)


def test_kick_setup_accepts_numpy_coordinates():
    setup = KickSetup(ball_xy=np.array([0.16, 0.10], dtype=np.float32), direction_deg=np.float32(-10.0),
                      seed=np.int64(3))
    assert all(type(v) is float for v in setup.ball_xy) and type(setup.direction_deg) is float
    assert setup.ball_xy == pytest.approx((0.16, 0.10)) and setup.seed == 3 and type(setup.seed) is int
    assert KickSetup(ball_xy=[0.16, 0.10]).ball_xy == (0.16, 0.10)


@pytest.mark.parametrize("ball", [(1e308, 0.1), (0.2, -11.0)])
def test_coordinates_outside_the_field_are_rejected_at_the_edge(ball, capsys):
    with pytest.raises(InvalidRequestError, match=r"outside the field: \|x\| and \|y\| must be at most 10 m"):
        KickSetup(ball_xy=ball)
    code, err = _cli(["kick", "--ball", f"{ball[0]},{ball[1]}"], capsys)
    assert code == 2 and "outside the field" in err


@pytest.mark.parametrize(("ball", "foot"), [((0.05, 0.10), "left"), ((0.0, 0.0), "auto"), ((0.0, -0.1), "right"),
                                           ((0.11, 0.10), "left")])
def test_a_ball_inside_the_robot_is_rejected_at_the_edge(ball, foot, capsys):
    with pytest.raises(InvalidRequestError, match="inside the robot"):
        KickSetup(ball_xy=ball, foot=foot)
    code, err = _cli(["kick", "--ball", f"{ball[0]},{ball[1]}", "--foot", foot], capsys)
    assert code == 2 and "inside the robot" in err
    KickSetup(ball_xy=(0.14, 0.10))  # in front of the toe: fine
    with pytest.raises(InvalidRequestError, match="inside the robot"):
        KickSetup(ball_xy=(0.14, 0.10), ball="spl")  # ... but not the bigger ball


@pytest.fixture(scope="module")
def session():
    from wbc_kick.session.kick_session import KickSession

    s = KickSession(KickSetup(vision="truth"))
    for _ in range(5):
        s.step()
    return s


@pytest.mark.parametrize("bad", [math.nan, math.inf, "10", None, [1.0]])
def test_set_direction_rejects_non_numbers(session, bad):
    with pytest.raises(InvalidRequestError, match="direction"):
        session.set_direction(bad)


@pytest.mark.parametrize(("xy", "velocity"), [
    ((math.nan, 0.1), None), ((0.2, math.inf), None), (("a", 0.1), None), ((0.2,), None), ("ab", None),
    ((0.2, 0.1), (math.nan, 0.0)), ((0.2, 0.1), (0.0, math.inf)), ((0.2, 0.1), ("x", 0.0)), ((0.2, 0.1), (1.0,)),
    ((0.2, 0.1), (30.0, 0.0)), ((20.0, 0.1), None),
])
def test_move_ball_rejects_non_numbers(session, xy, velocity):
    with pytest.raises(InvalidRequestError, match="ball"):
        session.move_ball(xy, velocity_xy=velocity)


@pytest.mark.parametrize(("impulse", "duration", "match"), [
    ([math.nan, 0.0, 0.0], 0.05, "impulse"), (["a", 0.0, 0.0], 0.05, "impulse"), ("abc", 0.05, "impulse"),
    ([11.0, 0.0, 0.0], 0.05, "stronger than the maximum 10 N·s"), ([1.0, 0.0, 0.0], math.inf, "duration"),
    ([1.0, 0.0, 0.0], "0.1", "duration"), ([1.0, 0.0, 0.0], 2.0, "duration"),
])
def test_push_rejects_non_numbers_and_has_a_maximum(session, impulse, duration, match):
    from wbc_kick.session.kick_session import MAX_PUSH_IMPULSE

    assert MAX_PUSH_IMPULSE == 10.0
    with pytest.raises(InvalidRequestError, match=match):
        session.push(impulse, duration)


def test_every_error_derives_from_wbc_kick_error():
    import wbc_kick.errors as errors

    classes = [c for c in vars(errors).values() if isinstance(c, type) and issubclass(c, Exception)]
    assert len(classes) >= 8 and all(issubclass(c, WbcKickError) for c in classes)


def _kick_session(**kwargs):
    from wbc_kick.session.kick_session import KickSession

    return KickSession(KickSetup(vision="truth", **kwargs))


def test_a_finished_kick_is_final():
    from wbc_kick.errors import SessionFinishedError

    s = _kick_session()
    result = s.run()
    assert s.finished and result["outcome"] == "kicked"
    frozen = json.dumps(result)
    for change in (lambda: s.set_direction(30.0), lambda: s.move_ball((0.2, 0.1)),
                   lambda: s.move_ball((0.2, 0.1), velocity_xy=(1.0, 0.0)), lambda: s.push([1.0, 0.0, 0.0])):
        with pytest.raises(SessionFinishedError, match=r"the kick is done .* result is final"):
            change()
    s.withdraw()  # a documented no-op
    for _ in range(5):
        s.step()
    assert json.dumps(s.result()) == frozen and s.result() is result
    assert issubclass(SessionFinishedError, WbcKickError)


def test_a_physics_warning_ends_the_kick_as_an_error():
    s = _kick_session()
    for _ in range(30):
        s.step()
    s.sim.data.qvel[0] = math.nan  # MuJoCo warns (bad qvel) and resets the state
    s.step()
    assert s.finished
    result = s.run()
    assert result["outcome"] == "error" and result["abort_reason"] == "physics_warning"
    assert result["physics_warnings"] and all(n > 0 for n in result["physics_warnings"].values())
    assert "BADQVEL" in " ".join(result["physics_warnings"])
    json.dumps(result)
    assert _kick_session().result()["physics_warnings"] == {}


def test_an_early_abort_ends_early():
    s = _kick_session(ball_xy=(2.0, 0.1))  # unreachable: aborted in the first tick
    start = time.perf_counter()
    result = s.run()
    assert result["outcome"] == "aborted" and result["abort_reason"] == "unreachable"
    assert result["duration_s"] < 2.0 and time.perf_counter() - start < 10.0  # not the 16 s time limit


@pytest.mark.parametrize(("ball", "direction", "foot"), [
    ((0.16, 0.10), 0.0, "left"), ((0.17, -0.10), -20.0, "right"), ((0.16, 0.05), 20.0, "auto"),
    ((0.18, -0.03), -30.0, "auto"), ((0.70, 0.10), 0.0, "left"),
])  # (0.18, −0.03) −30°: no foot reaches it without the turned-in cells (KickConfig.turned_in_fallback)
def test_retract_plans_what_kick_plans(ball, direction, foot, capsys):
    from wbc_kick.cli.main import main

    assert main(["retract", "--ball", f"{ball[0]},{ball[1]}", "--direction", str(direction), "--foot", foot,
                 "--json"]) == 0
    retract = json.loads(capsys.readouterr().out)
    assert retract["grid"] == "physical" and retract["toe_lift_m"] == KickSetup().config.toe_lift
    # retract plans the request's own hit line; a kick model would turn it (KickConfig.aim_in_planning).
    s = _kick_session(ball_xy=ball, direction_deg=direction, foot=foot, kick_model=None)
    assert s.foot == retract["foot"]
    while s.controller.plan is None and s.controller.active:
        s.step()
    if not retract["reachable"]:
        assert s.controller.plan is None and s.controller.abort_reason == "unreachable"
        return
    plan = s.controller.plan
    assert plan is not None and plan.foot == retract["foot"]
    # The kick sees the ball through the simulated sole pose: within a millimetre of the nominal frame.
    np.testing.assert_allclose(plan.geometry.foot_target, retract["foot_target_m"], atol=2e-3)
    np.testing.assert_allclose(plan.retraction.point, retract["retraction_point_m"], atol=0.011)


@pytest.mark.parametrize("where", ["missing", "empty"])
def test_models_env_pointing_nowhere_is_an_error(where, tmp_path, monkeypatch, capsys):
    from wbc_kick.model.files import MODELS_ENV, models_dir

    target = tmp_path / "nowhere"
    if where == "empty":
        target.mkdir()
    monkeypatch.setenv(MODELS_ENV, str(target))
    why = "does not exist" if where == "missing" else "holds no nao/"
    with pytest.raises(ModelError, match=rf"\$WBC_KICK_MODELS='.*nowhere' {why}"):
        models_dir()
    code, err = _cli(["retract", "--ball", "0.16,0.1", "--direction", "0"], capsys)
    assert code == 2 and "WBC_KICK_MODELS" in err


def test_a_closed_pipe_ends_quietly():
    # `wbc-kick retract ... | head`: the reader is gone before the command writes (it closes its end
    # before the command has even imported), so every write meets a broken pipe.
    proc = subprocess.Popen([sys.executable, "-m", "wbc_kick.cli", "retract", "--ball", "0.16,0.1", "--direction",
                             "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 141
    assert "Traceback" not in err and "BrokenPipe" not in err, err


def test_the_python_api_checks_output_paths_before_simulating(tmp_path):
    import time as clock

    from wbc_kick.errors import ConfigError
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    start = clock.perf_counter()
    for kwargs, match in (({"video": tmp_path}, "is a directory"), ({"trajectory": tmp_path / "t.txt"}, "extension"),
                          ({"camera_video": tmp_path / "file.mp4" / "x.mp4"}, "cannot be created")):
        if "camera_video" in kwargs:
            (tmp_path / "file.mp4").write_text("")
        with pytest.raises(ConfigError, match=match):
            KickSession(KickSetup(vision="truth"), **kwargs)
    assert clock.perf_counter() - start < 5.0  # refused before any simulation


def test_kickmodel_fit_refuses_bad_options_before_any_kick(tmp_path, capsys):
    from wbc_kick.cli.main import main

    for argv, match in ((["--include", str(tmp_path / "none.csv")], "expected an existing file"),
                        (["--aim-with", str(tmp_path / "none.json")], "expected an existing file"),
                        (["--kicks", "-1"], "integer ≥ 0"), (["--seed", "0"], "integer ≥ 1"),
                        (["--out", str(tmp_path / "model.txt")], "extension")):
        with pytest.raises(SystemExit) as exc:
            main(["kickmodel", "fit", *argv])
        assert exc.value.code == 2
        assert match in capsys.readouterr().err


def test_kick_flags_make_the_kick_config():
    from wbc_kick.cli.args import kick_config, kick_flags
    from wbc_kick.cli.main import build_parser
    from wbc_kick.control.config import KickConfig

    argv = ["kick", "--turned-in", "--no-aim-in-planning", "--arm-abduction", "0", "--yaw-momentum", "2",
            "--max-foot-yaw-in", "0.3", "--max-foot-yaw-in-lateral", "0.05"]
    args = build_parser().parse_args(argv)
    config = kick_config(args, power=0.5)
    assert config.turned_in_cells and config.arm_abduction == 0.0 and config.weights.yaw_momentum == 2.0
    assert config.max_foot_yaw_in == 0.3 and config.max_foot_yaw_in_lateral == 0.05 and not config.aim_in_planning
    assert config.power == 0.5
    assert kick_flags(args) == " " + " ".join(argv[1:])
    default = build_parser().parse_args(["kick"])
    assert kick_config(default) == KickConfig() and kick_flags(default) == ""  # the defaults are the kick's
