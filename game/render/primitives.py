"""Procedural meshes with normals, MikkTSpace-style tangents and UVs: floors, boxes, spheres,
and a skinned tube (a test and benchmark character). Arrays only; upload with meshes.py."""

from __future__ import annotations

import math

import numpy as np


def _mesh(positions, normals, tangents, uvs, triangles, **extra) -> dict[str, np.ndarray]:
    out = {
        "positions": np.asarray(positions, np.float32),
        "normals": np.asarray(normals, np.float32),
        "tangents": np.asarray(tangents, np.float32),
        "uvs": np.asarray(uvs, np.float32),
        "triangles": np.asarray(triangles, np.uint32),
    }
    out.update(extra)
    return out


def plane(size: float = 10.0, uv_repeat: float = 1.0, y: float = 0.0) -> dict[str, np.ndarray]:
    """A square floor in XZ facing +Y; u along +X, v along +Z (image rows downwards = towards +Z)."""
    h = size / 2
    p = [[-h, y, -h], [h, y, -h], [h, y, h], [-h, y, h]]
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32) * uv_repeat
    # bitangent = cross(N, T) * w = cross(+Y, +X) * w = -Z * w, and v grows towards +Z: w = -1
    return _mesh(p, [[0, 1, 0]] * 4, [[1, 0, 0, -1]] * 4, uv, [[0, 2, 1], [0, 3, 2]])


def quad_facing_z(size: float = 2.0) -> dict[str, np.ndarray]:
    """A square in XY facing +Z; u along +X, v down the image = -Y (cross(N, T) = +Y: w = -1)."""
    h = size / 2
    p = [[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]]
    uv = [[0, 0], [1, 0], [1, 1], [0, 1]]
    return _mesh(p, [[0, 0, 1]] * 4, [[1, 0, 0, -1]] * 4, uv, [[0, 3, 2], [0, 2, 1]])


def box(size=(1.0, 1.0, 1.0), centre=(0.0, 0.0, 0.0)) -> dict[str, np.ndarray]:
    """An axis-aligned box, 4 vertices per face (flat normals), CCW outward."""
    sx, sy, sz = np.asarray(size, np.float64) / 2
    faces = [  # normal, tangent (u axis), bitangent-down (v axis)
        ((1, 0, 0), (0, 0, -1), (0, -1, 0)),
        ((-1, 0, 0), (0, 0, 1), (0, -1, 0)),
        ((0, 1, 0), (1, 0, 0), (0, 0, 1)),
        ((0, -1, 0), (1, 0, 0), (0, 0, -1)),
        ((0, 0, 1), (1, 0, 0), (0, -1, 0)),
        ((0, 0, -1), (-1, 0, 0), (0, -1, 0)),
    ]
    pos: list[np.ndarray] = []
    nrm, tan, uvs, tris = [], [], [], []
    half = np.array([sx, sy, sz])
    for face in faces:
        n, t, b = (np.array(v, np.float64) for v in face)
        w = 1.0 if np.dot(np.cross(n, t), b) > 0 else -1.0
        base = len(pos)
        for u, v in ((0, 0), (1, 0), (1, 1), (0, 1)):
            pos.append(np.asarray(centre) + half * (n + t * (2 * u - 1) + b * (2 * v - 1)))
            nrm.append(n)
            tan.append([*t, w])
            uvs.append([u, v])
        quad = [[base, base + 3, base + 2], [base, base + 2, base + 1]]
        p0, p1, p2 = (pos[i] for i in quad[0])
        if np.dot(np.cross(p1 - p0, p2 - p0), n) < 0:
            quad = [q[::-1] for q in quad]
        tris += quad
    return _mesh(pos, nrm, tan, uvs, tris)


def uv_sphere(
    radius: float = 1.0, rings: int = 16, segments: int = 32, centre=(0.0, 0.0, 0.0)
) -> dict[str, np.ndarray]:
    phi = np.linspace(0, math.pi, rings + 1)
    theta = np.linspace(0, 2 * math.pi, segments + 1)
    th, ph = np.meshgrid(theta, phi)
    n = np.stack([np.sin(ph) * np.cos(th), np.cos(ph), -np.sin(ph) * np.sin(th)], -1).reshape(-1, 3)
    t = np.stack([-np.sin(th), np.zeros_like(th), -np.cos(th)], -1).reshape(-1, 3)
    uv = np.stack([th / (2 * math.pi), ph / math.pi], -1).reshape(-1, 2)
    idx = np.arange((rings + 1) * (segments + 1)).reshape(rings + 1, segments + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    # bitangent down the image = +phi direction (towards -Y); w from cross(N, T)
    bdown = np.stack([np.cos(ph) * np.cos(th), -np.sin(ph), -np.cos(ph) * np.sin(th)], -1).reshape(-1, 3)
    w = np.sign(np.einsum("ij,ij->i", np.cross(n, t), bdown))
    w[w == 0] = 1
    return _mesh(n * radius + np.asarray(centre), n, np.hstack([t, w[:, None]]), uv, tris)


def skinned_tube(
    joints: int = 4, length: float = 2.0, radius: float = 0.25, rings: int = 24, segments: int = 16, influences: int = 4
) -> dict[str, np.ndarray]:
    """A vertical tube with a chain of joints up +Y, smoothly weighted (2..influences per vertex).

    Returns the mesh arrays plus parents (J,), bind (J,4,4) model-space bind matrices and
    inverse_bind (J,4,4), so a palette is ``pose_model @ inverse_bind``.
    """
    ys = np.linspace(0.0, length, rings + 1)
    th = np.linspace(0, 2 * math.pi, segments + 1)
    T, Y = np.meshgrid(th, ys)
    n = np.stack([np.cos(T), np.zeros_like(T), -np.sin(T)], -1).reshape(-1, 3)
    pos = n * radius + np.stack([np.zeros_like(Y), Y, np.zeros_like(Y)], -1).reshape(-1, 3)
    tan = np.stack([-np.sin(T), np.zeros_like(T), -np.cos(T)], -1).reshape(-1, 3)
    uv = np.stack([T / (2 * math.pi), 1.0 - Y / length], -1).reshape(-1, 2)
    w = np.sign(np.einsum("ij,ij->i", np.cross(n, tan), np.tile([0, -1.0, 0], (len(n), 1))))
    idx = np.arange((rings + 1) * (segments + 1)).reshape(rings + 1, segments + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    seg = length / joints
    joint_y = np.arange(joints) * seg
    dist = np.abs(pos[:, 1:2] - (joint_y + seg / 2)[None, :])
    raw = np.clip(1.0 - dist / (seg * 1.2), 0.0, None) ** 2 + 1e-6
    order = np.argsort(-raw, axis=1)[:, :influences]
    wts = np.take_along_axis(raw, order, axis=1)
    wts /= wts.sum(axis=1, keepdims=True)
    bind = np.tile(np.eye(4, dtype=np.float32), (joints, 1, 1))
    bind[:, 1, 3] = joint_y
    return _mesh(
        pos,
        n,
        np.hstack([tan, w[:, None]]),
        uv,
        tris,
        skin_joints=order.astype(np.uint16),
        skin_weights=wts.astype(np.float32),
        parents=np.arange(-1, joints - 1, dtype=np.int32),
        bind=bind,
        inverse_bind=np.linalg.inv(bind).astype(np.float32),
    )


def bend_pose(bind: np.ndarray, parents: np.ndarray, angle_deg: float, axis: str = "z") -> np.ndarray:
    """Model matrices of a joint chain with every joint bent by angle about axis (a test pose)."""
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    rot = {"z": [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], "x": [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]}[axis]
    j = len(bind)
    model = np.zeros((j, 4, 4))
    for i in range(j):
        local = np.eye(4)
        p = parents[i]
        local[:3, 3] = bind[i, :3, 3] - (bind[p, :3, 3] if p >= 0 else 0)
        local[:3, :3] = rot
        model[i] = local if p < 0 else model[p] @ local
    return model.astype(np.float32)
