"""Level geometry from glTF: the project's decoder reads the primitives, the JSON says where they go.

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

from game.assets.level import LevelGeometry
from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.level.gltf import SceneNode, is_glb, read_gltf_file
from tools.asset_compiler.level.gltf_decode import GltfData, decode_mesh, mesh_weights
from tools.asset_compiler.level.mesh import RenderMesh, clean_render_mesh, transform_mesh
from tools.asset_compiler.tangents import vertex_tangents


@dataclass
class SourcePrimitive:
    mesh: RenderMesh  # in the mesh's own frame
    material: int | None


class MeshTable:
    """Every glTF mesh decoded and cleaned once per set of morph weights it is placed with.

    Each mesh is decoded at its default weights up front, so a bad mesh is refused even
    where no node uses it; a node with its own ``weights`` gets its own decode.
    """

    def __init__(self, data: GltfData, warnings: BuildWarnings | None = None) -> None:
        self.data = data
        self.warnings = warnings
        self._decoded: dict[tuple[int, tuple[float, ...]], list[SourcePrimitive]] = {}
        for mesh_index in range(len(data.meshes)):
            self._mesh(mesh_index, mesh_weights(data, mesh_index))

    def _mesh(self, mesh_index: int, weights: tuple[float, ...]) -> list[SourcePrimitive]:
        key = (mesh_index, weights)
        if key not in self._decoded:
            out = []
            for primitive in decode_mesh(self.data, mesh_index, weights, self.warnings):
                mesh = clean_render_mesh(primitive.positions, primitive.faces, primitive.normals, primitive.uvs)
                out.append(SourcePrimitive(mesh, primitive.material))
            self._decoded[key] = out
        return self._decoded[key]

    def for_node(self, node: SceneNode) -> list[SourcePrimitive]:
        """The primitives of the node's mesh, morphed by the node's weights or the mesh's."""
        mesh_index = node.data["mesh"]
        return self._mesh(mesh_index, mesh_weights(self.data, mesh_index, node.data))


def load_primitives(
    path: Path, doc: dict[str, Any], warnings: BuildWarnings | None = None, glb_bin: bytes | None = None
) -> MeshTable:
    """Every mesh of the file decoded (checked first) and cleaned, ready to be placed."""
    if glb_bin is None and is_glb(path):  # a caller that kept the JSON only: read the BIN chunk again
        doc, glb_bin = read_gltf_file(path)
    return MeshTable(GltfData(path, doc, glb_bin), warnings)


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
