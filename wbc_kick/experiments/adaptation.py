"""The paper's adaptation experiments (VI.A and VI.B): the robot holds the retraction phase while
a script changes the ball position or the requested direction, and the foot follows.

Each experiment records, per tick, the retraction point p_r (the grid argmax for the current
request), the commanded toe and the real toe (simulator site, for scoring), and reports the
adaptation time after each change: how long until the real toe settles within
``SETTLE_DISTANCE`` of where it ends up before the next change.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.control.config import KickConfig
from wbc_kick.errors import ConfigError
from wbc_kick.model.stance import TOE_FRAME
from wbc_kick.session.kick_session import KickSession
from wbc_kick.session.setup import KickSetup

#: The toe has adapted once it stays within this distance of its settled place [m].
SETTLE_DISTANCE = 0.015
#: Ball positions of VI.A in Σ_sup of the right support foot [m] (in front of the left foot).
POSITIONS = ((0.16, 0.10), (0.20, 0.10), (0.17, 0.08), (0.16, 0.10))
#: Directions of VI.B [deg]: straight ahead, then 45° to the right (paper Fig. 9), and back.
DIRECTIONS = (0.0, -45.0, 0.0)
#: VI.B ball (Σ_sup of the right support foot) [m]: in front of the left foot's inner edge, where the
#: physically verified grid reaches both 0° and −45° (+45° would put p_f over the support foot).
DIRECTION_BALL = (0.16, 0.08)


@dataclass(frozen=True)
class AdaptationTrace:
    """What an adaptation experiment recorded (times from the start of the retraction [s])."""

    kind: str
    times: FloatArray
    retraction_point: FloatArray
    toe_commanded: FloatArray
    toe_actual: FloatArray
    change_times: tuple[float, ...]
    changes: tuple[Any, ...]
    fell: bool

    def adaptation_times(self) -> list[float | None]:
        """Per change: time until the real toe settles [s] (None if it never settles)."""
        out: list[float | None] = []
        bounds = [*self.change_times, float(self.times[-1]) + 1e-9]
        for start, end in pairwise(bounds):
            segment = (self.times >= start) & (self.times < end)
            if segment.sum() < 5:
                out.append(None)
                continue
            toe = self.toe_actual[segment]
            far = np.linalg.norm(toe - toe[-1], axis=1) > SETTLE_DISTANCE
            settled_from = int(np.flatnonzero(far)[-1]) + 1 if far.any() else 0
            out.append(None if settled_from >= len(toe) - 2 else float(self.times[segment][settled_from] - start))
        return out

    def to_dict(self) -> dict[str, Any]:
        times = self.adaptation_times()
        return {"experiment": self.kind, "changes": list(self.changes), "change_times_s": list(self.change_times),
                "adaptation_time_s": times, "fell": self.fell,
                "final_toe_m": [np.round(self.toe_actual[-1], 4).tolist()],
                "ticks": len(self.times)}


def _run(kind: str, setup: KickSetup, changes: Sequence[Any], hold_s: float, apply: Any) -> AdaptationTrace:
    setup = replace(setup, config=replace(setup.config, hold_retraction=True))
    session = KickSession(setup)
    while session.phase == "preparation" and not session.finished:
        session.step()
    if session.phase != "retraction":
        raise ConfigError(f"the kick did not reach the retraction phase (ended in {session.phase!r}, "
                          f"reason {session.controller.abort_reason!r}); choose a reachable ball")
    t0 = session.time
    times, p_r, commanded, actual, change_times = [], [], [], [], []
    for n, change in enumerate(changes):
        if n:
            if session.phase != "retraction":  # the kick broke off (or fell): a done kick takes no changes
                break
            apply(session, change)
        change_times.append(session.time - t0)
        end = session.time + hold_s
        while session.time < end and not session.fell and session.phase == "retraction":
            session.step()
            record = session.controller.records[-1]
            times.append(session.time - t0)
            p_r.append(record.retraction_point)
            commanded.append(record.toe)
            actual.append(np.asarray(session.frame0.actInv(session.sim.data.site(TOE_FRAME[session.foot]).xpos)))
    session.close()
    return AdaptationTrace(kind, np.asarray(times), np.asarray(p_r), np.asarray(commanded), np.asarray(actual),
                           tuple(change_times), tuple(changes), session.fell)


def adapt_position(setup: KickSetup | None = None, positions: Sequence[tuple[float, float]] = POSITIONS,
                   hold_s: float = 2.0) -> AdaptationTrace:
    """VI.A: the ball is moved between ``positions`` (Σ_sup, [m]) every ``hold_s`` seconds."""
    setup = setup or KickSetup(config=KickConfig())
    setup = replace(setup, ball_xy=(float(positions[0][0]), float(positions[0][1])))
    return _run("adapt-position", setup, positions, hold_s, lambda s, xy: s.move_ball(xy))


def adapt_direction(setup: KickSetup | None = None, directions: Sequence[float] = DIRECTIONS,
                    hold_s: float = 2.0) -> AdaptationTrace:
    """VI.B: the requested direction changes through ``directions`` [deg] with the ball at rest.

    The ball lies at DIRECTION_BALL; the kick plans in the set-up's grids (physically verified by
    default: since the grid format 2 regeneration they reach both directions from there).
    """
    setup = setup or KickSetup(config=KickConfig())
    setup = replace(setup, direction_deg=float(directions[0]), ball_xy=DIRECTION_BALL)
    return _run("adapt-direction", setup, directions, hold_s, lambda s, deg: s.set_direction(deg))


def save_adaptation_figure(trace: AdaptationTrace, path: Path) -> Path:
    """Foot target (p_r) and real foot over time, x and y, with the changes marked."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for k, (ax, label) in enumerate(zip(axes, ("x [m]", "y [m]"), strict=True)):
        ax.plot(trace.times, trace.retraction_point[:, k], "--", label="retraction point p_r (argmax)")
        ax.plot(trace.times, trace.toe_commanded[:, k], label="toe, commanded")
        ax.plot(trace.times, trace.toe_actual[:, k], label="toe, real")
        for t, change in zip(trace.change_times[1:], trace.changes[1:], strict=True):
            ax.axvline(t, color="k", lw=0.6)
            if k == 0:
                ax.text(t, ax.get_ylim()[1], f" {change}", fontsize=7, va="top")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("time since retraction started [s]")
    times = trace.adaptation_times()
    fig.suptitle(f"{trace.kind}: adaptation times {[None if t is None else round(t, 2) for t in times]} s",
                 fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
