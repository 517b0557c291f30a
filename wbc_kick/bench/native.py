"""Peers measured in the benchmark's own run: placo used natively, and the controller's whole tick.

* ``placo-native``: placo 0.10.2 as a user would call it on ``models/nao/nao.urdf``, with its own
  tasks equivalent to ours: the support sole as a hard frame task (at the identity: Σ_sup), the
  kicking toe as a soft position task (the tick's toe target, clipped to the toe step), the hip
  pair as a hard gear task (our one HipYawPitch coordinate), placo's CoM polygon constraint (hard,
  the tick's polygon and margin), regularisation, joint and velocity limits. Tasks are built once
  per support foot; a tick sets the recorded configuration, ``robot.update_kinematics()``, the
  targets and ``solver.solve(True)`` — that is what is timed, on the same recorded ticks as the
  formulations (replay).
* ``whole-tick``: everything :meth:`KickController.tick` does (sensor reading → command: the phase
  logic, the plan, kinematics, the QP build, the solve, the servo command), timed per call on
  closed-loop kicks replayed from their recorded sensor readings and ball estimates. Each
  formulation's controller runs in a pass of its own, and placo-native runs in that pass, on the
  tick the controller has just built, so that each ratio compares times taken at the same moments
  under the same cache load (:func:`whole_tick`). The default formulation's tick also runs with
  Pinocchio's kinematics and the numpy build of its QP instead of the compiled ones (row
  ``osqp · uncompiled``, :func:`whole_tick_variant`), so the compiled code's share is measured in
  the same run.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

import formulations
from wbc_kick.arrays import FloatArray
from wbc_kick.bench.setup import MAX_KICK_TICKS, KickScenario
from wbc_kick.control.formulation import TickSolution, checked_solution
from wbc_kick.control.phase import stage_medians_us
from wbc_kick.control.qp import TickProblem
from wbc_kick.control.tick import TickContext, clipped_toe_target
from wbc_kick.model import nao_data as nd
from wbc_kick.model.stance import SOLE_FRAME, TOE_FRAME
from wbc_kick.stats import percentiles_us

#: Name of the native placo row.
PLACO_NATIVE = "placo-native"
#: What a whole-tick row name adds to run the tick with Pinocchio's kinematics and the numpy build.
KINEMATICS_VARIANT = " · uncompiled"


def whole_tick_variant(formulation: str) -> str:
    """The whole-tick row of ``formulation`` with Pinocchio's kinematics and the numpy QP build
    (``KickConfig.kinematics="pinocchio"``)."""
    return formulation + KINEMATICS_VARIANT


class _NativeTasks:
    """placo's robot, solver, tasks and constraints for one support foot."""

    def __init__(self, context: TickContext, dt: float) -> None:
        from formulations.placo_kinematics import placo_robot  # placo is imported only when this row runs

        tk = context.kinematics
        self.robot, solver = placo_robot(context, dt)
        solver.add_frame_task(SOLE_FRAME[tk.support], np.eye(4)).configure("support_sole", "hard", 1.0)
        gear = solver.add_gear_task()
        gear.set_gear(nd.COUPLED_JOINT, nd.COUPLING_MASTER, 1.0)
        gear.configure("hip_yaw_pitch", "hard", 1.0)
        self.toe = solver.add_position_task(TOE_FRAME[tk.kick], tk.toe.copy())
        self.toe.configure("toe", "soft", 1.0)
        solver.add_regularization_task(float(context.weights.regularisation))
        self.polygon = solver.add_com_polygon_constraint(self._clockwise(context), float(context.com_margin))
        self.polygon.configure("com_polygon", "hard", 1.0)
        self.solver = solver
        names = list(self.robot.model.names)
        self.q_index = np.array([self.robot.model.joints[names.index(n)].idx_q for n in nd.ACTUATED_JOINT_NAMES])

    @staticmethod
    def _clockwise(context: TickContext) -> list[FloatArray]:
        return [np.array(v, dtype=float) for v in context.polygon.vertices[::-1]]


class PlacoNative:
    """placo-native as a replay peer: ``solve`` times only placo's own calls (see the module doc)."""

    name = PLACO_NATIVE
    #: The replay takes this peer's tick time from the solution (placo's calls only).
    timed_inside = True

    def __init__(self, dt: float = 0.01) -> None:
        import placo  # noqa: F401  (unavailable → the row says so)

        self.dt = dt
        self._tasks: dict[str, _NativeTasks] = {}

    def reset(self) -> None:
        """Nothing to reset: the state is set from the recording every tick."""

    def solve(self, problem: TickProblem) -> TickSolution:
        context = problem.context
        if not isinstance(context, TickContext):
            return checked_solution(problem, None, "error", 0.0, 0.0, None, "placo-native needs a TickContext")
        tk = context.kinematics
        tasks = self._tasks.get(tk.support)
        if tasks is None:
            tasks = self._tasks[tk.support] = _NativeTasks(context, self.dt)
        target = clipped_toe_target(context)
        polygon = tasks._clockwise(context)
        try:
            t0 = time.perf_counter()
            tasks.robot.state.q = tk.q
            tasks.robot.update_kinematics()
            tasks.toe.target_world = target
            tasks.polygon.polygon = polygon
            tasks.solver.solve(True)
            elapsed = time.perf_counter() - t0
        except Exception as exc:  # an infeasible placo QP is a failed tick
            return checked_solution(problem, None, "error", 0.0, 0.0, None, str(exc) or type(exc).__name__)
        x = np.asarray(tasks.robot.state.q, dtype=float)[tasks.q_index] - tk.u
        return checked_solution(problem, x, "solved", 0.0, elapsed, None, "placo-native solve")


# ------------------------------------------------------------------ whole tick


@dataclass(frozen=True, eq=False)
class RecordedInputs:
    """One closed-loop kick's controller inputs (sensor reading, ball estimate per tick) and how to
    build a controller like the session's for any formulation."""

    scenario: str
    inputs: list[tuple[Any, Any]]
    make_controller: Callable[..., Any]


def record_inputs(scenario: KickScenario, formulation: str = "osqp") -> RecordedInputs:
    """Run ``scenario`` closed-loop with ``formulation``; keep every controller tick's inputs."""
    from wbc_kick.control.controller import KickController
    from wbc_kick.model.kinematics import NaoKinematics
    from wbc_kick.session.kick_session import KickSession

    session = KickSession(scenario.setup(formulation))
    controller = session.controller
    inputs: list[tuple[Any, Any]] = []
    tick = controller.tick

    def recording_tick(reading: Any, ball: Any) -> FloatArray:
        inputs.append((copy.deepcopy(reading), copy.deepcopy(ball)))
        return tick(reading, ball)

    controller.tick = recording_tick  # type: ignore[method-assign]
    for _ in range(MAX_KICK_TICKS):
        if session.finished or not controller.active:
            break
        session.step()

    def make_controller(name: str, kinematics: str | None = None) -> Any:
        config = controller.config if kinematics is None else replace(controller.config, kinematics=kinematics)
        return KickController(kin=NaoKinematics(), grids=session.grids, formulation=formulations.create(name),
                              config=config, ball_radius=controller.ball_radius, foot=controller.foot,
                              direction=np.array(controller.direction, dtype=float), dt=controller.dt)

    return RecordedInputs(scenario.label, inputs, make_controller)


class _LastProblem:
    """A formulation that keeps the last problem it was given (for the peer of :func:`whole_tick`)."""

    def __init__(self, formulation: Any) -> None:
        self.formulation = formulation
        self.name = formulation.name
        self.last: TickProblem | None = None

    def solve(self, problem: TickProblem) -> TickSolution:
        self.last = problem
        return self.formulation.solve(problem)  # type: ignore[no-any-return]

    def reset(self) -> None:
        self.formulation.reset()


Samples = dict[str, list[float]]


def whole_tick(names: Sequence[str], kicks: Sequence[RecordedInputs], advance: Callable[[int], object] = lambda n: None,
               peer: Any = None) -> tuple[Samples, Samples, dict[str, list[tuple[float, ...]]]]:
    """name (a formulation, or its :func:`whole_tick_variant`) → wall time [s] of every replayed
    ``KickController.tick`` call; name → the ``peer``'s time
    [s] (a :class:`PlacoNative`; empty without one) on the problem that formulation's controller built,
    timed right after each of its ticks; name → each tick's stage times [s] (``TickRecord.stage_times_s``,
    ``TICK_STAGES``).

    Each formulation runs in a pass of its own, alternating tick by tick with the peer only, as a
    user's loop would run one controller: with every formulation's controller interleaved in one
    loop, each evicts the others' data from the caches, which slowed placo-native 3× and the osqp
    tick 1.7× (session 17: 148 µs against 45 µs, 524 µs against 307 µs), and so made the ratio look
    twice as good as it is. Machine speed drifts within a run on a shared machine, so each ratio
    compares times taken at the same moments."""
    samples: dict[str, list[float]] = {name: [] for name in names}
    stages: dict[str, list[tuple[float, ...]]] = {name: [] for name in names}
    peer_samples: dict[str, list[float]] = {name: [] for name in names}
    for name in names:
        formulation = name.removesuffix(KINEMATICS_VARIANT)
        for kick in kicks:
            controller = kick.make_controller(formulation, "pinocchio" if formulation != name else None)
            capture = _LastProblem(controller.formulation) if peer is not None else None
            if capture is not None:
                controller.formulation = capture
            for reading, ball in kick.inputs:
                if not controller.active and controller.u is not None:
                    continue
                start = time.perf_counter()
                controller.tick(reading, ball)
                samples[name].append(time.perf_counter() - start)
                if capture is not None and capture.last is not None:
                    solution = peer.solve(capture.last)
                    if solution.ok:
                        peer_samples[name].append(solution.solve_time_s)
                    capture.last = None
            stages[name] += [r.stage_times_s for r in controller.records]
            advance(len(kick.inputs))
    return samples, peer_samples, stages


def whole_tick_rows(samples: dict[str, list[float]], peer_samples: dict[str, list[float]],
                    stages: dict[str, list[tuple[float, ...]]] | None = None) -> list[dict[str, Any]]:
    """Report rows: p50/p90/p99/max [µs], p99/p50, the p50 of placo-native timed in the formulation's
    own pass (``placo_native_us_p50``, :func:`whole_tick`) and the ratio of the two p50s, and the p50
    of each stage of the tick [µs] (``stages_us_p50``, None without stage times); then placo-native's
    own row (its solve + update_kinematics, every pass together) if it ran."""
    pooled = [t for times in peer_samples.values() for t in times]
    rows = []
    for name, times in [*samples.items(), *([(PLACO_NATIVE, pooled)] if pooled else [])]:
        p = percentiles_us(times)
        p50, p99 = p["p50"], p["p99"]
        own_peer = pooled if name == PLACO_NATIVE else peer_samples.get(name, [])
        peer_p50 = percentiles_us(list(own_peer))["p50"] if len(own_peer) else None
        rows.append({"formulation": name, "ticks": len(times), **{f"tick_us_{k}": v for k, v in p.items()},
                     "p99_over_p50": p99 / p50 if p50 and p99 is not None else None,
                     "placo_native_us_p50": peer_p50,
                     "ratio_to_placo_native": p50 / peer_p50 if p50 is not None and peer_p50 else None,
                     "stages_us_p50": stage_medians_us(stages.get(name, []) if stages else [])})
    return rows
