"""The benchmark's set-up: the fixed kicks, the configuration, the machine record and the formulations under test."""

from __future__ import annotations

import datetime
import importlib.metadata
import math
import os
import platform
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import formulations
from wbc_kick.control.formulation import Formulation, TickSolution
from wbc_kick.control.qp import TickProblem
from wbc_kick.errors import ConfigError, UnknownNameError, WbcKickError

#: Formulation that records the replayed ticks (and whose solution defines the active rows).
RECORDING_FORMULATION = "osqp"
#: A row counts as active at the recorded solution within this of a finite bound [rad or m].
ACTIVE_TOLERANCE = 1e-5
#: Replay window: ticks kept after the last execution tick of a kick.
WRAP_UP_TICKS = 10
#: Most ticks of one closed-loop kick (the session's own limit is 16 s of simulation).
MAX_KICK_TICKS = 1600
#: Grid resolutions of the argmax scaling [mm].
GRID_RESOLUTIONS_MM = (20.0, 10.0, 5.0)
#: IPOPT iteration caps of the casadi scaling.
CASADI_ITERATION_CAPS = (3, 5, 10, 20, 40)
#: Packages whose versions go into the report header (distribution names).
PACKAGES = ("numpy", "scipy", "pin", "mujoco", "osqp", "qpsolvers", "proxsuite", "daqp", "quadprog", "clarabel",
            "casadi", "placo", "matplotlib", "wbc-kick")


# ------------------------------------------------------------------ set-up


@dataclass(frozen=True)
class KickScenario:
    """One kick of a scenario set: ball x, y [m] in Σ_sup, direction [deg], kicking foot."""

    ball_xy: tuple[float, float]
    direction_deg: float
    foot: str = "left"

    def setup(self, formulation: str) -> Any:
        """The :class:`~wbc_kick.session.kick_session.KickSetup` of this kick with ``formulation``."""
        from wbc_kick.session.setup import KickSetup

        return KickSetup(ball_xy=self.ball_xy, direction_deg=self.direction_deg, foot=self.foot,
                         formulation=formulation)

    @property
    def label(self) -> str:
        return f"{self.foot} ({self.ball_xy[0]:.2f}, {self.ball_xy[1]:.2f}) {self.direction_deg:+.0f}°"


#: Named fixed sets of kicks over balls and directions (a run takes the first ``kicks``).
SCENARIO_SETS: dict[str, tuple[KickScenario, ...]] = {
    "standard": (
        KickScenario((0.16, 0.10), 0.0), KickScenario((0.16, 0.10), -30.0), KickScenario((0.15, 0.12), -15.0),
        KickScenario((0.16, 0.10), 20.0), KickScenario((0.18, 0.09), 10.0), KickScenario((0.14, 0.09), -40.0),
        KickScenario((0.16, -0.10), 0.0, "right"), KickScenario((0.16, -0.10), 20.0, "right"),
    ),
    "straight": (KickScenario((0.16, 0.10), 0.0), KickScenario((0.15, 0.11), 0.0), KickScenario((0.17, 0.09), 0.0),
                 KickScenario((0.16, -0.10), 0.0, "right")),
    "turned": (KickScenario((0.16, 0.10), -30.0), KickScenario((0.16, 0.10), 30.0), KickScenario((0.15, 0.12), -45.0),
               KickScenario((0.16, -0.10), 30.0, "right")),
}


@dataclass(frozen=True)
class BenchConfig:
    """What to benchmark.

    Attributes:
        formulations: registered names (empty: all of them).
        scenarios: a key of :data:`SCENARIO_SETS`.
        ticks: replayed ticks per recorded kick (≥ 1).
        kicks: kicks of the set used, for recording and for the closed loop (0: record one kick,
            run no closed loop).
        scaling: also measure the scalings (argmax vs resolution, casadi vs iteration cap).
        argmax_queries: timed argmax calls per resolution (≥ 1).
        progress: show a tqdm progress bar (stderr).
    """

    formulations: tuple[str, ...] = ()
    scenarios: str = "standard"
    ticks: int = 200
    kicks: int = 4
    scaling: bool = True
    argmax_queries: int = 300
    progress: bool = True

    def __post_init__(self) -> None:
        for name in self.formulations:
            if name not in formulations.REGISTRY:
                raise UnknownNameError("formulation", name, formulations.REGISTRY)
        if self.scenarios not in SCENARIO_SETS:
            raise UnknownNameError("scenario set", self.scenarios, SCENARIO_SETS)
        available = len(SCENARIO_SETS[self.scenarios])
        if not (isinstance(self.kicks, int) and 0 <= self.kicks <= available):
            raise ConfigError(f"kicks must be an integer in [0, {available}] for scenario set "
                              f"{self.scenarios!r}, got {self.kicks!r}")
        for name in ("ticks", "argmax_queries"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ConfigError(f"{name} must be an integer ≥ 1, got {value!r}")

    @property
    def names(self) -> tuple[str, ...]:
        return self.formulations or tuple(formulations.names())

    @property
    def kick_scenarios(self) -> tuple[KickScenario, ...]:
        return SCENARIO_SETS[self.scenarios][: max(self.kicks, 1)]


def machine_info() -> dict[str, Any]:
    """CPU model, cores, Python and package versions (the report header)."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions: dict[str, str | None] = {}
    for package in PACKAGES:
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            versions[package] = None
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"cpu": cpu, "cores": os.cpu_count(), "usable_cores": usable, "python": platform.python_version(),
            "platform": platform.platform(), "packages": versions,
            "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
            "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")}


def create_formulations(names: Iterable[str]) -> tuple[dict[str, Formulation], dict[str, str]]:
    """(name → instance of each available formulation, name → why each other one is unavailable)."""
    created: dict[str, Formulation] = {}
    unavailable: dict[str, str] = {}
    for name in names:
        try:
            created[name] = formulations.create(name)
        except WbcKickError as exc:  # FormulationUnavailableError names how to install it
            unavailable[name] = str(exc)
        except Exception as exc:  # a broken factory is reported like a missing one
            unavailable[name] = f"{type(exc).__name__}: {exc}"
    return created, unavailable


def _safe_solve(formulation: Formulation, problem: TickProblem) -> tuple[TickSolution, float]:
    """(solution, wall time [s]) of one solve; an exception becomes an "error" tick."""
    start = time.perf_counter()
    try:
        solution = formulation.solve(problem)
    except Exception as exc:  # the contract says never raise; the benchmark counts it instead
        solution = TickSolution(np.zeros(problem.n), "error", 0.0, 0.0, 0, math.inf, math.inf,
                                f"raised {type(exc).__name__}: {exc}")
    return solution, time.perf_counter() - start


def rotated(names: Sequence[str], k: int) -> list[str]:
    """``names`` rotated by k (interleaving without a fixed first/last formulation)."""
    if not names:
        return []
    k %= len(names)
    return [*names[k:], *names[:k]]
