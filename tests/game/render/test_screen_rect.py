"""screen_rect's column-at-a-time bounds are the rectangles of the (N, 2) form it
replaced, pixel for pixel (no GL needed)."""

from __future__ import annotations

import numpy as np

from game.render.camera import Camera
from game.render.particles import ParticleBatch, screen_rect


def _reference(batches, camera: Camera, size, margin: int = 4):
    """The previous screen_rect, kept here as the reference."""
    projection = camera.projection()
    m = np.asarray(projection @ camera.view(), np.float64)
    sx, sy = float(projection[0, 0]), float(projection[1, 1])
    lo, hi = np.array([np.inf, np.inf]), np.array([-np.inf, -np.inf])
    for batch in batches:
        p = np.asarray(batch.positions, np.float64)
        clip = p @ m[:, :3].T + m[:, 3]
        w = clip[:, 3]
        if np.any(w <= 1e-6):
            return None
        half = np.asarray(batch.sizes, np.float64) * (0.5 * 2**0.5) / w
        ndc = clip[:, :2] / w[:, None]
        lo = np.minimum(lo, (ndc - half[:, None] * (sx, sy)).min(axis=0))
        hi = np.maximum(hi, (ndc + half[:, None] * (sx, sy)).max(axis=0))
    w_px, h_px = size
    x0 = int(np.clip(np.floor((lo[0] + 1) * 0.5 * w_px) - margin, 0, w_px))
    y0 = int(np.clip(np.floor((lo[1] + 1) * 0.5 * h_px) - margin, 0, h_px))
    x1 = int(np.clip(np.ceil((hi[0] + 1) * 0.5 * w_px) + margin, 0, w_px))
    y1 = int(np.clip(np.ceil((hi[1] + 1) * 0.5 * h_px) + margin, 0, h_px))
    return (x0, y0, max(x1 - x0, 0), max(y1 - y0, 0))


def test_matches_the_previous_rectangles() -> None:
    rng = np.random.default_rng(7)
    camera = Camera(position=(0, 1, 6), target=(0, 0, 0), fov_y=50)
    camera.aspect = 16 / 9
    for trial in range(200):
        batches = []
        for _ in range(int(rng.integers(1, 5))):
            n = int(rng.integers(1, 400))
            spread = rng.uniform(0.1, 12.0)
            pos = rng.normal(0.0, spread, (n, 3)).astype(np.float32 if trial % 2 else np.float64)
            pos[:, 2] = np.minimum(pos[:, 2], 5.0 if trial % 7 else 7.0)  # some behind the camera
            sizes = rng.uniform(0.01, 1.5, n).astype(np.float32)
            batches.append(ParticleBatch(pos, sizes, np.ones((n, 4), np.float32)))
        size = (1280, 720) if trial % 3 else (97, 61)
        assert screen_rect(batches, camera, size) == _reference(batches, camera, size), trial
