"""Mesh clean-up for level geometry (tangents: tools/asset_compiler/tangents.py).

Render meshes keep their UV seams and hard edges: vertices are welded only where
position (within the weld distance), normal and UV all agree, then pymeshlab removes
duplicate and zero-area faces and unreferenced vertices, and computes normals where
the source had none. Collision meshes are positions only, so pymeshlab merges close
vertices there with the same explicit threshold (its default, 1% of the bounding
box, would swallow thin geometry) and the plane sections come out closed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymeshlab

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
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if uvs is None:
        uvs = np.zeros((len(positions), 2))
    has_normals = normals is not None and len(normals) == len(positions)
    positions, normals, uvs, faces = weld_attributes(
        positions, np.asarray(normals, np.float64) if has_normals else None, np.asarray(uvs, np.float64), faces, weld
    )
    mesh = pymeshlab.Mesh(
        vertex_matrix=positions,
        face_matrix=faces.astype(np.int32),
        v_normals_matrix=normals if has_normals else np.zeros((0, 3)),
        v_tex_coords_matrix=uvs,
        v_scalar_array=np.arange(len(positions), dtype=np.float64),  # which source vertex each one is
    )
    ms = pymeshlab.MeshSet()
    ms.add_mesh(mesh)
    ms.meshing_remove_duplicate_faces()
    ms.meshing_remove_null_faces()
    ms.meshing_remove_unreferenced_vertices()
    if not has_normals:
        ms.compute_normal_per_vertex(weightmode="By Angle")
    out = ms.current_mesh()
    # pymeshlab's Mesh() recomputes vertex normals from the faces: take the file's back
    kept = np.rint(out.vertex_scalar_array()).astype(np.int64)
    n = normals[kept] if has_normals and normals is not None else out.vertex_normal_matrix()
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 1e-12, n / np.maximum(length, 1e-12), [0.0, 1.0, 0.0])
    return RenderMesh(
        out.vertex_matrix().copy(), n, out.vertex_tex_coord_matrix().copy(), out.face_matrix().astype(np.int64)
    )


def clean_collision_mesh(
    positions: np.ndarray, faces: np.ndarray, weld: float = WELD_DISTANCE
) -> tuple[np.ndarray, np.ndarray]:
    """Positions only: merge close vertices (explicit threshold), drop bad faces."""
    ms = pymeshlab.MeshSet()
    ms.add_mesh(
        pymeshlab.Mesh(
            vertex_matrix=np.asarray(positions, np.float64), face_matrix=np.asarray(faces, np.int32).reshape(-1, 3)
        )
    )
    ms.meshing_merge_close_vertices(threshold=pymeshlab.PureValue(weld))
    ms.meshing_remove_duplicate_faces()
    ms.meshing_remove_null_faces()
    ms.meshing_remove_unreferenced_vertices()
    out = ms.current_mesh()
    return out.vertex_matrix().copy(), out.face_matrix().astype(np.int64)


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return v / np.maximum(length, 1e-20)


def transform_mesh(mesh: RenderMesh, matrix: np.ndarray) -> RenderMesh:
    """Apply a 4x4 (normals by the inverse transpose; winding kept right when mirrored)."""
    positions = mesh.positions @ matrix[:3, :3].T + matrix[:3, 3]
    normal_matrix = np.linalg.inv(matrix[:3, :3]).T
    normals = _unit(mesh.normals @ normal_matrix.T)
    faces = mesh.faces
    if np.linalg.det(matrix[:3, :3]) < 0:
        faces = faces[:, ::-1]
    return RenderMesh(positions, normals, mesh.uvs, faces)
