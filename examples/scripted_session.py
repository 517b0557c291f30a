"""A scripted kick: the direction changes mid-retraction, then the request is withdrawn.

    python examples/scripted_session.py

KickSession is stepped one 10 ms tick at a time. 0.3 s into the retraction the requested
direction turns from 0° to -25° (the retraction point moves), and 0.3 s later the request is
withdrawn: the kick breaks off into wrap-up, the robot returns to its stand and the ball stays.
"""

from wbc_kick import KickSession, KickSetup
from wbc_kick.control.config import KickConfig


def step_for(session: KickSession, seconds: float) -> None:
    end = session.time + seconds
    while session.time < end and not session.finished:
        session.step()


# hold_retraction keeps the foot at the retraction point until the script lets go (here: never;
# the request is withdrawn), as the paper's adaptation experiments do.
setup = KickSetup(ball_xy=(0.17, 0.10), direction_deg=0.0, vision="truth", config=KickConfig(hold_retraction=True))
session = KickSession(setup)
while session.phase != "retraction" and not session.finished:
    session.step()
print(f"t = {session.time:.2f} s: retraction starts, p_r = {session.state()['retraction_point_m']}")

step_for(session, 0.3)
session.set_direction(-25.0)
print(f"t = {session.time:.2f} s: direction -> -25°")
step_for(session, 0.3)
print(f"t = {session.time:.2f} s: p_r = {session.state()['retraction_point_m']}; withdrawing")
session.withdraw()

result = session.run()
print(f"outcome {result['outcome']} ({result['abort_reason']}), fell: {result['fell']}, "
      f"phases: {[p['name'] for p in result['phases']]}")
