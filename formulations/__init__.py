"""Interchangeable per-tick solvers of the kick, one module per formulation.

The registry maps a name to ``"module:attribute"``; modules are imported only when used, so a
formulation whose dependency is missing does not stop the others. Adding a formulation is one
new module in this package plus one line in :data:`REGISTRY`.
"""

from __future__ import annotations

import importlib
from typing import Any

from wbc_kick.errors import FormulationUnavailableError, UnknownNameError

#: name → "module:attribute" of a formulation factory ``create(**settings) -> Formulation``.
REGISTRY: dict[str, str] = {
    "osqp": "formulations.osqp_qp:create",
    "osqp-admm": "formulations.osqp_qp:create_admm",
    "grid": "formulations.grid_dls:create",
    "qpsolvers-proxqp": "formulations.qpsolvers_qp:create_proxqp",
    "qpsolvers-daqp": "formulations.qpsolvers_qp:create_daqp",
    "qpsolvers-quadprog": "formulations.qpsolvers_qp:create_quadprog",
    "qpsolvers-clarabel": "formulations.qpsolvers_qp:create_clarabel",
    "daqp": "formulations.daqp_direct:create",
    "casadi": "formulations.casadi_nlp:create",
    "placo": "formulations.placo_kinematics:create",
}
DEFAULT = "osqp"


def names() -> list[str]:
    """Registered formulation names, sorted."""
    return sorted(REGISTRY)


def create(name: str, **settings: Any) -> Any:
    """A new formulation instance registered as ``name``."""
    return get(name)(**settings)


def get(name: str) -> Any:
    """The factory registered as ``name``.

    Raises:
        UnknownNameError: ``name`` is not registered (the message lists the valid names).
        FormulationUnavailableError: its module or a dependency cannot be imported.
    """
    try:
        target = REGISTRY[name]
    except KeyError:
        raise UnknownNameError("formulation", name, REGISTRY) from None
    module_name, _, attribute = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise FormulationUnavailableError(
            f"formulation {name!r} is unavailable: {exc}; install its dependency (pip install -e '.[test]')") from exc
    return getattr(module, attribute)
