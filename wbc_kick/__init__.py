"""wbc_kick: adaptive whole-body kick for the simulated NAO H25 (Mellmann & Xu).

One small optimisation problem per 10 ms control tick, Pinocchio kinematics, MuJoCo physics.
"""

from wbc_kick.errors import (
    ConfigError,
    FormulationUnavailableError,
    GridError,
    InvalidRequestError,
    ModelError,
    UnknownNameError,
    WbcKickError,
)

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "FormulationUnavailableError",
    "GridError",
    "InvalidRequestError",
    "ModelError",
    "UnknownNameError",
    "WbcKickError",
    "__version__",
]
