"""Mesh clean-up for level geometry (tangents: tools/asset_compiler/tangents.py).

Render meshes keep their UV seams and hard edges: vertices are welded only where
position (within the weld distance), normal and UV all agree, then duplicate and
zero-area faces and unreferenced vertices are removed, and normals are computed (angle
weighted) where the source had none. Collision meshes are positions only, so close
vertices are merged there with the same explicit threshold, and the plane sections
come out closed. numpy only: these are what MeshLab's filters of the same names do, and
importing pymeshlab took 0.2 s of a 1 KB level's bake (issue 14, "Builds").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tools.asset_compiler.level.settings import WELD_DISTANCE


@dataclass
class RenderMesh:
    positions: np.ndarray  # (n, 3) f8
    normals: np.ndarray  # (n, 3) f8, unit
    uvs: np.ndarray  # (n, 2) f8, glTF convention (origin top-left, v down)
    faces: np.ndarray  # (m, 3) i8

    @property
    def empty(self) -> bool:
        return len(self.faces) == 0


def weld_attributes(
    positions: np.ndarray, normals: np.ndarray | None, uvs: np.ndarray, faces: np.ndarray, weld: float
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray]:
    """Merge vertices that agree in position (to ``weld``), normal and UV."""
    key_parts = [np.rint(positions / weld)]
    if normals is not None:
        key_parts.append(np.rint(normals * 1e4))
    key_parts.append(np.rint(uvs * 1e5))
    keys = np.concatenate(key_parts, axis=1).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # keep the source's vertex order
    remap = np.empty_like(order)
    remap[order] = np.arange(len(order))
    keep = first[order]
    new_faces = remap[inverse.reshape(-1)][faces]
    out_normals = normals[keep] if normals is not None else None
    return positions[keep], out_normals, uvs[keep], new_faces


def clean_render_mesh(
    positions: np.ndarray,
    faces: np.ndarray,
    normals: np.ndarray | None,
    uvs: np.ndarray | None,
    weld: float = WELD_DISTANCE,
) -> RenderMesh:
    """Weld, drop duplicate/degenerate faces and unused vertices, fill in missing normals."""
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if uvs is None:
        uvs = np.zeros((len(positions), 2))
    has_normals = normals is not None and len(normals) == len(positions)
    positions, normals, uvs, faces = weld_attributes(
        positions, np.asarray(normals, np.float64) if has_normals else None, np.asarray(uvs, np.float64), faces, weld
    )
    faces = drop_bad_faces(positions, faces)
    kept, faces = drop_unreferenced(len(positions), faces)
    positions, uvs = positions[kept], uvs[kept]
    n = normals[kept] if has_normals and normals is not None else angle_weighted_normals(positions, faces)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 1e-12, n / np.maximum(length, 1e-12), [0.0, 1.0, 0.0])
    return RenderMesh(positions, n, uvs, faces)


def clean_collision_mesh(
    positions: np.ndarray, faces: np.ndarray, weld: float = WELD_DISTANCE
) -> tuple[np.ndarray, np.ndarray]:
    """Positions only: merge close vertices (explicit threshold), drop bad faces."""
    positions = np.asarray(positions, np.float64).reshape(-1, 3)
    faces = np.asarray(faces, np.int64).reshape(-1, 3)
    representative = merge_close_vertices(positions, weld)
    faces = drop_bad_faces(positions, representative[faces])
    kept, faces = drop_unreferenced(len(positions), faces)
    return positions[kept], faces


def drop_bad_faces(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The faces without the zero-area ones (a repeated vertex, or three in a line) and
    without repeats of a face already kept (the same three vertices, in any order)."""
    if len(faces) == 0:
        return faces.reshape(0, 3)
    a, b, c = (positions[faces[:, i]] for i in range(3))
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    faces = faces[area > 0.0]
    _, first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
    return faces[np.sort(first)]


def drop_unreferenced(count: int, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(indices of the vertices some face uses, in their order; the faces renumbered to them)."""
    used = np.zeros(count, bool)
    used[faces.reshape(-1)] = True
    kept = np.flatnonzero(used)
    remap = np.full(count, -1, np.int64)
    remap[kept] = np.arange(len(kept))
    return kept, remap[faces].reshape(-1, 3)


def angle_weighted_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Vertex normals: each face's unit normal weighted by its corner's angle (unnormalized)."""
    out = np.zeros_like(positions)
    if len(faces) == 0:
        return out
    corners = positions[faces]  # (m, 3 corners, xyz)
    face_normal = _unit(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))
    for i in range(3):
        e1 = _unit(corners[:, (i + 1) % 3] - corners[:, i])
        e2 = _unit(corners[:, (i + 2) % 3] - corners[:, i])
        angle = np.arccos(np.clip(np.einsum("ij,ij->i", e1, e2), -1.0, 1.0))
        np.add.at(out, faces[:, i], face_normal * angle[:, None])
    return out


def merge_close_vertices(positions: np.ndarray, radius: float) -> np.ndarray:
    """For each vertex, the vertex it merges into (itself if none), as MeshLab's "merge close
    vertices" does. Neighbours are found in a grid of ``radius`` cells, so it is linear in
    the vertex count, with no spatial library."""
    n = len(positions)
    label = np.arange(n)
    if n < 2 or not radius > 0:
        return label
    cells = np.floor(positions / radius).astype(np.int64)
    cells -= cells.min(axis=0)
    span = cells.max(axis=0) + 3
    if float(np.prod(span.astype(np.float64))) >= 2.0**62:  # coordinates too far apart to key: no merging
        return label
    key = (cells[:, 0] * span[1] + cells[:, 1]) * span[2] + cells[:, 2]
    order = np.argsort(key, kind="stable")
    cell_keys, cell_start, cell_count = np.unique(key[order], return_index=True, return_counts=True)
    pairs_i, pairs_j = [], []
    # the cell itself and half of its 26 neighbours: each pair of cells is looked at once
    offsets = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)][13:]
    for dx, dy, dz in offsets:
        other = key + (dx * span[1] + dy) * span[2] + dz
        at = np.minimum(np.searchsorted(cell_keys, other), len(cell_keys) - 1)
        found = cell_keys[at] == other
        counts = np.where(found, cell_count[at], 0)
        if not counts.any():
            continue
        ends = np.cumsum(counts)
        i = np.repeat(np.arange(n), counts)
        j = order[np.repeat(cell_start[at], counts) + np.arange(ends[-1]) - np.repeat(ends - counts, counts)]
        close = np.linalg.norm(positions[i] - positions[j], axis=1) <= radius
        if (dx, dy, dz) == (0, 0, 0):
            close &= i < j
        pairs_i.append(i[close])
        pairs_j.append(j[close])
    i, j = (np.concatenate(pairs_i), np.concatenate(pairs_j)) if pairs_i else (label[:0], label[:0])
    # MeshLab's rule, in vertex order: a vertex still standing takes every standing vertex
    # within the radius (not transitively: a chain of close points is not one point)
    if len(i) == 0:
        return label
    a, b = np.concatenate([i, j]), np.concatenate([j, i])
    by_first = np.argsort(a, kind="stable")
    a, b = a[by_first], b[by_first]
    centres, starts = np.unique(a, return_index=True)
    ends = np.append(starts[1:], len(a))
    standing = np.ones(n, bool)
    for centre, start, end in zip(centres.tolist(), starts.tolist(), ends.tolist(), strict=True):
        if standing[centre]:
            near = b[start:end]
            near = near[standing[near]]
            label[near] = centre
            standing[near] = False
    return label


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return v / np.maximum(length, 1e-20)


def transform_mesh(mesh: RenderMesh, matrix: np.ndarray) -> RenderMesh:
    """Apply a 4x4 (normals by the inverse transpose; winding kept right when mirrored).

    A transform that flattens the mesh (a zero scale: a common way to hide an object)
    leaves no surface: the result is empty, not a singular-matrix error."""
    det = float(np.linalg.det(matrix[:3, :3]))
    if not np.isfinite(det) or abs(det) < 1e-18:
        return RenderMesh(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 2)), np.zeros((0, 3), np.int64))
    positions = mesh.positions @ matrix[:3, :3].T + matrix[:3, 3]
    normal_matrix = np.linalg.inv(matrix[:3, :3]).T
    normals = _unit(mesh.normals @ normal_matrix.T)
    faces = mesh.faces
    if np.linalg.det(matrix[:3, :3]) < 0:
        faces = faces[:, ::-1]
    return RenderMesh(positions, normals, mesh.uvs, faces)
