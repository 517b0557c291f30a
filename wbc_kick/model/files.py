"""Where the model files live, for a source checkout, an editable install and an installed wheel."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from wbc_kick.errors import ModelError

#: Scene file of each ball model, in ``models/nao/``.
SCENE_FILES = {"orange": "scene.xml", "spl": "scene_spl.xml"}
#: Environment variable that overrides the model directory (a folder holding ``nao/``).
MODELS_ENV = "WBC_KICK_MODELS"
#: The installed package folder ``wbc_kick/`` (this file is ``wbc_kick/model/files.py``).
_PACKAGE_DIR = Path(__file__).resolve().parents[1]


def models_dir() -> Path:
    """The ``models/`` directory.

    Order: ``$WBC_KICK_MODELS``; ``wbc_kick/_models`` (an installed wheel carries the models
    there as package data); the repository's ``models/`` beside the package (source checkout
    and editable install).
    """
    env = os.environ.get(MODELS_ENV)
    if env:  # an override that points nowhere is an error, never a silent fall-back
        override = Path(env)
        if not (override / "nao").is_dir():
            what = "does not exist" if not override.exists() else "holds no nao/ folder"
            raise ModelError(f"${MODELS_ENV}={env!r} {what}; point it at a folder holding nao/ "
                             f"(e.g. a copy of the repository's models/) or unset it")
        return override
    candidates = [_PACKAGE_DIR / "_models", _PACKAGE_DIR.parent / "models"]
    for path in candidates:
        if (path / "nao").is_dir():
            return path
    tried = ", ".join(str(p) for p in candidates)
    raise ModelError(f"no models directory with a nao/ folder found (tried: {tried}); set ${MODELS_ENV}")


def model_file(name: str, robot: str = "nao") -> Path:
    """Path of ``models/<robot>/<name>``; :class:`ModelError` if it does not exist."""
    path = models_dir() / robot / name
    if not path.is_file():
        raise ModelError(f"model file {path} does not exist; regenerate with `wbc-kick model generate`")
    return path


def file_hash(path: Path) -> str:
    """Short SHA-256 of a file's bytes (identifies the model a grid was made for)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def model_hash() -> str:
    """Hash of the kinematic model ``nao.urdf``."""
    return file_hash(model_file("nao.urdf"))
