"""The models are found from a source/editable install and from an installed wheel."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import formulations
from wbc_kick.errors import FormulationUnavailableError, UnknownNameError
from wbc_kick.model.files import MODELS_ENV, models_dir

REPO = Path(__file__).resolve().parents[1]


def test_editable_install_finds_the_repository_models():
    assert models_dir().resolve() == (REPO / "models").resolve()


def test_models_env_override(tmp_path, monkeypatch):
    (tmp_path / "nao").mkdir()
    monkeypatch.setenv(MODELS_ENV, str(tmp_path))
    assert models_dir() == tmp_path


def test_installed_wheel_carries_and_finds_the_models(tmp_path):
    wheel_dir = tmp_path / "wheel"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                    "-w", str(wheel_dir), str(REPO)], check=True)
    wheel = next(wheel_dir.glob("wbc_kick-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    for required in ("wbc_kick/_models/nao/nao.urdf", "wbc_kick/_models/nao/nao.xml",
                     "wbc_kick/_models/nao/scene.xml", "formulations/__init__.py"):
        assert required in names, required
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site), str(wheel)],
                   check=True)
    probe = "from wbc_kick.model.files import models_dir; from wbc_kick.model.kinematics import NaoKinematics; " \
            "NaoKinematics(); print(models_dir())"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, cwd=tmp_path,
                         env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"}).stdout.strip()
    assert Path(out).resolve() == (site / "wbc_kick" / "_models").resolve()


def test_formulation_registry_rejects_unknown_names():
    with pytest.raises(UnknownNameError, match="unknown formulation 'nope'"):
        formulations.get("nope")


def test_formulation_registry_reports_missing_dependencies(monkeypatch):
    monkeypatch.setitem(formulations.REGISTRY, "ghost", "formulations.does_not_exist:Ghost")
    with pytest.raises(FormulationUnavailableError, match="'ghost' is unavailable"):
        formulations.get("ghost")


def test_the_public_api_is_exported_lazily():
    """``import wbc_kick`` loads no simulator or vision; every public name then resolves."""
    code = ("import sys, wbc_kick; heavy = [m for m in ('mujoco', 'cv2', 'pinocchio') if m in sys.modules]; "
            "assert not heavy, heavy; "
            "missing = [n for n in wbc_kick.__all__ if getattr(wbc_kick, n, None) is None]; "
            "assert not missing, missing; print('ok')")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr
