"""Output files: their allowed suffixes and the check that one can be written, done before any
simulation (the CLI's parsers and :class:`~wbc_kick.session.kick_session.KickSession` use it)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from wbc_kick.errors import ConfigError

#: Suffixes of each kind of output file.
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
VIDEO_SUFFIXES = (".mp4", ".gif")
TRAJECTORY_SUFFIXES = (".npz", ".csv")


def check_output_path(path: Path, suffixes: Sequence[str], what: str = "output file") -> Path:
    """``path`` if a file with one of ``suffixes`` can be written there; otherwise a
    :class:`~wbc_kick.errors.ConfigError` naming the path and what is allowed (a directory, a parent
    that is a file, no write access)."""
    path = Path(path)
    allowed = ", ".join(suffixes)
    if path.is_dir():
        raise ConfigError(f"{what} {str(path)!r} is a directory; give a file name ending in {allowed}")
    if path.suffix.lower() not in suffixes:
        raise ConfigError(f"{what} {str(path)!r} has an unknown extension {path.suffix or '(none)'!r}; "
                          f"allowed: {allowed}")
    if path.exists() and not os.access(path, os.W_OK):
        raise ConfigError(f"{what} {str(path)!r} is not writable")
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ConfigError(f"{what} {str(path)!r} cannot be created: {str(parent)!r} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f"{what} {str(path)!r} cannot be created: no write access to {str(parent)!r}")
    return path
