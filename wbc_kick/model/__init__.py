"""The NAO H25 V5 model: its numbers (one source of truth) and the generator of URDF and MJCF."""
