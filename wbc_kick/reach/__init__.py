"""Where the kicking foot can go.

The kick request (eqs 1–3), the reachable grid and its file, the stage-1 generator, the
retraction point (eqs 4–7), grid paths, the reference planner and obstacles.
"""
