"""Shared fixtures. Rendering is headless (EGL) in every test."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
