"""A per-tick solver registered from outside the package, then used for a kick.

    python examples/custom_formulation.py

A formulation is anything with ``name``, ``solve(problem) -> TickSolution`` (never raising) and
``reset()``, made by a factory ``create(**settings)``. This one wraps the default OSQP solver
and keeps statistics of the solve times; registering it is one entry in
``formulations.REGISTRY`` naming ``"module:factory"`` (here this script, ``__main__``).
"""

import statistics
import time
from typing import Any

import formulations
from wbc_kick import KickSetup, run_kick
from wbc_kick.control.formulation import TickProblem, TickSolution


class TimedOsqp:
    """OSQP, timed."""

    name = "timed-osqp"

    def __init__(self, **settings: Any) -> None:
        self.inner = formulations.create("osqp", **settings)
        self.solve_us: list[float] = []

    def solve(self, problem: TickProblem) -> TickSolution:
        start = time.perf_counter()
        solution = self.inner.solve(problem)
        self.solve_us.append((time.perf_counter() - start) * 1e6)
        return solution

    def reset(self) -> None:
        self.inner.reset()


INSTANCES: list[TimedOsqp] = []


def create(**settings: Any) -> TimedOsqp:
    formulation = TimedOsqp(**settings)
    INSTANCES.append(formulation)
    return formulation


formulations.REGISTRY["timed-osqp"] = f"{__name__}:create"

if __name__ == "__main__":
    result = run_kick(KickSetup(formulation="timed-osqp", vision="truth"))
    times = INSTANCES[-1].solve_us
    print(f"{result['formulation']}: {result['outcome']}, {len(times)} solves, median "
          f"{statistics.median(times):.0f} µs, slowest {max(times):.0f} µs")
