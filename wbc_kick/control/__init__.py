"""The per-tick controller.

QP pieces, tick kinematics, tasks and limits, the kick's phases, toe routes, the stabiliser,
servo feed-forward and the configuration.
"""
