"""Collision for the 2.5D play plane: sections of the level at z = 0, and a grid.

Each collision mesh is cut by the plane z = 0 (:func:`mesh_plane`, numpy: the cases
and tolerances of trimesh's mesh/plane intersection, without importing trimesh and its
scipy and networkx, a second and a half of every level bake's start-up); the cut's
segments are chained into closed polygons (solid cross-sections, turned
counter-clockwise) and open chains (single-sided geometry). A uniform occupancy grid
over the plane marks the cells that any polygon covers or any chain crosses.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

KEY_SCALE = 1e4  # endpoints closer than 0.1 mm are the same point
ON_PLANE = 1e-8  # a vertex this close to the plane is on it (trimesh's tol.merge)
PARALLEL = 1e-12  # an edge whose direction has less z than this does not cross (trimesh's tol.zero)


@dataclass
class Section:
    polygons: list[np.ndarray] = field(default_factory=list)  # (k, 2) closed, CCW
    chains: list[np.ndarray] = field(default_factory=list)  # (k, 2) open polylines

    def extend(self, other: Section) -> None:
        self.polygons.extend(other.polygons)
        self.chains.extend(other.chains)

    def segments(self) -> np.ndarray:
        """Every edge as (s, 2, 2): polygons closed, chains as they run."""
        parts = [np.stack([p, np.roll(p, -1, axis=0)], axis=1) for p in self.polygons]
        parts += [np.stack([c[:-1], c[1:]], axis=1) for c in self.chains if len(c) > 1]
        return np.concatenate(parts).astype(np.float32) if parts else np.zeros((0, 2, 2), np.float32)


def section_at_plane(positions: np.ndarray, faces: np.ndarray, z: float = 0.0) -> Section:
    """The cut of one mesh by the plane at depth ``z``, chained into loops and chains."""
    if len(faces) == 0:
        return Section()
    lines = mesh_plane(positions, faces, z)
    if len(lines) == 0:
        return Section()
    return chain_segments(lines[:, :, :2])


def _cross_edges(positions: np.ndarray, a: np.ndarray, b: np.ndarray, z: float) -> tuple[np.ndarray, np.ndarray]:
    """Where the lines through edges a -> b (vertex indices) meet the plane, for every edge,
    and which edges do (those not parallel to it); as trimesh computes it."""
    start = positions[a]
    delta = positions[b] - start
    length = np.linalg.norm(delta, axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        direction = np.where(length > 0, delta / length, 0.0)
        slope = direction[:, 2]
        valid = np.abs(slope) > PARALLEL
        t = np.where(valid, (z - start[:, 2]) / slope, 0.0)
    return start + t[:, None] * direction, valid


def mesh_plane(positions: np.ndarray, faces: np.ndarray, z: float = 0.0) -> np.ndarray:
    """The (m, 2, 3) segments where the triangles cross the plane at depth ``z``.

    Per triangle, by the sides of the plane its vertices lie on (within ON_PLANE):
    one vertex alone on one side gives the segment between its two edges' crossings;
    one vertex on the plane and the others on either side, that vertex and the
    opposite edge's crossing; an edge on the plane with the third vertex above (only
    above, so a face lying on the plane is not cut twice), that edge.
    """
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    dots = positions[:, 2] - z
    side = np.zeros(len(positions), dtype=np.int8)
    side[dots < -ON_PLANE] = -1
    side[dots > ON_PLANE] = 1
    signs = side[faces]
    ordered = np.sort(signs, axis=1)
    negative, zero, positive = (ordered == -1).sum(axis=1), (ordered == 0).sum(axis=1), (ordered == 1).sum(axis=1)
    parts = []

    basic = (zero == 0) & (negative > 0) & (positive > 0)  # one vertex alone on its side
    if basic.any():
        s, f = signs[basic], faces[basic]
        alone = np.where(s.sum(axis=1, keepdims=True) > 0, s == -1, s == 1)  # the vertex of the minority side
        first = np.argmax(alone, axis=1)
        rows = np.arange(len(f))
        apex, after, before = f[rows, first], f[rows, (first + 1) % 3], f[rows, (first + 2) % 3]
        a, valid_a = _cross_edges(positions, apex, after, z)
        b, valid_b = _cross_edges(positions, apex, before, z)
        valid = valid_a & valid_b
        parts.append(np.stack([a[valid], b[valid]], axis=1))

    one_vertex = (zero == 1) & (negative == 1) & (positive == 1)
    if one_vertex.any():
        s, f = signs[one_vertex], faces[one_vertex]
        on = f[s == 0]
        through = f[s != 0].reshape(-1, 2)
        point, valid = _cross_edges(positions, through[:, 0], through[:, 1], z)
        parts.append(np.stack([positions[on[valid]], point[valid]], axis=1))

    one_edge = (zero == 2) & (positive == 1)
    if one_edge.any():
        s, f = signs[one_edge], faces[one_edge]
        parts.append(positions[f[s == 0].reshape(-1, 2)])

    return np.concatenate(parts) if parts else np.zeros((0, 2, 3))


def chain_segments(segments: np.ndarray) -> Section:
    """Join (s, 2, 2) segments that share endpoints into polylines; closed ones are polygons."""
    keys = np.rint(segments.reshape(-1, 2) * KEY_SCALE).astype(np.int64)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    points = unique.astype(np.float64) / KEY_SCALE
    edges = inverse.reshape(-1, 2)
    edges = edges[edges[:, 0] != edges[:, 1]]
    if len(edges) == 0:
        return Section()
    edges = np.unique(np.sort(edges, axis=1), axis=0)  # one copy of each edge
    neighbours: dict[int, list[int]] = {}
    for a, b in edges.tolist():
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    used: set[tuple[int, int]] = set()

    def walk(start: int, first: int) -> list[int]:
        path = [start, first]
        used.add((min(start, first), max(start, first)))
        while True:
            here, before = path[-1], path[-2]
            nxt = [n for n in neighbours[here] if n != before and (min(here, n), max(here, n)) not in used]
            if not nxt:
                return path
            step = min(nxt)
            used.add((min(here, step), max(here, step)))
            path.append(step)
            if step == path[0]:
                return path

    section = Section()
    # open chains first: they start at the points with an odd number of edges
    for start in sorted(v for v, ns in neighbours.items() if len(ns) % 2 == 1):
        for first in sorted(neighbours[start]):
            if (min(start, first), max(start, first)) not in used:
                path = walk(start, first)
                section.chains.append(points[path])
    for start in sorted(neighbours):
        for first in sorted(neighbours[start]):
            if (min(start, first), max(start, first)) in used:
                continue
            path = walk(start, first)
            if path[-1] == path[0] and len(path) > 3:
                loop = points[path[:-1]]
                if signed_area(loop) < 0:
                    loop = loop[::-1]
                section.polygons.append(loop)
            else:
                section.chains.append(points[path])
    return section


def signed_area(loop: np.ndarray) -> float:
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def points_in_polygon(points: np.ndarray, loop: np.ndarray) -> np.ndarray:
    """Even-odd test of (n, 2) points against one closed loop."""
    x, y = points[:, 0:1], points[:, 1:2]
    ax, ay = loop[:, 0][None, :], loop[:, 1][None, :]
    bx, by = np.roll(loop[:, 0], -1)[None, :], np.roll(loop[:, 1], -1)[None, :]
    crosses = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        at_x = ax + (y - ay) * (bx - ax) / (by - ay)
    return (np.count_nonzero(crosses & (x < at_x), axis=1) % 2) == 1


@dataclass
class Grid:
    origin: tuple[float, float]
    cell: float
    occupancy: np.ndarray  # (rows, cols) u1; row 0 is the bottom (lowest y)


def occupancy_grid(section: Section, cell: float, margin: float = 1.0, samples: int = 3) -> Grid:
    """Mark cells that a polygon covers (at any of samples^2 points) or a chain crosses."""
    segments = section.segments()
    if len(segments) == 0:
        return Grid((0.0, 0.0), cell, np.zeros((1, 1), np.uint8))
    flat = segments.reshape(-1, 2).astype(np.float64)
    low = np.floor((flat.min(axis=0) - margin) / cell) * cell
    high = np.ceil((flat.max(axis=0) + margin) / cell) * cell
    cols, rows = np.maximum(np.rint((high - low) / cell).astype(int), 1)
    offsets = (np.arange(samples) + 0.5) / samples
    cx = low[0] + (np.arange(cols)[:, None] + offsets[None, :]).reshape(-1) * cell
    cy = low[1] + (np.arange(rows)[:, None] + offsets[None, :]).reshape(-1) * cell
    gx, gy = np.meshgrid(cx, cy)  # (rows*s, cols*s)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    inside = np.zeros(len(pts), bool)
    for loop in section.polygons:
        lo, hi = loop.min(axis=0), loop.max(axis=0)
        near = np.all((pts >= lo) & (pts <= hi), axis=1)
        if near.any():
            inside[near] |= points_in_polygon(pts[near], loop)
    fine = inside.reshape(rows * samples, cols * samples)
    grid = np.asarray(fine.reshape(rows, samples, cols, samples).any(axis=(1, 3)))  # an array, for the type checker
    for chain in section.chains:
        for a, b in zip(chain[:-1], chain[1:], strict=False):
            steps = max(2, int(np.ceil(np.linalg.norm(b - a) / (cell * 0.25))) + 1)
            t = np.linspace(0.0, 1.0, steps)[:, None]
            p = a[None, :] * (1 - t) + b[None, :] * t
            ij = np.floor((p - low) / cell).astype(int)
            ok = (ij[:, 0] >= 0) & (ij[:, 0] < cols) & (ij[:, 1] >= 0) & (ij[:, 1] < rows)
            grid[ij[ok, 1], ij[ok, 0]] = True
    return Grid((float(low[0]), float(low[1])), cell, grid.astype(np.uint8))
