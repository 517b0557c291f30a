"""Make the README's pictures from one kick: a strip of video frames and the kick figure.

    MUJOCO_GL=egl python benchmarks/make_pictures.py            # docs/kick_strip.png, docs/kick_figure.png
    MUJOCO_GL=egl python benchmarks/make_pictures.py --out DIR --frames 5 --video DIR/kick.mp4

The kick is ``wbc-kick kick --vision truth`` (the default set-up, true ball), so the pictures
regenerate bit for bit apart from the renderer. The strip takes one frame where each phase begins
(preparation, retraction, execution, wrap-up) and one while the ball rolls, at the end.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
COMMAND = "MUJOCO_GL=egl python benchmarks/make_pictures.py"


def strip_times(phase_starts: dict[str, float], contact: float, end: float, frames: int) -> list[float]:
    """``frames`` instants that tell the kick: standing, mid-retraction, the foot drawn back (the
    swing begins), just after contact and the ball far away; a missing phase is left out and the
    strip filled with evenly spread times."""
    retraction, execution = phase_starts.get("retraction"), phase_starts.get("execution")
    times = [0.0]
    if retraction is not None and execution is not None:
        times += [0.5 * (retraction + execution), execution]
    if not math.isnan(contact):
        times.append(contact + 0.15)
    times.append(end)
    times = sorted(set(times))
    while len(times) < frames:
        gaps = np.diff(times)
        k = int(np.argmax(gaps))
        times.insert(k + 1, times[k] + 0.5 * float(gaps[k]))
    return [*times[:frames - 1], end] if len(times) > frames else times


def make_pictures(out: Path, frames: int = 5, width: int = 400, height: int = 300,
                  video: Path | None = None) -> tuple[Path, Path]:
    """Run the kick with a video and write ``kick_strip.png`` and ``kick_figure.png`` into ``out``."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import imageio.v2 as imageio

    from wbc_kick.plots.kick import save_kick_figure
    from wbc_kick.session.decorations import kick_video
    from wbc_kick.session.kick_session import KickSession
    from wbc_kick.session.setup import KickSetup

    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        session = KickSession(KickSetup(vision="truth"))
        recorder = kick_video(session, video or Path(tmp) / "kick.mp4", width=width, height=height)
        session.loop.video = recorder
        session.run()
    starts: dict[str, float] = {}
    for record in session.controller.records:
        starts.setdefault(record.phase, record.time)
    times = strip_times(starts, session.contact_time(), session.time, frames)
    # Frame k shows the state at k / fps; the next one is the first to show a phase's first tick.
    picks = [min(math.ceil(t * recorder.fps) + 1, len(recorder.frames) - 1) for t in times]
    gap = np.full((height, 4, 3), 255, dtype=np.uint8)
    row: list[np.ndarray] = []
    for k in picks:
        row += [recorder.frames[k], gap]
    strip_path = out / "kick_strip.png"
    imageio.imwrite(strip_path, np.hstack(row[:-1]))
    figure_path = save_kick_figure(session, out / "kick_figure.png")
    return strip_path, Path(figure_path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=ROOT / "docs", help="output folder (default docs/)")
    parser.add_argument("--frames", type=int, default=5, help="frames in the strip (default 5)")
    parser.add_argument("--video", type=Path, help="also keep the full video (.mp4/.gif)")
    args = parser.parse_args()
    for path in make_pictures(args.out, args.frames, video=args.video):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
