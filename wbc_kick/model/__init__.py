"""The NAO H25.

Its numbers (one source of truth), the model-file generator, kinematics (Pinocchio, CasADi),
stance, support polygon, frames and sensor types.
"""
