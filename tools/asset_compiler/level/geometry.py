"""Level geometry from glTF: trimesh decodes the primitives, the JSON says where they go.

Each placed mesh node belongs either to the static level or to the nearest entity
above it (a door's panel, an elevator's platform): static geometry is put in world
space and merged by material into one batch per material; entity geometry stays in
its entity's frame, one batch per (entity, material), so the game can move it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from game.assets.level import LevelGeometry
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.level.gltf import SceneNode
from tools.asset_compiler.level.mesh import RenderMesh, clean_render_mesh, transform_mesh
from tools.asset_compiler.tangents import vertex_tangents

TRIANGLE_MODES = (4, 5)  # what trimesh turns into Trimesh geometry
TRIMESH_MODES = (0, 1, 4, 5)  # every mode trimesh keeps, in its order


@dataclass
class SourcePrimitive:
    mesh: RenderMesh  # in the mesh's own frame
    material: int | None


def load_primitives(path: Path, doc: dict[str, Any]) -> dict[int, list[SourcePrimitive]]:
    """glTF mesh index -> its triangle primitives, decoded by trimesh and cleaned."""
    try:
        with open(path, "rb") as handle:
            if path.suffix.lower() == ".glb":
                kwargs = trimesh.exchange.gltf.load_glb(handle, merge_primitives=False)
            else:
                resolver = trimesh.resolvers.FilePathResolver(str(path))
                kwargs = trimesh.exchange.gltf.load_gltf(handle, resolver=resolver, merge_primitives=False)
    except SourceError:
        raise
    except Exception as exc:  # trimesh raises many kinds on bad buffers
        raise SourceError(path, None, f"cannot decode glTF geometry: {exc}") from None
    decoded = list(kwargs.get("geometry", {}).values())
    expected = [
        (mi, pi, prim)
        for mi, mesh in enumerate(doc.get("meshes", []))
        for pi, prim in enumerate(mesh.get("primitives", []))
        if prim.get("mode", 4) in TRIMESH_MODES
    ]
    if len(decoded) != len(expected):
        raise SourceError(path, None, f"trimesh decoded {len(decoded)} primitives, the file lists {len(expected)}")
    out: dict[int, list[SourcePrimitive]] = {}
    for (mesh_index, _, prim), geometry in zip(expected, decoded, strict=True):
        if prim.get("mode", 4) not in TRIANGLE_MODES or "faces" not in geometry:
            continue
        faces = np.asarray(geometry["faces"], dtype=np.int64)
        positions = np.asarray(geometry["vertices"], dtype=np.float64)
        normals = geometry.get("vertex_normals")
        visual = geometry.get("visual")
        uv = getattr(visual, "uv", None)
        uvs = None
        if uv is not None and len(uv) == len(positions):
            uvs = np.asarray(uv, dtype=np.float64).copy()
            uvs[:, 1] = 1.0 - uvs[:, 1]  # trimesh flips V; keep glTF's top-left origin
        mesh = clean_render_mesh(positions, faces, None if normals is None else np.asarray(normals, np.float64), uvs)
        material = prim.get("material")
        out.setdefault(mesh_index, []).append(SourcePrimitive(mesh, material if isinstance(material, int) else None))
    return out


@dataclass
class Batch:
    """Merged geometry of one material (and one entity, or the static level)."""

    material: int
    entity: int  # -1: static level geometry
    parts: list[RenderMesh] = field(default_factory=list)


def merge_batches(batches: list[Batch]) -> LevelGeometry:
    """One vertex/index buffer for the level; each batch a contiguous range of both."""
    positions, normals, tangents, uvs, indices, table = [], [], [], [], [], []
    vertex_base = index_base = 0
    for batch in sorted(batches, key=lambda b: (b.entity, b.material)):
        count_v = count_i = 0
        for part in batch.parts:
            if part.empty:
                continue
            positions.append(part.positions)
            normals.append(part.normals)
            # the project's handedness, as for models: cross(N, T) * w points along +v
            tangents.append(vertex_tangents(part.positions, part.normals, part.uvs, part.faces))
            uvs.append(part.uvs)
            indices.append(part.faces.reshape(-1) + count_v)  # relative to the batch
            count_v += len(part.positions)
            count_i += part.faces.size
        if count_i == 0:
            continue
        table.append([index_base, count_i, vertex_base, count_v, batch.material, batch.entity])
        vertex_base += count_v
        index_base += count_i

    def cat(parts: list[np.ndarray], width: int, dtype: str) -> np.ndarray:
        if not parts:
            return np.zeros((0, width), dtype)
        return np.concatenate(parts).astype(dtype)

    return LevelGeometry(
        cat(positions, 3, "<f4"),
        cat(normals, 3, "<f4"),
        cat(tangents, 4, "<f4"),
        cat(uvs, 2, "<f4"),
        np.concatenate(indices).astype("<u4") if indices else np.zeros(0, "<u4"),
        np.asarray(table, dtype="<i4").reshape(-1, 6),
    )


def place(primitive: SourcePrimitive, matrix: np.ndarray) -> RenderMesh:
    return transform_mesh(primitive.mesh, matrix)


def owner_of(node: SceneNode, entity_nodes: dict[tuple[int, ...], int]) -> tuple[int, tuple[int, ...]]:
    """(entity index or -1, that entity's node path) for the nearest entity at or above."""
    for depth in range(len(node.path), 0, -1):
        key = node.path[:depth]
        if key in entity_nodes:
            return entity_nodes[key], key
    return -1, ()


def inherited_flag(node: SceneNode, nodes_by_path: dict[tuple[int, ...], SceneNode], key: str, default: bool) -> bool:
    """A boolean extras flag from the node or its nearest ancestor that sets it."""
    for depth in range(len(node.path), 0, -1):
        extras = nodes_by_path[node.path[:depth]].data.get("extras")
        if isinstance(extras, dict) and key in extras:
            return bool(extras[key])
    return default
