"""The stabiliser experiment (paper Fig. 6 and 7): from two feet to one leg, with and without the
body-inclination control, under model mismatch; CoM tracking error and CoM inside/outside the
support polygon over time.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from wbc_kick.config import KickConfig, StabilizerConfig
from wbc_kick.session import KickSession, KickSetup
from wbc_kick.support import SupportPolygon, transform_footprint

FloatArray = NDArray[np.float64]
#: How long the robot stands on one leg after the preparation [s].
HOLD_TIME = 1.5


@dataclass(frozen=True)
class StanceTrace:
    """One run: times [s], the true CoM and its target (xy, start Σ_sup) [m], signed margin [m]."""

    stabilizer: bool
    times: FloatArray
    com: FloatArray
    target: FloatArray
    margin: FloatArray
    single_support: NDArray[np.bool_]
    fell: bool

    def summary(self) -> dict[str, Any]:
        single = self.single_support
        error = np.linalg.norm(self.com[single] - self.target[single], axis=1) if single.any() else np.zeros(1)
        margins = self.margin[single] if single.any() else np.zeros(1)
        return {"stabilizer": self.stabilizer, "fell": self.fell,
                "com_tracking_error_rms_m": round(float(np.sqrt(np.mean(error ** 2))), 5),
                "com_margin_min_m": round(float(margins.min()), 5),
                "time_outside_polygon_s": round(float(np.sum(margins < 0.0) * 0.01), 3)}


def stance_trace(stabilizer: bool, mismatch: str = "default", seed: int = 0) -> StanceTrace:
    """Two feet → one leg → hold, no ball (the toe target is the one-leg stance's)."""
    config = KickConfig(hold_retraction=True, stabilizer=StabilizerConfig(enabled=stabilizer))
    session = KickSession(KickSetup(ball_xy=(0.6, 0.0), config=config, mismatch=mismatch, seed=seed,
                                    vision="truth"))
    controller = session.controller
    controller.toe_target_override = controller.toe_stance.copy()
    end = controller.config.shift_time + controller.config.lift_time + controller.config.hold_time + HOLD_TIME
    times, com, target, margin, single = [], [], [], [], []
    while session.time < end and not session.fell and controller.active:
        session.step()
        footprint = transform_footprint(controller.support, *session.sim.sole_pose(controller.support))
        true_com = np.asarray(session.frame0.actInv(session.sim.com()))[:2]
        times.append(session.time)
        com.append(true_com)
        target.append(controller.records[-1].com_model[:2])
        margin.append(SupportPolygon.from_points(footprint).signed_distance(session.sim.com()[:2]))
        single.append(controller.single_support)
    return StanceTrace(stabilizer, np.asarray(times), np.asarray(com), np.asarray(target), np.asarray(margin),
                       np.asarray(single), session.fell)


def run_stabilizer_experiment(mismatch: str = "default", seeds: tuple[int, ...] = (0, 1, 2)) -> dict[str, Any]:
    """Stabiliser on and off over ``seeds``; summaries and the traces of the first seed."""
    runs = {"on": [stance_trace(True, mismatch, s) for s in seeds], "off": [stance_trace(False, mismatch, s)
                                                                            for s in seeds]}
    summary = {name: [t.summary() for t in traces] for name, traces in runs.items()}
    return {"mismatch": mismatch, "seeds": list(seeds), "runs": summary,
            "median_margin_m": {name: float(np.median([s["com_margin_min_m"] for s in rows]))
                                for name, rows in summary.items()},
            "falls": {name: sum(s["fell"] for s in rows) for name, rows in summary.items()},
            "_traces": {name: traces[0] for name, traces in runs.items()}}


def save_stabilizer_figure(report: dict[str, Any], path: Path) -> Path:
    """CoM error and margin over time, stabiliser on vs off (first seed)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 5), layout="constrained")
    error_ax, margin_ax = fig.subplots(2, 1, sharex=True)
    for name, trace in report["_traces"].items():
        error = np.linalg.norm(trace.com - trace.target, axis=1)
        error_ax.plot(trace.times, error, label=f"stabiliser {name}")
        margin_ax.plot(trace.times, np.where(trace.single_support, trace.margin, np.nan), label=f"stabiliser {name}")
    margin_ax.axhline(0.0, color="k", lw=0.6)
    error_ax.set_ylabel("CoM tracking error [m]")
    margin_ax.set_ylabel("CoM margin in the polygon [m]")
    margin_ax.set_xlabel("time [s]")
    error_ax.legend(fontsize=7)
    fig.suptitle(f"two feet → one leg, mismatch {report['mismatch']!r}", fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path


def public(report: dict[str, Any]) -> dict[str, Any]:
    """The report without the traces (JSON-ready)."""
    return {k: v for k, v in report.items() if not k.startswith("_")}


__all__ = ["StanceTrace", "public", "run_stabilizer_experiment", "save_stabilizer_figure",
           "stance_trace"]
