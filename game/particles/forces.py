"""Forces that have no closed form, as accelerations over many particles at once.

Turbulence is curl noise: the curl of a smooth vector potential built from
products of sines, so the flow is divergence-free (particles swirl instead of
bunching up). Its derivatives are analytic: no finite differences.
"""

from __future__ import annotations

import numpy as np

# per-axis frequency ratios keep the field from repeating on a simple lattice
_RATIO = np.array([1.31, 1.17, 1.23], np.float32)


def curl_noise(pos: np.ndarray, frequency: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Divergence-free field of magnitude about 1 at ``pos`` (M, 3).

    Potential: psi = (sin(f y + p0) sin(a f z + p1), sin(f z + p2) sin(b f x + p3),
    sin(f x + p4) sin(c f y + p5)); the result is curl(psi) / f.
    ``frequency`` is (M,), ``phase`` (M, 6).
    """
    f = frequency[:, None] if np.ndim(frequency) else frequency
    x, y, z = (pos * f).T
    a, b, c = _RATIO
    p = phase.T
    s_y0, c_y0 = np.sin(y + p[0]), np.cos(y + p[0])
    s_z1, c_z1 = np.sin(a * z + p[1]), np.cos(a * z + p[1])
    s_z2, c_z2 = np.sin(z + p[2]), np.cos(z + p[2])
    s_x3, c_x3 = np.sin(b * x + p[3]), np.cos(b * x + p[3])
    s_x4, c_x4 = np.sin(x + p[4]), np.cos(x + p[4])
    s_y5, c_y5 = np.sin(c * y + p[5]), np.cos(c * y + p[5])
    out = np.empty_like(pos)
    out[:, 0] = s_x4 * c * c_y5 - c_z2 * s_x3  # d psi_z/dy - d psi_y/dz
    out[:, 1] = s_y0 * a * c_z1 - c_x4 * s_y5  # d psi_x/dz - d psi_z/dx
    out[:, 2] = s_z2 * b * c_x3 - c_y0 * s_z1  # d psi_y/dx - d psi_x/dy
    return out


def attractor_accel(pos: np.ndarray, center: np.ndarray, strength: float, radius: float) -> np.ndarray:
    """Pull of ``strength`` m/s^2 towards ``center``, fading linearly to 0 inside ``radius``."""
    d = center - pos
    dist = np.sqrt((d * d).sum(axis=1))
    scale = strength / np.maximum(dist, 1e-6)
    if radius > 0:
        scale *= np.minimum(1.0, dist / radius)
    return d * scale[:, None]


def vortex_accel(pos: np.ndarray, axis: np.ndarray, center: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """Tangential push of ``strength`` m/s^2 around the axis line through ``center``."""
    r = pos - center
    t = np.cross(axis, r)
    norm = np.sqrt((t * t).sum(axis=1, keepdims=True))
    return t * (strength[:, None] / np.maximum(norm, 1e-6))
