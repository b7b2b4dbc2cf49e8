"""Shared test set-up: headless rendering backend, deterministic seeds."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
