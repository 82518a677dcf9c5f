"""A level bake's settings and their defaults, import-light: discovery, bake and mesh share them."""

from __future__ import annotations

from typing import Any

WELD_DISTANCE = 1e-4  # metres; vertices closer than this are the same point
DEFAULT_SETTINGS: dict[str, Any] = {"weld": WELD_DISTANCE, "cell": 0.5, "plane_z": 0.0}
