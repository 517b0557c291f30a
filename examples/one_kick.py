"""One kick of the simulated NAO, the result printed.

    python examples/one_kick.py

A ball in front of the left foot, kicked 15° to the left; the true ball position (no camera),
so this is the quickest example (a few seconds).
"""

import json

from wbc_kick import KickSetup, run_kick

result = run_kick(KickSetup(ball_xy=(0.17, 0.10), direction_deg=15.0, vision="truth"))
print(json.dumps(result, indent=2))
print(f"\n{result['outcome']}: the ball rolled {result['ball_distance_m']} m at "
      f"{result['direction_actual_deg']}° (requested {result['direction_requested_deg']}°)")
