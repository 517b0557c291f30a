"""Foundation benchmark: physics real-time factor of standing and of the default kick (true ball
and camera), mj_step time (peer: the same scene with contacts disabled, same run), and Pinocchio
kinematics per tick.

Prints medians and p99 over repeated runs, plus ratios against peers measured in the same run
(these machines are noisy; compare ratios, not absolute times).

    python benchmarks/bench_foundation.py [--seconds 10] [--repeats 5] [--calls 20000] [--kicks 1]
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np
import pinocchio as pin

from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.sim.stand import HoldPose
from wbc_kick.sim.world import Simulation


def _percentiles(samples: list[float]) -> dict[str, float]:
    arr = np.asarray(samples)
    return {"p50": float(np.median(arr)), "p99": float(np.percentile(arr, 99)), "max": float(arr.max())}


def physics_rtf(seconds: float, repeats: int) -> dict[str, object]:
    """RTF of raw mj_step on the standing scene vs. the full harness (sensors, servo ramp)."""
    sim = Simulation()
    steps = round(seconds / sim.model.opt.timestep)
    raw, harness = [], []
    for _ in range(repeats):
        sim.reset()
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(sim.model, sim.data)
        raw.append(seconds / (time.perf_counter() - t0))
        sim.reset()
        hold = HoldPose(sim.target)
        reading = sim.read_sensors()
        t0 = time.perf_counter()
        for _ in range(round(seconds / sim.config.control_dt)):
            reading = sim.step(hold(reading))
        harness.append(seconds / (time.perf_counter() - t0))
    return {"physics_only_rtf_median": float(np.median(raw)), "harness_rtf_median": float(np.median(harness)),
            "fell": sim.fallen()}


def mj_step_timing(steps: int = 3000) -> dict[str, object]:
    """mj_step of the standing scene [µs] vs the same scene with contacts disabled (same run)."""
    sim = Simulation()
    sim.reset()
    hold = HoldPose(sim.target)
    reading = sim.read_sensors()
    for _ in range(100):
        reading = sim.step(hold(reading))
    result: dict[str, object] = {}
    for label in ("scene", "peer_no_contacts"):
        if label == "peer_no_contacts":
            sim.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        times = []
        for _ in range(steps):
            t0 = time.perf_counter_ns()
            mujoco.mj_step(sim.model, sim.data)
            times.append((time.perf_counter_ns() - t0) / 1e3)
        result[f"{label}_us"] = _percentiles(times)
    result["ratio_p50_vs_peer"] = result["scene_us"]["p50"] / result["peer_no_contacts_us"]["p50"]  # type: ignore[index]
    return result


def kick_rtf(kicks: int) -> dict[str, object]:
    """Real-time factor of the default kick with the true ball and with the camera (medians)."""
    from wbc_kick.session.kick_session import run_kick
    from wbc_kick.session.setup import KickSetup

    out: dict[str, object] = {}
    for vision in ("truth", "camera"):
        results = [run_kick(KickSetup(vision=vision)) for _ in range(kicks)]
        out[f"kick_{vision}_rtf_median"] = float(np.median([r["realtime_factor"] for r in results]))
        out[f"kick_{vision}_outcomes"] = [r["outcome"] for r in results]
    return out


def kinematics_timing(calls: int) -> dict[str, object]:
    """Time of FK + all frame Jacobians + CoM Jacobian (what one tick needs) vs. FK alone."""
    kin = NaoKinematics()
    rng = np.random.default_rng(0)
    qs = [kin.random_configuration(rng) for _ in range(256)]
    frames = [kin.frame_id(n) for n in ("l_sole", "r_sole", "l_toe", "r_toe")]
    full, fk_only = [], []
    for i in range(calls):
        q = qs[i % len(qs)]
        t0 = time.perf_counter_ns()
        kin.forward(q)
        for f in frames:
            pin.getFrameJacobian(kin.model, kin.data, f, pin.LOCAL_WORLD_ALIGNED)
        full.append((time.perf_counter_ns() - t0) / 1e3)
        t0 = time.perf_counter_ns()
        pin.forwardKinematics(kin.model, kin.data, q)
        fk_only.append((time.perf_counter_ns() - t0) / 1e3)
    f, k = _percentiles(full), _percentiles(fk_only)
    return {"tick_kinematics_us": f, "fk_only_us": k, "ratio_p50_vs_fk_only": f["p50"] / k["p50"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--kicks", type=int, default=1, help="default kicks per vision mode (0: none)")
    args = parser.parse_args()
    result = {"physics": physics_rtf(args.seconds, args.repeats), "mj_step": mj_step_timing(),
              "kick": kick_rtf(args.kicks) if args.kicks > 0 else {}, "kinematics": kinematics_timing(args.calls)}
    print(json.dumps(result, indent=2))
    ok = result["physics"]["physics_only_rtf_median"] >= 20.0  # type: ignore[operator]
    print(f"standing physics RTF goal >= 20x: {'met' if ok else 'MISSED'}")


if __name__ == "__main__":
    main()
