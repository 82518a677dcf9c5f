"""Where new particles start and which way they go, for every shape type at once.

Shapes are defined in their own frame with +Y as the axis; the compiled emitter
turns that frame onto its start direction. One masked pass per shape *type* (not
per emitter), so the cost does not grow with the number of emitters.
"""

from __future__ import annotations

import numpy as np

SHAPE_IDS = {"point": 0, "sphere": 1, "hemisphere": 2, "cone": 3, "box": 4, "circle": 5, "edge": 6}
TWO_PI = np.float32(2.0 * np.pi)


def _unit_sphere(u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    y = 2.0 * u1 - 1.0
    r = np.sqrt(np.maximum(0.0, 1.0 - y * y))
    phi = TWO_PI * u2
    return np.stack([r * np.cos(phi), y, r * np.sin(phi)], axis=1)


def sample_shapes(
    kind: np.ndarray,
    radius: np.ndarray,
    angle: np.ndarray,
    size: np.ndarray,
    length: np.ndarray,
    surface: np.ndarray,
    u: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Offsets and unit directions (both (M, 3) float32) in the shape frame.

    All parameter arrays are per new particle; ``u`` holds 4 uniforms per particle.
    """
    m = len(kind)
    offset = np.zeros((m, 3), np.float32)
    direction = np.zeros((m, 3), np.float32)
    direction[:, 1] = 1.0
    u1, u2, u3 = u[:, 0], u[:, 1], u[:, 2]
    for name, sid in SHAPE_IDS.items():
        if name == "point":
            continue
        sel = np.flatnonzero(kind == sid)
        if not len(sel):
            continue
        a, b, c, r, surf = u1[sel], u2[sel], u3[sel], radius[sel], surface[sel]
        if name in ("sphere", "hemisphere"):
            d = _unit_sphere(a, b)
            if name == "hemisphere":
                d[:, 1] = np.abs(d[:, 1])
            dist = np.where(surf, r, r * np.cbrt(c))
            offset[sel] = d * dist[:, None]
            direction[sel] = d
        elif name in ("cone", "circle"):
            phi = TWO_PI * b
            rho = np.where(surf, 1.0, np.sqrt(c)).astype(np.float32)
            ring = np.stack([np.cos(phi), np.zeros_like(phi), np.sin(phi)], axis=1)
            offset[sel] = ring * (r * rho)[:, None]
            if name == "cone":
                tilt = np.radians(angle[sel]) * rho
                direction[sel] = ring * np.sin(tilt)[:, None]
                direction[sel, 1] = np.cos(tilt)
            else:
                direction[sel] = ring
        elif name == "box":
            s = size[sel]
            p = (np.stack([a, b, c], axis=1) - 0.5) * s
            on_surface = np.flatnonzero(surf)
            if len(on_surface):
                # pick a face pair with probability proportional to its area, then a side
                q, sq = p[on_surface], s[on_surface]
                areas = np.stack([sq[:, 1] * sq[:, 2], sq[:, 0] * sq[:, 2], sq[:, 0] * sq[:, 1]], axis=1)
                cum = np.cumsum(areas, axis=1)
                w = u[sel][on_surface, 3] * cum[:, 2]
                axis = (w[:, None] >= cum).sum(axis=1).clip(0, 2)
                rows = np.arange(len(on_surface))
                before = np.where(axis > 0, cum[rows, np.maximum(axis - 1, 0)], 0.0)
                frac = (w - before) / np.maximum(areas[rows, axis], 1e-30)
                q[rows, axis] = np.where(frac < 0.5, -0.5, 0.5) * sq[rows, axis]
                p[on_surface] = q
            offset[sel] = p
        elif name == "edge":
            offset[sel, 0] = (a - 0.5) * length[sel]
    return offset, direction


def spread_directions(direction: np.ndarray, spread: np.ndarray, u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """Turn each unit direction by a random angle up to ``spread`` radians (uniform on the cap)."""
    cos_a = 1.0 - u1 * (1.0 - np.cos(spread))
    sin_a = np.sqrt(np.maximum(0.0, 1.0 - cos_a * cos_a))
    phi = TWO_PI * u2
    helper = np.zeros_like(direction)
    use_x = np.abs(direction[:, 0]) < 0.9
    helper[use_x, 0] = 1.0
    helper[~use_x, 1] = 1.0
    t = np.cross(direction, helper)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    b = np.cross(direction, t)
    out = direction * cos_a[:, None] + t * (sin_a * np.cos(phi))[:, None] + b * (sin_a * np.sin(phi))[:, None]
    return out.astype(np.float32)


def rotation_from_y(direction: tuple[float, float, float]) -> np.ndarray:
    """The 3x3 rotation taking +Y onto ``direction`` (shortest arc)."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    y = np.array([0.0, 1.0, 0.0])
    c = float(np.dot(y, d))
    if c > 1.0 - 1e-12:
        return np.eye(3)
    if c < -1.0 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    v = np.cross(y, d)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx * (1.0 / (1.0 + c))
