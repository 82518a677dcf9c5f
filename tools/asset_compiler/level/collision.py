"""Collision for the 2.5D play plane: sections of the level at z = 0, and a grid.

Each collision mesh is cut by the plane z = 0 (trimesh's mesh/plane intersection);
the cut's segments are chained into closed polygons (solid cross-sections, turned
counter-clockwise) and open chains (single-sided geometry). A uniform occupancy grid
over the plane marks the cells that any polygon covers or any chain crosses.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

KEY_SCALE = 1e4  # endpoints closer than 0.1 mm are the same point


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
    mesh = trimesh.Trimesh(vertices=positions, faces=faces, process=False)
    lines = trimesh.intersections.mesh_plane(mesh, plane_normal=[0.0, 0.0, 1.0], plane_origin=[0.0, 0.0, z])
    if len(lines) == 0:
        return Section()
    return chain_segments(np.asarray(lines)[:, :, :2])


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
