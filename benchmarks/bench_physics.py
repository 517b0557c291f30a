"""Physics benchmark: ``mj_step`` of the NAO scene while standing and during the default kick.

Runs the stand demo (HoldPose, 10 s) and the default kick with the true ball in the closed loop,
times every ``mj_step`` there (median, p99), and splits it with MuJoCo's own timers into
collision (broad/narrow phase), constraint making, the constraint solver and the rest; it also
counts contacts, constraint rows and solver iterations. The physics states met on the way are
recorded and ``mj_step`` is timed on exactly those states again, alone and interleaved (best of
``--repeats`` per state, so the other processes of a shared machine count least): ``before``, the
scene with the sensor stage on every step, against ``after``, what the harness steps (sensors on
the tick's last substep only), and
any ``--variant`` (settings that change the physics: timing only, their trajectories are not the
committed ones; see the module's VARIANTS). Every variant replayed adds a model and a data to
cycle through, so with many of them the steps run cache-cold: compare ratios (×), not µs, there.

``--record PATH`` writes the qpos/qvel/sensordata after every physics step of both runs (.npz);
``--compare A B`` prints the largest difference between two such recordings (0 means the physics
is bit-identical).

    python benchmarks/bench_physics.py [--seconds 10] [--repeats 5] [--variant NAME ...] [--json PATH]
    python benchmarks/bench_physics.py --record /tmp/before.npz
    python benchmarks/bench_physics.py --compare /tmp/before.npz /tmp/after.npz
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import json
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from wbc_kick.sim.stand import HoldPose
from wbc_kick.sim.world import Simulation

T = mujoco.mjtTimer
#: Split of one step: label → the MuJoCo timers summed into it (the rest is "other").
SPLIT = {
    "collision_broad": (T.mjTIMER_COL_BROAD,),
    "collision_narrow": (T.mjTIMER_COL_NARROW,),
    "make_constraint": (T.mjTIMER_POS_MAKE, T.mjTIMER_POS_PROJECT),
    "solver": (T.mjTIMER_CONSTRAINT,),
    "kinematics_inertia": (T.mjTIMER_POS_KINEMATICS, T.mjTIMER_POS_INERTIA),
    "velocity_actuation": (T.mjTIMER_VELOCITY, T.mjTIMER_ACTUATION),
    "integrator": (T.mjTIMER_ADVANCE,),
}


def _stats(samples: Any) -> dict[str, float]:
    arr = np.asarray(samples, dtype=float)
    return {"p50": round(float(np.median(arr)), 2), "p99": round(float(np.percentile(arr, 99)), 2),
            "mean": round(float(arr.mean()), 2)}


class StepProbe:
    """Wraps ``mujoco.mj_step``: wall time and timer split of every call, the state before it and
    what came out (qpos, qvel, sensordata)."""

    def __init__(self) -> None:
        self.original = mujoco.mj_step
        self.rows: dict[str, list[Any]] = {k: [] for k in ("wall_us", *SPLIT, "step_us", "ncon", "nefc", "niter")}
        self.states: list[np.ndarray] = []
        self.out: dict[str, list[np.ndarray]] = {"qpos": [], "qvel": [], "sensordata": [], "sensordata_step": []}
        self._spec = mujoco.mjtState.mjSTATE_INTEGRATION

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        state = np.empty(mujoco.mj_stateSize(model, self._spec))
        mujoco.mj_getState(model, data, state, self._spec)
        self.states.append(state)
        before = np.array([data.timer[i].duration for i in range(len(data.timer))])
        t0 = time.perf_counter_ns()
        self.original(model, data)
        wall = (time.perf_counter_ns() - t0) / 1e3
        after = np.array([data.timer[i].duration for i in range(len(data.timer))])
        spent = (after - before) * 1e6
        self.rows["wall_us"].append(wall)
        self.rows["step_us"].append(spent[T.mjTIMER_STEP])
        for label, timers in SPLIT.items():
            self.rows[label].append(sum(spent[t] for t in timers))
        self.rows["ncon"].append(data.ncon)
        self.rows["nefc"].append(data.nefc)
        self.rows["niter"].append(int(data.solver_niter[0]))
        self.out["qpos"].append(data.qpos.copy())
        self.out["qvel"].append(data.qvel.copy())
        if not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_SENSOR:  # the steps whose sensors are read
            self.out["sensordata"].append(data.sensordata.copy())
            self.out["sensordata_step"].append(np.array(len(self.rows["wall_us"]) - 1))

    def summary(self) -> dict[str, Any]:
        rows = {k: np.asarray(v, dtype=float) for k, v in self.rows.items()}
        known = sum(rows[k] for k in SPLIT)
        split = {k: _stats(rows[k]) for k in SPLIT}
        split["other"] = _stats(rows["step_us"] - known)
        return {"steps": len(rows["wall_us"]), "mj_step_us": _stats(rows["wall_us"]),
                "timer_step_us": _stats(rows["step_us"]), "split_us": split,
                "ncon": _stats(rows["ncon"]), "nefc": _stats(rows["nefc"]), "solver_iterations": _stats(rows["niter"])}


@contextlib.contextmanager
def probing() -> Iterator[StepProbe]:
    """``mujoco.mj_step`` replaced by a :class:`StepProbe` while inside."""
    probe = StepProbe()
    mujoco.mj_step = probe
    try:
        yield probe
    finally:
        mujoco.mj_step = probe.original


def run_stand(seconds: float) -> tuple[StepProbe, dict[str, Any], Simulation]:
    from wbc_kick.sim.loop import ClosedLoop

    with probing() as probe:
        sim = Simulation()
        loop = ClosedLoop(sim, HoldPose(sim.target))
        stats = loop.run(seconds)
    return probe, {"fell": stats.fell, "realtime_factor": round(stats.realtime_factor, 2),
                   "warnings": stats.warnings}, sim


def run_truth_kick() -> tuple[StepProbe, dict[str, Any], Simulation]:
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    with probing() as probe:
        session = KickSession(KickSetup(vision="truth"))
        result = session.run()
    keep = ("outcome", "fell", "ball_speed_mps", "direction_error_deg", "direction_actual_deg", "realtime_factor",
            "physics_warnings")
    return probe, {k: result.get(k) for k in keep}, session.sim


# --------------------------------------------------------------------------- variants (timing only)


def _flag(field: str, bit: int) -> Callable[[mujoco.MjModel], None]:
    return lambda m: setattr(m.opt, field, getattr(m.opt, field) | int(bit))


def _option(name: str, value: Any) -> Callable[[mujoco.MjModel], None]:
    return lambda m: setattr(m.opt, name, value)


D, E = mujoco.mjtDisableBit, mujoco.mjtEnableBit
#: Option variants, applied to a copy of the scene as loaded ("before"); timing only.
VARIANTS: dict[str, Callable[[mujoco.MjModel], None]] = {
    "no_contacts": _flag("disableflags", D.mjDSBL_CONTACT),  # diagnostic: what contacts cost
    "no_sensors": _flag("disableflags", D.mjDSBL_SENSOR),  # diagnostic: what the sensor stage costs
    "no_frictionloss": _flag("disableflags", D.mjDSBL_FRICTIONLOSS),  # diagnostic: the 25 joint-friction rows
    "no_island": _flag("disableflags", D.mjDSBL_ISLAND),
    "no_midphase": _flag("disableflags", D.mjDSBL_MIDPHASE),
    "sleep": _flag("enableflags", E.mjENBL_SLEEP),
    "iterations_3": _option("iterations", 3),
    "tolerance_1e-6": _option("tolerance", 1e-6),
    "ls_iterations_10": _option("ls_iterations", 10),
    "cg_solver": _option("solver", mujoco.mjtSolver.mjSOL_CG),
    "pgs_solver": _option("solver", mujoco.mjtSolver.mjSOL_PGS),
    "elliptic_cone": _option("cone", mujoco.mjtCone.mjCONE_ELLIPTIC),
    "pyramidal_cone": _option("cone", mujoco.mjtCone.mjCONE_PYRAMIDAL),  # the scenes' cone before session 16
    "sparse_jacobian": _option("jacobian", mujoco.mjtJacobian.mjJAC_SPARSE),
}


def _spec_variant(edit: Callable[[mujoco.MjSpec], None]) -> Callable[[mujoco.MjModel], mujoco.MjModel]:
    def build(model: mujoco.MjModel) -> mujoco.MjModel:
        from wbc_kick.model.files import model_file

        spec = mujoco.MjSpec.from_file(str(model_file("scene.xml")))
        edit(spec)
        new = spec.compile()
        new.opt.timestep = model.opt.timestep
        return new
    return build


def _no_self_collision(spec: mujoco.MjSpec) -> None:
    for g in spec.geoms:
        if g.contype and g.name not in ("floor", "ball", "obstacle"):
            g.contype = 2


def _sole_condim3(spec: mujoco.MjSpec) -> None:
    for g in spec.geoms:
        if "_sole" in g.name:
            g.condim = 3


def _box_soles(spec: mujoco.MjSpec) -> None:
    """Each sole one box over the heel box and the round toe (no cylinder)."""
    for g in list(spec.geoms):
        if g.name.endswith("_sole1"):
            spec.delete(g)
    for g in spec.geoms:
        if g.name.endswith("_sole0"):
            front = g.pos[0] + g.size[0] + 0.0444
            back = g.pos[0] - g.size[0]
            g.size = [0.5 * (front - back), g.size[1], g.size[2]]
            g.pos = [0.5 * (front + back), g.pos[1], g.pos[2]]
    for p in list(spec.pairs):
        if p.geomname2.endswith("_sole1"):
            spec.delete(p)


#: Variants built from the scene's MjSpec (the model is recompiled).
SPEC_VARIANTS: dict[str, Callable[[mujoco.MjModel], mujoco.MjModel]] = {
    "no_self_collision": _spec_variant(_no_self_collision),
    "sole_condim3": _spec_variant(_sole_condim3),
    "box_soles": _spec_variant(_box_soles),
}


def _variant_model(sim: Simulation, variant: str) -> mujoco.MjModel:
    if variant in SPEC_VARIANTS:
        return SPEC_VARIANTS[variant](sim.model)
    model = copy.deepcopy(sim.model)  # "before" and "after": the scene as loaded
    if variant not in ("before", "after"):
        VARIANTS[variant](model)
    return model


def replay(sim: Simulation, states: list[np.ndarray], variants: list[str], repeats: int = 5) -> dict[str, Any]:
    """Time ``mj_step`` from each recorded state for each variant, interleaved (state by state,
    round-robin over the variants, best of ``repeats`` per state: the machine is shared, so the
    minimum of a few tries is the cost, and interleaving exposes every variant to the same load).

    ``before``: the scene as loaded, sensors every step; ``after``: sensors on the last of the
    tick's substeps only, as the harness steps (the states come in ticks of 5 steps)."""
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    substeps = sim.config.substeps
    runs = [(v, _variant_model(sim, v)) for v in variants]
    datas = [mujoco.MjData(m) for _, m in runs]
    best = np.full((len(runs), len(states)), np.inf)
    parts = np.zeros((len(runs), len(states), len(datas[0].timer)))
    for i, state in enumerate(states):
        for _ in range(repeats):
            for k, ((v, m), d) in enumerate(zip(runs, datas, strict=True)):
                mujoco.mj_setState(m, d, state, spec)
                if v == "after":
                    bit = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
                    last = i % substeps == substeps - 1
                    m.opt.disableflags = (m.opt.disableflags & ~bit) if last else (m.opt.disableflags | bit)
                before = np.array([d.timer[j].duration for j in range(len(d.timer))])
                t0 = time.perf_counter_ns()
                mujoco.mj_step(m, d)
                dt = (time.perf_counter_ns() - t0) / 1e3
                if dt < best[k, i]:
                    best[k, i] = dt
                    parts[k, i] = (np.array([d.timer[j].duration for j in range(len(d.timer))]) - before) * 1e6
    out: dict[str, Any] = {}
    for k, (v, _) in enumerate(runs):
        split = {label: _stats(sum(parts[k, :, t] for t in timers)) for label, timers in SPLIT.items()}
        known = sum(sum(parts[k, :, t] for t in timers) for timers in SPLIT.values())
        split["other"] = _stats(parts[k, :, T.mjTIMER_STEP] - known)
        ratio = float(np.median(best[k]) / np.median(best[0]))
        out[v] = {"mj_step_us": _stats(best[k]), "vs_before_p50": round(ratio, 3), "split_us": split}
    return out


# --------------------------------------------------------------------------- main


def _model_facts(m: mujoco.MjModel) -> dict[str, int]:
    colliding = int(np.sum((m.geom_contype | m.geom_conaffinity) > 0))
    return {"ngeom": m.ngeom, "colliding_geoms": colliding, "nmesh": m.nmesh, "npair": m.npair,
            "nexclude": m.nexclude, "nv": m.nv}


def compare(a: Path, b: Path) -> int:
    """Print the largest |Δ| per array of two ``--record`` files; 0 when they are bit-identical."""
    za, zb = dict(np.load(a)), dict(np.load(b))
    for run in ("stand", "kick_truth"):  # sensors: compare the steps whose sensors both files hold
        ka, kb = za.pop(f"{run}_sensordata_step", None), zb.pop(f"{run}_sensordata_step", None)
        if ka is not None and kb is not None:
            common = np.intersect1d(ka, kb)
            print(f"{run}_sensordata: {common.size} steps with sensors in both")
            za[f"{run}_sensordata"] = za[f"{run}_sensordata"][np.searchsorted(ka, common)]
            zb[f"{run}_sensordata"] = zb[f"{run}_sensordata"][np.searchsorted(kb, common)]
    worst = 0.0
    for key in sorted(set(za) | set(zb)):
        if key not in za or key not in zb or za[key].shape != zb[key].shape:
            print(f"{key}: differs in shape or presence")
            worst = np.inf
            continue
        diff = float(np.max(np.abs(za[key] - zb[key]))) if za[key].size else 0.0
        same = np.array_equal(za[key], zb[key])
        print(f"{key}: max |Δ| = {diff:.3e}{'  (bit-identical)' if same else ''}")
        worst = max(worst, diff)
    print(f"largest |Δ| = {worst:.3e}")
    return 0 if worst == 0.0 else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="stand duration [s] (default 10)")
    parser.add_argument("--repeats", type=int, default=5,
                        help="replay: tries per recorded state and variant, the best counts (0: no replay)")
    parser.add_argument("--variant", action="append", choices=sorted({**VARIANTS, **SPEC_VARIANTS}), default=[],
                        help="replay also this variant of the scene (timing only; repeatable)")
    parser.add_argument("--record", type=Path, help="write qpos/qvel/sensordata after every step (.npz)")
    parser.add_argument("--compare", type=Path, nargs=2, metavar=("A", "B"), help="compare two --record files")
    parser.add_argument("--json", type=Path, help="write the results as JSON to this path")
    args = parser.parse_args()
    if args.compare:
        return compare(*args.compare)

    out: dict[str, Any] = {"mujoco": mujoco.__version__}
    arrays: dict[str, np.ndarray] = {}
    for name, run in (("stand", lambda: run_stand(args.seconds)), ("kick_truth", run_truth_kick)):
        probe, info, sim = run()
        out[name] = {**info, **probe.summary()}
        out.setdefault("model", _model_facts(sim.model))
        for key, values in probe.out.items():
            arrays[f"{name}_{key}"] = np.asarray(values)
        if args.repeats > 0:
            out[name]["replay"] = replay(sim, probe.states, ["before", "after", *args.variant], args.repeats)
        s = out[name]
        print(f"{name}: {s['steps']} steps, mj_step p50 {s['mj_step_us']['p50']} µs p99 {s['mj_step_us']['p99']} µs; "
              + ", ".join(f"{k} {v['p50']}" for k, v in s["split_us"].items())
              + f"; ncon p50 {s['ncon']['p50']}, nefc p50 {s['nefc']['p50']}, iterations p50 "
              f"{s['solver_iterations']['p50']}; rtf {info.get('realtime_factor')}")
        for v, r in s.get("replay", {}).items():
            print(f"    replay {v:>17}: p50 {r['mj_step_us']['p50']:7.2f} µs  p99 {r['mj_step_us']['p99']:7.2f} µs "
                  f"(×{r['vs_before_p50']:.2f})  "
                  + ", ".join(f"{k} {x['p50']}" for k, x in r["split_us"].items()))
    if args.record:
        np.savez_compressed(args.record, **arrays)
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
