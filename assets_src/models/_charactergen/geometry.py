"""Mesh primitives (rings swept into tubes, boxes) with UVs and skin weights.

Triangles are wound the way id's exporter winds them (checked on the real
Bob.md5mesh): the face normal cross(b - a, c - a) points INTO the body, i.e. the
front faces are clockwise seen from outside. Each primitive decides its winding from
a known outward direction, so no part can come out inside-out.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .mathutil import unit

Weights = list[tuple[int, float]]
MAX_INFLUENCES = 4


@dataclass
class Ring:
    """One cross-section: centre, the two section axes and radii, weights, v along the part."""

    center: np.ndarray
    axis1: np.ndarray          # theta = 0 direction
    axis2: np.ndarray          # theta = 90 degrees direction
    r1: float
    r2: float
    v: float                   # 0..1 along the part's texture rectangle
    weights: Weights | Callable[[np.ndarray], Weights]


@dataclass
class MeshData:
    """A mesh in model space (bind pose): positions, uvs, per-vertex weights, triangles."""

    name: str
    shader: str
    positions: list[np.ndarray] = field(default_factory=list)
    uvs: list[tuple[float, float]] = field(default_factory=list)
    weights: list[Weights] = field(default_factory=list)
    triangles: list[tuple[int, int, int]] = field(default_factory=list)

    def add_vertex(self, pos: np.ndarray, uv: tuple[float, float], weights: Weights) -> int:
        self.positions.append(np.asarray(pos, dtype=float))
        self.uvs.append((float(uv[0]), float(uv[1])))
        self.weights.append(clean_weights(weights))
        return len(self.positions) - 1

    def add_triangle(self, a: int, b: int, c: int, outward: np.ndarray) -> None:
        """Add a triangle wound so that cross(b - a, c - a) points against `outward`."""
        pa, pb, pc = self.positions[a], self.positions[b], self.positions[c]
        n = np.cross(pb - pa, pc - pa)
        if np.dot(n, outward) > 0:
            b, c = c, b
        self.triangles.append((a, b, c))


def clean_weights(weights: Weights) -> Weights:
    """Merge duplicates, drop tiny influences, keep the 4 largest, make biases sum to 1."""
    merged: dict[int, float] = {}
    for joint, w in weights:
        if w > 0:
            merged[joint] = merged.get(joint, 0.0) + w
    items = sorted(merged.items(), key=lambda jw: (-jw[1], jw[0]))
    items = [jw for jw in items if jw[1] >= 0.02][:MAX_INFLUENCES] or items[:1]
    total = sum(w for _, w in items)
    return [(j, w / total) for j, w in items]


def chain_weights(s: float, knots: Sequence[float], joints: Sequence[int], blend: float) -> Weights:
    """Weights along a joint chain: segment k (knots[k]..knots[k+1]) belongs to joints[k],
    blending 50/50 at each interior knot over `blend` inches either side."""
    k = int(np.searchsorted(knots, s, side="right") - 1)
    k = min(max(k, 0), len(joints) - 1)
    out: Weights = [(joints[k], 1.0)]
    if k + 1 < len(joints):
        d = knots[k + 1] - s
        if d < blend:
            out.append((joints[k + 1], 0.5 * (1 - d / blend) ** 1.5))
    if k > 0:
        d = s - knots[k]
        if d < blend:
            out.append((joints[k - 1], 0.5 * (1 - d / blend) ** 1.5))
    total_other = sum(w for _, w in out[1:])
    out[0] = (joints[k], 1.0 - total_other)
    return out


def superellipse(theta: np.ndarray, exponent: float) -> tuple[np.ndarray, np.ndarray]:
    """cos/sin shaped into a rounded box (exponent 2 = ellipse, larger = boxier)."""
    c, s = np.cos(theta), np.sin(theta)
    e = 2.0 / exponent
    return np.sign(c) * np.abs(c) ** e, np.sign(s) * np.abs(s) ** e


def add_tube(mesh: MeshData, rings: Sequence[Ring], around: int, rect: tuple[float, float, float, float],
             exponent: float = 2.0, cap_start: bool = True, cap_end: bool = True) -> None:
    """Sweep rings into a closed tube; u wraps around (seam at theta = 0), v runs along."""
    u0, v0, u1, v1 = rect
    grid = []
    for ring in rings:
        row = []
        for k in range(around + 1):
            theta = 2 * np.pi * k / around
            c, s = superellipse(np.array(theta), exponent)
            pos = ring.center + ring.r1 * float(c) * ring.axis1 + ring.r2 * float(s) * ring.axis2
            w = ring.weights(pos) if callable(ring.weights) else ring.weights
            uv = (u0 + (u1 - u0) * k / around, v0 + (v1 - v0) * ring.v)
            row.append(mesh.add_vertex(pos, uv, w))
        grid.append(row)
    for i in range(len(rings) - 1):
        for k in range(around):
            a, b = grid[i][k], grid[i][k + 1]
            c, d = grid[i + 1][k], grid[i + 1][k + 1]
            mid = 0.5 * (rings[i].center + rings[i + 1].center)
            quad_mid = 0.25 * (mesh.positions[a] + mesh.positions[b] + mesh.positions[c] + mesh.positions[d])
            outward = quad_mid - mid
            mesh.add_triangle(a, b, c, outward)
            mesh.add_triangle(b, d, c, outward)
    for capped, index, other in ((cap_start, 0, 1), (cap_end, len(rings) - 1, len(rings) - 2)):
        if not capped:
            continue
        ring = rings[index]
        outward = unit(ring.center - rings[other].center)
        w = ring.weights(ring.center) if callable(ring.weights) else ring.weights
        centre = mesh.add_vertex(ring.center, (0.5 * (u0 + u1), v0 + (v1 - v0) * ring.v), w)
        row = grid[index]
        for k in range(around):
            mesh.add_triangle(centre, row[k], row[k + 1], outward)


def add_box(mesh: MeshData, corners: np.ndarray, rect: tuple[float, float, float, float],
            weights: Weights) -> None:
    """A hexahedron with flat faces (4 vertices per face); corners indexed by bits x|y<<1|z<<2."""
    faces = [(0, 2, 6, 4), (1, 3, 7, 5), (0, 1, 5, 4), (2, 3, 7, 6), (0, 1, 3, 2), (4, 5, 7, 6)]
    u0, v0, u1, v1 = rect
    centre = corners.mean(axis=0)
    for face in faces:
        idx = [mesh.add_vertex(corners[f], uv, weights)
               for f, uv in zip(face, ((u0, v0), (u1, v0), (u1, v1), (u0, v1)))]
        outward = corners[list(face)].mean(axis=0) - centre
        mesh.add_triangle(idx[0], idx[1], idx[2], outward)
        mesh.add_triangle(idx[0], idx[2], idx[3], outward)


def box_corners(x0: float, x1: float, y_half0: float, y_half1: float,
                z0a: float, z1a: float, z0b: float, z1b: float) -> np.ndarray:
    """Corners of a box along X, tapering from (y_half0, z0a..z1a) at x0 to (y_half1, z0b..z1b) at x1."""
    pts = np.zeros((8, 3))
    for i in range(8):
        xb, yb, zb = i & 1, (i >> 1) & 1, (i >> 2) & 1
        x = x1 if xb else x0
        yh = y_half1 if xb else y_half0
        lo, hi = (z0b, z1b) if xb else (z0a, z1a)
        pts[i] = (x, yh if yb else -yh, hi if zb else lo)
    return pts
