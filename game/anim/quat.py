"""Vectorized quaternion maths: Hamilton convention, stored (x, y, z, w), v' = q v q*.

Every function broadcasts over leading axes, so one call handles all joints of all
characters at once.
"""

from __future__ import annotations

import numpy as np


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b (apply b, then a)."""
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def qconj(q: np.ndarray) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion)."""
    return q * np.array([-1.0, -1.0, -1.0, 1.0], dtype=q.dtype)


def qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors v (..., 3) by unit quaternions q (..., 4): q v q*."""
    u = q[..., :3]
    w = q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def qnormalize(q: np.ndarray) -> np.ndarray:
    norm = np.sqrt(np.einsum("...i,...i->...", q, q))[..., None]
    return q / np.where(norm > 0, norm, 1.0)


def slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray | float) -> np.ndarray:
    """Shortest-path spherical interpolation from a to b by t (broadcasts).

    Written with few temporaries since it runs on every joint of every layer; where the
    quaternions are nearly equal it becomes lerp, where slerp's division loses precision.
    """
    t = np.asarray(t, dtype=a.dtype)
    if t.ndim < a.ndim:
        t = t.reshape(t.shape + (1,) * (a.ndim - t.ndim))
    dot = np.einsum("...i,...i->...", a, b)[..., None]
    negative = dot < 0
    np.abs(dot, out=dot)
    np.minimum(dot, 1.0, out=dot)
    theta = np.arccos(dot)
    sin_theta = np.sin(theta)
    close = sin_theta < 1e-4
    sin_theta[close] = 1.0
    wa = np.sin((1.0 - t) * theta)
    wa /= sin_theta
    wb = np.sin(t * theta)
    wb /= sin_theta
    if close.any():
        tb = np.broadcast_to(t, close.shape)
        wa[close] = 1.0 - tb[close]
        wb[close] = tb[close]
    np.negative(wb, out=wb, where=negative)
    return wa * a + wb * b


def nlerp(a: np.ndarray, b: np.ndarray, t: np.ndarray | float) -> np.ndarray:
    """Shortest-path normalized lerp: cheaper than slerp, used for fade weights."""
    t = np.asarray(t, dtype=a.dtype)
    if t.ndim < a.ndim:
        t = t.reshape(t.shape + (1,) * (a.ndim - t.ndim))
    dot = np.einsum("...i,...i->...", a, b)[..., None]
    b = np.where(dot < 0, -b, b)
    return qnormalize(a + t * (b - a))


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """3x3 rotation matrices (..., 3, 3) acting on column vectors."""
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    m = np.empty(q.shape[:-1] + (3, 3), dtype=q.dtype)
    m[..., 0, 0] = 1 - 2 * (yy + zz)
    m[..., 0, 1] = 2 * (xy - wz)
    m[..., 0, 2] = 2 * (xz + wy)
    m[..., 1, 0] = 2 * (xy + wz)
    m[..., 1, 1] = 1 - 2 * (xx + zz)
    m[..., 1, 2] = 2 * (yz - wx)
    m[..., 2, 0] = 2 * (xz - wy)
    m[..., 2, 1] = 2 * (yz + wx)
    m[..., 2, 2] = 1 - 2 * (xx + yy)
    return m


def transform_matrices(pos: np.ndarray, q: np.ndarray) -> np.ndarray:
    """4x4 matrices (..., 4, 4) for rotation q then translation pos."""
    m = np.zeros(q.shape[:-1] + (4, 4), dtype=q.dtype)
    m[..., :3, :3] = quat_to_matrix(q)
    m[..., :3, 3] = pos
    m[..., 3, 3] = 1.0
    return m


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) from rotation matrices (..., 3, 3)."""
    m = np.asarray(m, dtype=np.float64)
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    cands = np.stack(
        [
            np.stack(
                [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1], 1 + trace], -1
            ),
            np.stack(
                [
                    1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
                    m[..., 0, 1] + m[..., 1, 0],
                    m[..., 0, 2] + m[..., 2, 0],
                    m[..., 2, 1] - m[..., 1, 2],
                ],
                -1,
            ),
            np.stack(
                [
                    m[..., 0, 1] + m[..., 1, 0],
                    1 + m[..., 1, 1] - m[..., 0, 0] - m[..., 2, 2],
                    m[..., 1, 2] + m[..., 2, 1],
                    m[..., 0, 2] - m[..., 2, 0],
                ],
                -1,
            ),
            np.stack(
                [
                    m[..., 0, 2] + m[..., 2, 0],
                    m[..., 1, 2] + m[..., 2, 1],
                    1 + m[..., 2, 2] - m[..., 0, 0] - m[..., 1, 1],
                    m[..., 1, 0] - m[..., 0, 1],
                ],
                -1,
            ),
        ],
        axis=-2,
    )
    diag = np.stack([trace, m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]], -1)
    best = np.argmax(diag, axis=-1)
    q = np.take_along_axis(cands, best[..., None, None], axis=-2)[..., 0, :]
    return qnormalize(q)
