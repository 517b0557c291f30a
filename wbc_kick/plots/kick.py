"""Figures of a kick: foot, CoM and ball traces over time with the phases (paper Fig. 10)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.errors import ConfigError
from wbc_kick.paths import FIGURE_SUFFIXES

PHASE_COLOURS = {"preparation": "#dde7f3", "retraction": "#fbe3c8", "execution": "#f6c9c9", "wrap-up": "#dff0d8",
                 "done": "#eeeeee"}


def save_kick_figure(session: Any, path: Path) -> Path:
    """Toe (commanded), CoM (model and measured), ball, against time with phase bands; and the
    ball trace in the plane with the requested line."""
    from matplotlib.figure import Figure

    path = Path(path)
    if path.suffix not in FIGURE_SUFFIXES:
        raise ConfigError(f"figure file must end in one of {FIGURE_SUFFIXES}, got {path.name!r}")
    records = session.controller.records
    t = np.array([r.time for r in records])
    toe = np.array([r.toe for r in records])
    target = np.array([r.toe_target for r in records])
    com = np.array([r.com_measured for r in records])
    ball_t = np.asarray(session.trace_t) - session.controller.t0
    ball = np.asarray(session.trace_ball)
    fig = Figure(figsize=(12, 7), layout="constrained")
    grid = fig.add_gridspec(3, 2, width_ratios=[2.2, 1])
    axes = [fig.add_subplot(grid[row, 0]) for row in range(3)]
    for row, (label, k) in enumerate((("x [m]", 0), ("y [m]", 1), ("z [m]", 2))):
        ax = axes[row]
        for phase in session.controller.phases:
            end = phase["end_s"] if phase["end_s"] is not None else t[-1]
            ax.axvspan(phase["start_s"], end, color=PHASE_COLOURS.get(phase["name"], "#eee"), lw=0)
        ax.plot(t, toe[:, k], label="toe (commanded)")
        ax.plot(t, target[:, k], "--", label="toe target", lw=0.8)
        if k < 2:
            ax.plot(t, com[:, k], label="CoM (measured)")
        ax.plot(ball_t, ball[:, k], label="ball", color="tab:orange")
        ax.set_ylabel(label)
    axes[0].legend(loc="upper left", fontsize=7, ncols=2)
    axes[2].set_xlabel("time [s]")
    for phase in session.controller.phases:
        axes[2].text(phase["start_s"], axes[2].get_ylim()[0], phase["name"], fontsize=7, va="bottom", rotation=90)
    trace = fig.add_subplot(grid[:, 1])
    trace.plot(ball[:, 0], ball[:, 1], ".", ms=2, color="tab:orange", label="ball")
    start = ball[0, :2]
    direction = np.deg2rad(session.direction_deg)
    tip = start + 0.3 * np.array([np.cos(direction), np.sin(direction)])
    trace.annotate("", (float(tip[0]), float(tip[1])), (float(start[0]), float(start[1])),
                   arrowprops={"arrowstyle": "->", "color": "tab:red"})
    trace.plot(*start, "o", color="k", label="p_b")
    trace.plot(*ball[-1, :2], "o", color="tab:orange", mfc="none", label="final")
    trace.set_aspect("equal", adjustable="datalim")
    trace.set_xlabel("x [m] (Σ_sup)")
    trace.set_ylabel("y [m]")
    trace.legend(fontsize=7)
    result = session.result()
    trace.set_title(f"{result['outcome']}: error {result['direction_error_deg']}°, "
                    f"lateral {result['lateral_deviation_max_m']} m", fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
