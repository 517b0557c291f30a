"""The tick's kinematics compiled to C against Pinocchio's, the library cache, and the fallback."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wbc_kick.control.config import KickConfig
from wbc_kick.control.kinematics_backend import (
    CompiledTickKinematics,
    PinocchioTickKinematics,
    library_key,
    tick_functions,
    tick_kinematics_backend,
)
from wbc_kick.errors import CompileError, ConfigError
from wbc_kick.model.compiled import compile_library
from wbc_kick.model.kinematics import NaoKinematics

FIELDS = ("q", "u", "toe", "J_toe", "kick_sole", "kick_rotation", "J_kick_angular", "torso_rotation",
          "J_torso_angular", "com", "J_com", "J_yaw_momentum", "task_rows")


@pytest.fixture(scope="module")
def kin() -> NaoKinematics:
    return NaoKinematics()


@pytest.mark.parametrize("support", ["left", "right"])
def test_compiled_tick_kinematics_match_pinocchio(kin: NaoKinematics, support: str) -> None:
    """Every field of the compiled TickKinematics (the geometric Jacobians, the centroidal yaw row,
    the rooted q) equals Pinocchio's to rounding, on random configurations within the limits."""
    compiled, reference = CompiledTickKinematics(kin, support), PinocchioTickKinematics(kin, support)
    rng = np.random.default_rng(11 + len(support))
    for _ in range(12):
        u = kin.actuated_from_q(kin.random_configuration(rng))
        got, expected = compiled(u), reference(u)
        assert (got.support, got.kick) == (expected.support, expected.kick)
        for name in FIELDS:
            np.testing.assert_allclose(getattr(got, name), getattr(expected, name), rtol=0, atol=1e-12, err_msg=name)
        assert np.abs(expected.J_yaw_momentum).max() > 1e-3  # a row that is not trivially zero
        # The measured CoM, with the hip pair apart as a reading may have it and a tilted IMU.
        naoqi = kin.naoqi_from_q(kin.random_configuration(rng))
        imu = rng.normal(size=4)
        imu /= np.linalg.norm(imu)
        np.testing.assert_allclose(compiled.measured_com(naoqi, imu), reference.measured_com(naoqi, imu),
                                   rtol=0, atol=1e-12)


def test_each_call_returns_its_own_arrays(kin: NaoKinematics) -> None:
    compiled = CompiledTickKinematics(kin, "right")
    u = kin.actuated_from_q(kin.random_configuration(np.random.default_rng(0)))
    first = compiled(u)
    toe = first.toe.copy()
    compiled(u + 0.1)
    np.testing.assert_array_equal(first.toe, toe)


def test_the_library_is_compiled_once_per_folder(kin: NaoKinematics, tmp_path: Path) -> None:
    path = compile_library("nao_tick", library_key(kin), lambda: tick_functions(kin), tmp_path)
    assert path.is_file() and path.parent == tmp_path

    def must_not_run() -> list:
        raise AssertionError("the library was generated again")

    assert compile_library("nao_tick", library_key(kin), must_not_run, tmp_path) == path
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # the work folder is gone


def test_without_a_compiler_the_tick_falls_back_to_pinocchio(kin: NaoKinematics, tmp_path: Path,
                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("WBC_KICK_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    with pytest.raises(CompileError, match="no C compiler"):
        CompiledTickKinematics(kin, "left")
    backend = tick_kinematics_backend(kin, "left", "compiled")
    assert backend.backend == "pinocchio"
    assert backend.note is not None and "no-such-compiler" in backend.note
    assert list((tmp_path / "cache").iterdir()) == []  # nothing half-built is left
    assert tick_kinematics_backend(kin, "left", "pinocchio").note is None


def test_a_compiler_error_is_reported(kin: NaoKinematics, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CC", "false")  # a "compiler" that exits 1
    with pytest.raises(CompileError, match="false failed"):
        compile_library("nao_tick", library_key(kin), lambda: tick_functions(kin), tmp_path)


def test_an_unknown_backend_is_refused(kin: NaoKinematics) -> None:
    with pytest.raises(ConfigError, match="kinematics must be one of compiled, pinocchio"):
        KickConfig(kinematics="fast")
    with pytest.raises(ConfigError, match="compiled, pinocchio"):
        tick_kinematics_backend(kin, "left", "fast")
