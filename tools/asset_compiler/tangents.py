"""Per-vertex normals and tangents with handedness (MikkTSpace-style), vectorized.

The one tangent generator of the compiler: models (MD5) and levels (glTF) both use it,
so every pack's tangents follow one convention (docs/renderer.md): UVs as stored, origin
top-left; xyz along +u; ``cross(N, T) * w`` points along +v, down the image (glTF's
TANGENT has the opposite w, its bitangent points up the image).

Tangents: each triangle's UV-space derivative directions, weighted by the triangle's
angle at the vertex (as MikkTSpace does), summed per vertex, Gram-Schmidt
orthogonalized against the normal; w = +1/-1 is the bitangent's handedness. Where the
UVs give no direction (none, or degenerate), any unit vector orthogonal to the normal.
"""

from __future__ import annotations

import numpy as np


def _corner_angles(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    def angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        nu = np.linalg.norm(u, axis=1)
        nv = np.linalg.norm(v, axis=1)
        cos = np.einsum("ij,ij->i", u, v) / np.maximum(nu * nv, 1e-30)
        return np.arccos(np.clip(cos, -1.0, 1.0))

    return np.stack([angle(b - a, c - a), angle(c - b, a - b), angle(a - c, b - c)], axis=1)


def vertex_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Unit normals: area-weighted sum of the adjacent face normals (CCW front faces)."""
    pos = np.asarray(positions, dtype=np.float64)
    tri = np.asarray(triangles, dtype=np.int64)
    out = np.zeros_like(pos)
    if len(tri):
        a, b, c = pos[tri[:, 0]], pos[tri[:, 1]], pos[tri[:, 2]]
        face = np.cross(b - a, c - a)
        for k in range(3):
            np.add.at(out, tri[:, k], face)
    length = np.linalg.norm(out, axis=1, keepdims=True)
    fallback = np.array([0.0, 1.0, 0.0])
    return np.where(length > 1e-20, out / np.where(length > 0, length, 1), fallback)


def vertex_tangents(positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(V, 4) tangents: xyz unit and orthogonal to the normal, w the handedness (+-1)."""
    pos = np.asarray(positions, dtype=np.float64)
    nrm = np.asarray(normals, dtype=np.float64)
    uv = np.asarray(uvs, dtype=np.float64)
    tri = np.asarray(triangles, dtype=np.int64)
    tan = np.zeros_like(pos)
    bit = np.zeros_like(pos)
    if len(tri):
        p0, p1, p2 = pos[tri[:, 0]], pos[tri[:, 1]], pos[tri[:, 2]]
        t0, t1, t2 = uv[tri[:, 0]], uv[tri[:, 1]], uv[tri[:, 2]]
        e1, e2 = p1 - p0, p2 - p0
        d1, d2 = t1 - t0, t2 - t0
        det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        sign = np.where(det < 0, -1.0, 1.0)
        ok = np.abs(det) > 1e-20
        # unnormalized directions scaled by sign(det): magnitude-independent like Mikk
        ftan = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * sign[:, None]
        fbit = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * sign[:, None]
        ftan /= np.maximum(np.linalg.norm(ftan, axis=1, keepdims=True), 1e-30)
        fbit /= np.maximum(np.linalg.norm(fbit, axis=1, keepdims=True), 1e-30)
        ftan[~ok] = 0.0
        fbit[~ok] = 0.0
        angles = _corner_angles(p0, p1, p2)
        for k in range(3):
            np.add.at(tan, tri[:, k], ftan * angles[:, k : k + 1])
            np.add.at(bit, tri[:, k], fbit * angles[:, k : k + 1])
    # Gram-Schmidt against the normal
    tan -= nrm * np.einsum("ij,ij->i", tan, nrm)[:, None]
    length = np.linalg.norm(tan, axis=1)
    degenerate = length < 1e-12
    if degenerate.any():
        # any unit vector orthogonal to the normal
        helper = np.where(np.abs(nrm[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        alt = np.cross(nrm, helper)
        alt /= np.maximum(np.linalg.norm(alt, axis=1, keepdims=True), 1e-30)
        tan[degenerate] = alt[degenerate]
        length = np.linalg.norm(tan, axis=1)
    tan /= np.maximum(length, 1e-30)[:, None]
    hand = np.where(np.einsum("ij,ij->i", np.cross(nrm, tan), bit) < 0, -1.0, 1.0)
    return np.concatenate([tan, hand[:, None]], axis=1)
