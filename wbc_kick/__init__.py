"""wbc_kick: adaptive whole-body kick for the simulated NAO H25 (Mellmann & Xu).

One small optimisation problem per 10 ms control tick, Pinocchio kinematics, MuJoCo physics.

The public API is importable from here::

    from wbc_kick import KickSession, KickSetup, run_kick

Names are loaded on first use, so ``import wbc_kick`` stays cheap and importing one layer does
not pull in the others (the camera observer, for example, needs OpenCV).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from wbc_kick.errors import (
    ConfigError,
    FormulationUnavailableError,
    GridError,
    InvalidRequestError,
    ModelError,
    UnknownNameError,
    WbcKickError,
)

if TYPE_CHECKING:
    from wbc_kick.control.config import KickConfig, StabilizerConfig, TaskWeights
    from wbc_kick.control.controller import KickController
    from wbc_kick.control.formulation import Formulation, TickSolution
    from wbc_kick.control.qp import Constraint, LeastSquares, Objective, TickProblem, assemble
    from wbc_kick.model.kinematics import NaoKinematics
    from wbc_kick.perception.camera_observer import CameraObserver
    from wbc_kick.reach.grid import ReachableGrid
    from wbc_kick.reach.planner import plan_kick
    from wbc_kick.reach.request import KickRequest
    from wbc_kick.session.kick_session import KickSession, run_kick
    from wbc_kick.session.setup import KickSetup
    from wbc_kick.sim.world import Simulation

__version__ = "0.1.0"

#: Public name → the module that defines it.
_LAZY = {
    "KickSession": "wbc_kick.session.kick_session",
    "run_kick": "wbc_kick.session.kick_session",
    "KickSetup": "wbc_kick.session.setup",
    "KickConfig": "wbc_kick.control.config",
    "StabilizerConfig": "wbc_kick.control.config",
    "TaskWeights": "wbc_kick.control.config",
    "KickController": "wbc_kick.control.controller",
    "KickRequest": "wbc_kick.reach.request",
    "ReachableGrid": "wbc_kick.reach.grid",
    "plan_kick": "wbc_kick.reach.planner",
    "Simulation": "wbc_kick.sim.world",
    "NaoKinematics": "wbc_kick.model.kinematics",
    "Objective": "wbc_kick.control.qp",
    "LeastSquares": "wbc_kick.control.qp",
    "Constraint": "wbc_kick.control.qp",
    "TickProblem": "wbc_kick.control.qp",
    "assemble": "wbc_kick.control.qp",
    "Formulation": "wbc_kick.control.formulation",
    "TickSolution": "wbc_kick.control.formulation",
    "CameraObserver": "wbc_kick.perception.camera_observer",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'wbc_kick' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])


__all__ = [
    "CameraObserver",
    "ConfigError",
    "Constraint",
    "Formulation",
    "FormulationUnavailableError",
    "GridError",
    "InvalidRequestError",
    "KickConfig",
    "KickController",
    "KickRequest",
    "KickSession",
    "KickSetup",
    "LeastSquares",
    "ModelError",
    "NaoKinematics",
    "Objective",
    "ReachableGrid",
    "Simulation",
    "StabilizerConfig",
    "TaskWeights",
    "TickProblem",
    "TickSolution",
    "UnknownNameError",
    "WbcKickError",
    "__version__",
    "assemble",
    "plan_kick",
    "run_kick",
]
