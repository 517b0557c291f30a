"""The simulated world (MuJoCo).

The robot and ball, model mismatch, recordings, the one closed loop and the stand.
"""
