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

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig, StabilizerConfig
from wbc_kick.control.sources import HeldToeTarget
from wbc_kick.errors import ConfigError
from wbc_kick.model.support import SupportPolygon, transform_footprint
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup
from wbc_kick.sim.mismatch import MismatchConfig, mismatch_preset

#: How long the robot stands on one leg after the preparation [s].
HOLD_TIME = 1.5
#: The settled figures are taken over the hold's last this many seconds [s].
SETTLED_TIME = 1.0
#: Unmodelled torso payloads of the experiment [kg] and where they sit (torso frame, left) [m]:
#: 0.5 kg moves the whole robot's CoM ≈ 6 mm sideways, which only a measured CoM can see.
DEFAULT_PAYLOADS = (0.0, 0.25, 0.5, 1.0)
PAYLOAD_OFFSET = (0.0, 0.07, 0.0)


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
        # The hold's last second: where each run settles once the transient of the lift is over.
        settled = single & (self.times >= self.times[-1] - SETTLED_TIME)
        hold_error = np.linalg.norm(self.com[settled] - self.target[settled], axis=1) if settled.any() else error
        hold_margin = self.margin[settled] if settled.any() else margins
        return {"stabilizer": self.stabilizer, "fell": self.fell,
                "com_tracking_error_rms_m": round(float(np.sqrt(np.mean(error ** 2))), 5),
                "com_tracking_error_settled_m": round(float(np.median(hold_error)), 5),
                "com_margin_min_m": round(float(margins.min()), 5),
                "com_margin_settled_m": round(float(np.median(hold_margin)), 5),
                "time_outside_polygon_s": round(float(np.sum(margins < 0.0) * 0.01), 3)}


def stance_trace(stabilizer: bool, mismatch: str | MismatchConfig = "default", seed: int = 0) -> StanceTrace:
    """Two feet → one leg → hold, no ball (the toe target is the one-leg stance's)."""
    config = KickConfig(hold_retraction=True, stabilizer=StabilizerConfig(enabled=stabilizer))
    session = KickSession(KickSetup(ball_xy=(0.6, 0.0), config=config, mismatch=mismatch, seed=seed,
                                    vision="truth"), toe_source=HeldToeTarget())
    controller = session.controller
    end = controller.config.shift_time + controller.config.lift_time + controller.config.hold_time + HOLD_TIME
    times, com, target, margin, single = [], [], [], [], []
    while session.time < end and not session.fell and controller.active:
        session.step()
        footprint = transform_footprint(controller.support, *session.sim.sole_pose(controller.support))
        true_com = np.asarray(session.frame0.actInv(session.sim.com()))[:2]
        times.append(session.time)
        com.append(true_com)
        target.append(controller.com_support)  # the CoM reference, before the stabiliser's correction
        margin.append(SupportPolygon.from_points(footprint).signed_distance(session.sim.com()[:2]))
        single.append(controller.single_support)
    return StanceTrace(stabilizer, np.asarray(times), np.asarray(com), np.asarray(target), np.asarray(margin),
                       np.asarray(single), session.fell)


def _medians(rows: list[dict[str, Any]], key: str) -> float:
    return float(np.median([r[key] for r in rows]))


def run_stabilizer_experiment(mismatch: str = "default", seeds: tuple[int, ...] = (0, 1, 2),
                              payloads: tuple[float, ...] = DEFAULT_PAYLOADS) -> dict[str, Any]:
    """Stabiliser on and off over ``seeds`` and over an unmodelled torso payload [kg] (on top of
    the ``mismatch`` preset, at :data:`PAYLOAD_OFFSET`); summaries and the traces of the first
    seed at the heaviest payload."""
    if not seeds or not payloads:
        raise ConfigError("the stabiliser experiment needs at least one seed and one payload")
    levels, traces = [], {}
    for payload in payloads:
        config = mismatch_preset(mismatch, payload=payload, payload_offset=PAYLOAD_OFFSET)
        runs = {name: [stance_trace(name == "on", config, s) for s in seeds] for name in ("on", "off")}
        summary = {name: [t.summary() for t in runs[name]] for name in runs}
        levels.append({"payload_kg": payload, "runs": summary,
                       **{f"median_{key}": {name: _medians(rows, key) for name, rows in summary.items()}
                          for key in ("com_margin_min_m", "com_margin_settled_m", "com_tracking_error_settled_m")},
                       "falls": {name: sum(r["fell"] for r in rows) for name, rows in summary.items()}})
        traces = {name: runs[name][0] for name in runs}
    return {"mismatch": mismatch, "seeds": list(seeds), "payload_offset_m": list(PAYLOAD_OFFSET),
            "levels": levels, "_traces": traces}


def save_stabilizer_figure(report: dict[str, Any], path: Path) -> Path:
    """CoM error and margin over time, stabiliser on vs off (first seed, heaviest payload), and
    the settled margin against the payload."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 5), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(2, 1))
    error_ax = fig.add_subplot(grid[0, 0])
    margin_ax = fig.add_subplot(grid[1, 0], sharex=error_ax)
    payload_ax = fig.add_subplot(grid[:, 1])
    for name, trace in report["_traces"].items():
        error = np.linalg.norm(trace.com - trace.target, axis=1)
        error_ax.plot(trace.times, np.where(trace.single_support, error, np.nan), label=f"stabiliser {name}")
        margin_ax.plot(trace.times, np.where(trace.single_support, trace.margin, np.nan), label=f"stabiliser {name}")
    margin_ax.axhline(0.0, color="k", lw=0.6)
    error_ax.set_ylabel("CoM error to its reference [m]")
    margin_ax.set_ylabel("CoM margin in the polygon [m]")
    margin_ax.set_xlabel("time [s]")
    error_ax.legend(fontsize=7)
    payloads = [level["payload_kg"] for level in report["levels"]]
    for name in ("on", "off"):
        settled = [level["median_com_margin_settled_m"][name] for level in report["levels"]]
        worst = [level["median_com_margin_min_m"][name] for level in report["levels"]]
        line = payload_ax.plot(payloads, settled, "o-", label=f"{name}: settled")[0]
        payload_ax.plot(payloads, worst, "x--", color=line.get_color(), label=f"{name}: smallest")
    payload_ax.set_xlabel("unmodelled torso payload [kg]")
    payload_ax.set_ylabel("CoM margin, median over seeds [m]")
    payload_ax.legend(fontsize=7)
    fig.suptitle(f"two feet → one leg, mismatch {report['mismatch']!r} + payload "
                 f"(traces: {payloads[-1]} kg, seed {report['seeds'][0]})", fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path


def public(report: dict[str, Any]) -> dict[str, Any]:
    """The report without the traces (JSON-ready)."""
    return {k: v for k, v in report.items() if not k.startswith("_")}


__all__ = ["StanceTrace", "public", "run_stabilizer_experiment", "save_stabilizer_figure",
           "stance_trace"]
