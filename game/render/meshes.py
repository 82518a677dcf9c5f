"""Meshes on the GPU, uploaded straight from numpy (pack mmap views): no per-vertex Python.

Each vertex stream gets its own buffer (positions 3f, normals 3f, tangents 4f, uvs 2f,
and for skinned meshes joints 4u2 / 4u2 4u2 and weights 4f / 4f 4f), so a pack's
contiguous arrays upload with one copy into GL and nothing is interleaved in Python.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import moderngl
import numpy as np


@dataclass(eq=False)
class GpuMesh:
    """Vertex and index buffers of one mesh, plus what the renderer needs to draw it."""

    name: str
    vertex_count: int
    triangle_count: int
    influences: int  # 0 for static meshes, else 4 or 8
    streams: list[tuple[moderngl.Buffer, str, tuple[str, ...]]]
    index_buffer: moderngl.Buffer
    bounds: np.ndarray  # (2, 3) bind-pose AABB
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def skinned(self) -> bool:
        return self.influences > 0

    def release(self) -> None:
        for buf, _, _ in self.streams:
            buf.release()
        self.index_buffer.release()


def _f32(name: str, a: Any, cols: int, count: int) -> np.ndarray:
    arr = np.asarray(a)
    if arr.ndim != 2 or arr.shape != (count, cols):
        raise ValueError(f"mesh {name}: expected shape ({count}, {cols}), got {arr.shape}")
    return np.ascontiguousarray(arr, dtype=np.float32)


def _buffer(ctx: moderngl.Context, data: np.ndarray) -> moderngl.Buffer:
    # GL buffers cannot be empty: an empty mesh (real packs have them) gets a tiny one
    return ctx.buffer(data) if data.nbytes else ctx.buffer(reserve=16)


def upload_arrays(
    ctx: moderngl.Context,
    positions: np.ndarray,
    normals: np.ndarray,
    triangles: np.ndarray,
    tangents: np.ndarray | None = None,
    uvs: np.ndarray | None = None,
    skin_joints: np.ndarray | None = None,
    skin_weights: np.ndarray | None = None,
    name: str = "mesh",
) -> GpuMesh:
    """Upload one mesh; skinned when skin_joints and skin_weights are given (K <= 8)."""
    positions = np.asarray(positions)
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise ValueError(f"mesh {name}: positions must be (V, 3), got {positions.shape}")
    v = len(positions)
    pos = _f32(name, positions, 3, v)
    nrm = _f32(name, normals, 3, v)
    tan = _f32(name, tangents, 4, v) if tangents is not None else np.zeros((v, 4), np.float32)
    uv = _f32(name, uvs, 2, v) if uvs is not None else np.zeros((v, 2), np.float32)
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3:
        raise ValueError(f"mesh {name}: triangles must be (T, 3), got {tri.shape}")
    tri = np.ascontiguousarray(tri, dtype=np.uint32)
    if tri.size and int(tri.max()) >= v:
        raise ValueError(f"mesh {name}: triangle index {int(tri.max())} out of range for {v} vertices")
    streams: list[tuple[moderngl.Buffer, str, tuple[str, ...]]] = [
        (_buffer(ctx, pos), "3f", ("in_position",)),
        (_buffer(ctx, nrm), "3f", ("in_normal",)),
        (_buffer(ctx, tan), "4f", ("in_tangent",)),
        (_buffer(ctx, uv), "2f", ("in_uv",)),
    ]
    influences = 0
    if skin_joints is not None and skin_weights is not None:
        joints = np.asarray(skin_joints)
        weights = np.asarray(skin_weights)
        if joints.shape != weights.shape or joints.ndim != 2 or joints.shape[0] != v:
            raise ValueError(
                f"mesh {name}: skin_joints {joints.shape} and skin_weights {weights.shape} must both be (V, K)"
            )
        k = joints.shape[1]
        if not 1 <= k <= 8:
            raise ValueError(f"mesh {name}: {k} influences per vertex; 1 to 8 supported")
        influences = 4 if k <= 4 else 8
        if k != influences:  # pad to the shader's width (packs store 4 or 8: no copy there)
            joints = np.pad(joints, ((0, 0), (0, influences - k)))
            weights = np.pad(weights, ((0, 0), (0, influences - k)))
        joints = np.ascontiguousarray(joints, dtype=np.uint16)
        weights = np.ascontiguousarray(weights, dtype=np.float32)
        if influences == 4:
            streams.append((_buffer(ctx, joints), "4u2", ("in_joints0",)))
            streams.append((_buffer(ctx, weights), "4f", ("in_weights0",)))
        else:
            streams.append((_buffer(ctx, joints), "4u2 4u2", ("in_joints0", "in_joints1")))
            streams.append((_buffer(ctx, weights), "4f 4f", ("in_weights0", "in_weights1")))
    bounds = np.stack([pos.min(axis=0), pos.max(axis=0)]) if v else np.zeros((2, 3), np.float32)
    index = _buffer(ctx, tri)
    return GpuMesh(name, v, len(tri), influences, streams, index, bounds)


def upload_mesh(ctx: moderngl.Context, mesh: Any) -> GpuMesh:
    """Upload a MeshData-like object (.positions .normals .tangents .uvs .triangles, skin arrays)."""
    return upload_arrays(
        ctx,
        mesh.positions,
        mesh.normals,
        mesh.triangles,
        tangents=getattr(mesh, "tangents", None),
        uvs=getattr(mesh, "uvs", None),
        skin_joints=getattr(mesh, "skin_joints", None),
        skin_weights=getattr(mesh, "skin_weights", None),
        name=getattr(mesh, "name", "mesh"),
    )
