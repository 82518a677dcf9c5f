"""Small quaternion and frame helpers for the character generator.

Hamilton quaternions stored (x, y, z, w), v' = q v q*, the same convention the MD5
pipeline uses (ARCHITECTURE.md, "MD5 rules"). Angles are in degrees because the
authored poses read better that way.
"""
from __future__ import annotations

import numpy as np

X = np.array([1.0, 0.0, 0.0])
Y = np.array([0.0, 1.0, 0.0])
Z = np.array([0.0, 0.0, 1.0])
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b (apply b first, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def qconj(q: np.ndarray) -> np.ndarray:
    return np.array([-q[0], -q[1], -q[2], q[3]])


def qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors v (..., 3) by the unit quaternion q."""
    u = q[:3]
    t = 2.0 * np.cross(u, v)
    return v + q[3] * t + np.cross(u, t)


def qaxis(axis: np.ndarray, degrees: float) -> np.ndarray:
    """Rotation of `degrees` about `axis` (right-hand rule)."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    half = np.radians(degrees) * 0.5
    return np.concatenate([axis * np.sin(half), [np.cos(half)]])


def qeuler(yaw: float = 0.0, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """yaw about +Z (turn left), then pitch about +Y (lean forward), then roll about +X."""
    return qmul(qaxis(Z, yaw), qmul(qaxis(Y, pitch), qaxis(X, roll)))


def qnormalize(q: np.ndarray) -> np.ndarray:
    return q / np.linalg.norm(q)


def qslerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """Shortest-path spherical interpolation."""
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    if d > 0.9995:
        return qnormalize(a + (b - a) * t)
    theta = np.arccos(d)
    return (np.sin((1 - t) * theta) * a + np.sin(t * theta) * b) / np.sin(theta)


def qfrom_matrix(m: np.ndarray) -> np.ndarray:
    """Unit quaternion of a 3x3 rotation matrix (column-vector convention)."""
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    return qnormalize(np.array(q))


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def frame(direction: np.ndarray, hint: np.ndarray) -> np.ndarray:
    """Orthonormal basis (columns): the direction, the hint made perpendicular, their cross."""
    d = unit(direction)
    h = hint - np.dot(hint, d) * d
    h = unit(h)
    return np.stack([d, h, np.cross(d, h)], axis=1)


def rotation_between_frames(d0: np.ndarray, h0: np.ndarray, d: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The rotation taking direction d0 to d and the hinge axis h0 to h."""
    return qfrom_matrix(frame(d, h) @ frame(d0, h0).T)


def smoothstep(x: float) -> float:
    x = min(1.0, max(0.0, x))
    return x * x * (3 - 2 * x)


def lerp(a, b, t: float):
    return a + (b - a) * t
