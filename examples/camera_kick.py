"""A kick that sees the ball through the robot's own camera, writing two videos.

    python examples/camera_kick.py [OUT_DIR]

OUT_DIR (default out/examples) receives kick.mp4 (the scene) and robot_eye.mp4 (what the
robot's camera saw, with the detection and the filtered estimate drawn in). Rendering is
headless: MUJOCO_GL=egl is set unless you set it yourself.
"""

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from wbc_kick import KickSession, KickSetup

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples")
out.mkdir(parents=True, exist_ok=True)
session = KickSession(KickSetup(ball_xy=(0.17, 0.08), direction_deg=-10.0, vision="camera"),
                      video=out / "kick.mp4", camera_video=out / "robot_eye.mp4")
result = session.run()
print(f"{result['outcome']}: direction error {result['direction_error_deg']}°, "
      f"ball estimate error {result['ball_estimate_error_m']} m, {result['frames_processed']} camera frames")
print(f"wrote {out / 'kick.mp4'} and {out / 'robot_eye.mp4'}")
