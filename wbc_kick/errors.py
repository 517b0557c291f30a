"""Exception hierarchy of wbc_kick.

Every error raised at the API or CLI edge derives from :class:`WbcKickError`, so a
script can catch one root. Messages name what is wrong and what is allowed.
"""

from __future__ import annotations

from collections.abc import Iterable


class WbcKickError(Exception):
    """Root of all wbc_kick errors."""


class ConfigError(WbcKickError, ValueError):
    """A configuration value is out of its allowed range."""


class InvalidRequestError(WbcKickError, ValueError):
    """A kick request is malformed (NaN/inf, zero direction, ball below ground...)."""


class ModelError(WbcKickError):
    """A robot or scene model file is missing, corrupt or inconsistent."""


class GridError(WbcKickError):
    """A reachable-space grid file is missing, corrupt or made for another model."""


class KickModelError(WbcKickError):
    """A kick model file is missing, corrupt or fitted for another model, foot or format version."""


class UnknownNameError(WbcKickError, KeyError):
    """A name (joint, frame, ball, formulation, ...) is not one of the valid choices."""

    def __init__(self, kind: str, name: str, valid: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.valid = sorted(valid)
        choices = ", ".join(self.valid) if self.valid else "(none registered)"
        super().__init__(f"unknown {kind} {name!r}; valid {kind}s: {choices}")

    def __str__(self) -> str:  # KeyError would otherwise repr() the message
        return str(self.args[0])


class FormulationUnavailableError(WbcKickError):
    """A registered formulation cannot be used because its dependency is missing."""


class SessionFinishedError(WbcKickError, RuntimeError):
    """A finished kick was asked to change (direction, ball, push): its result is final."""


class CompileError(WbcKickError):
    """A CasADi function could not be compiled to C or loaded (no C compiler, a compiler error)."""
