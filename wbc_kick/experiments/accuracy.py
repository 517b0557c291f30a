"""Direction accuracy over many kicks (paper VI.C, Fig. 10): lateral deviation over the first
2 m, direction error, ball distance and speed, with the camera, sensor noise and model mismatch.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.control.config import KickConfig
from wbc_kick.experiments.sweep import Row, random_reachable_setups, result_row, run_sweep
from wbc_kick.geometry import direction_vector
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.metrics import ACCURACY_HORIZON
from wbc_kick.session.setup import KickSetup
from wbc_kick.sim.world import NoiseConfig

#: The paper's figure: the lateral error stays below 5 cm during the first 2 m.
PAPER_LATERAL_DEVIATION_M = 0.05
TRACE_POINTS = 120


def accuracy_setups(kicks: int, seed: int = 0, base: KickSetup | None = None) -> list[KickSetup]:
    """``kicks`` seeded set-ups across the reachable region: balls in front of both feet (stand
    frame, x 0.14–0.22 m, y −0.10–0.10 m) and directions in [−45°, 45°] drawn uniformly and kept
    when the reference planner reaches them; foot chosen automatically, camera, noise, mismatch."""
    base = base or KickSetup(foot="auto", vision="camera", noise=NoiseConfig.realistic(), mismatch="default",
                             config=KickConfig())
    return random_reachable_setups(kicks, seed, base)[0]


def accuracy_row(setup: KickSetup) -> Row:
    """One kick's row with its ball trace (Σ_sup at the start, subsampled)."""
    session = KickSession(setup)
    result = session.run()
    trace = np.asarray(session.trace_ball)[:, :2] if session.trace_ball else np.zeros((0, 2))
    step = max(1, len(trace) // TRACE_POINTS)
    return {**result_row(setup, result), "ball_trace_m": np.round(trace[::step], 4).tolist()}


def summarise_accuracy(rows: list[Row]) -> dict[str, Any]:
    """The summary of an accuracy run (medians and p90 over the kicked kicks)."""
    kicked = [r for r in rows if r["outcome"] == "kicked"]
    lateral = np.array([r["lateral_deviation_max_m"] for r in kicked if r["lateral_deviation_max_m"] is not None])
    errors = np.array([abs(r["direction_error_deg"]) for r in kicked if r["direction_error_deg"] is not None])
    distances = np.array([r["ball_distance_m"] for r in kicked if r["ball_distance_m"] is not None])
    rolled = [_truthy(r.get("rolled_2m")) for r in kicked]

    def stat(values: np.ndarray, q: float) -> float | None:
        return None if not values.size else round(float(np.percentile(values, q)), 4)

    return {"kicks": len(rows), "kicked": len(kicked), "missed": sum(r["outcome"] == "missed" for r in rows),
            "aborted": sum(r["outcome"] == "aborted" for r in rows), "fell": sum(bool(r["fell"]) for r in rows),
            "lateral_deviation_m_median": stat(lateral, 50), "lateral_deviation_m_p90": stat(lateral, 90),
            "direction_error_deg_median": stat(errors, 50), "direction_error_deg_p90": stat(errors, 90),
            "ball_distance_m_median": stat(distances, 50),
            "rolled_2m_fraction": round(sum(rolled) / len(rolled), 4) if rolled else None,
            "paper_lateral_deviation_m": PAPER_LATERAL_DEVIATION_M, "horizon_m": ACCURACY_HORIZON,
            "meets_paper": bool(lateral.size and np.median(lateral) <= PAPER_LATERAL_DEVIATION_M)}


def _truthy(value: Any) -> bool:
    """A row's boolean, from a result (bool) or a resumed CSV ("True"/"False")."""
    return value is True or str(value).lower() == "true"


def run_accuracy(kicks: int = 50, jobs: int = 1, seed: int = 0, csv_path: Path | None = None,
                 backend: str = "loky", scheduler: str | None = None, base: KickSetup | None = None,
                 progress: bool = True, resume: bool = False) -> dict[str, Any]:
    """Run the accuracy experiment; ``{"summary": ..., "kicks": [rows]}`` (``csv_path``/``resume``:
    :func:`~wbc_kick.experiments.sweep.run_sweep`)."""
    rows = run_sweep(accuracy_setups(kicks, seed, base), jobs=jobs, progress=progress, csv_path=csv_path,
                     resume=resume,
                     backend=backend, scheduler=scheduler, row=accuracy_row)
    return {"summary": summarise_accuracy(rows), "kicks": rows}


def save_accuracy_figure(report: dict[str, Any], path: Path) -> Path:
    """Fig. 10 style: one kick's ball trace and its lateral deviation, and a histogram over kicks."""
    from matplotlib.figure import Figure

    rows = report["kicks"]
    fig = Figure(figsize=(11, 4), layout="constrained")
    trace_ax, deviation_ax, hist_ax = fig.subplots(1, 3)
    example = next((r for r in rows if r["outcome"] == "kicked" and r.get("ball_trace_m")), None)
    if example is not None:
        trace = np.asarray(example["ball_trace_m"])
        start = trace[0]
        direction = direction_vector(example["direction_deg"])[:2]
        rel = trace - start
        along = rel @ direction
        lateral = rel[:, 0] * direction[1] - rel[:, 1] * direction[0]
        trace_ax.plot(trace[:, 0], trace[:, 1], ".", ms=2, color="tab:orange")
        trace_ax.plot(*start, "o", color="k")
        trace_ax.annotate("", tuple(start + 0.3 * direction), tuple(start), arrowprops={"arrowstyle": "->"})
        trace_ax.set_aspect("equal", adjustable="datalim")
        trace_ax.set_title(f"one kick ({example['direction_deg']:.0f}°)", fontsize=9)
        deviation_ax.plot(along, np.abs(lateral))
        deviation_ax.axhline(PAPER_LATERAL_DEVIATION_M, color="tab:red", ls="--", label="paper: 5 cm")
        deviation_ax.set_xlim(0, ACCURACY_HORIZON)
        deviation_ax.set_xlabel("distance along the requested line [m]")
        deviation_ax.set_ylabel("lateral deviation [m]")
        deviation_ax.legend(fontsize=7)
    values = [r["lateral_deviation_max_m"] for r in rows if r["outcome"] == "kicked"]
    hist_ax.hist([v for v in values if v is not None], bins=15)
    hist_ax.axvline(PAPER_LATERAL_DEVIATION_M, color="tab:red", ls="--")
    hist_ax.set_xlabel("lateral deviation over the first 2 m [m]")
    hist_ax.set_title(f"{len(values)} kicked of {len(rows)}", fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
