"""The level bake: a glTF level -> (meta, arrays) for its pack (layout: game.assets.level).

glTF is already Y up in metres, the game's frame, so no axis change is applied. The
steps (docs/levels.md): read the scene (gltf), decode and clean the geometry (geometry,
mesh), tangents (tools/asset_compiler/tangents.py), merge batches by material, cut the
collision at the play plane (collision), check entities (entities).
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np

from game.assets.level import MATERIAL_DEFAULTS, Collision, level_pack
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob
from tools.asset_compiler.level import gltf as level_gltf
from tools.asset_compiler.level.collision import Section, occupancy_grid, section_at_plane
from tools.asset_compiler.level.entities import check_level as check_level_rules
from tools.asset_compiler.level.entities import entity_from_extras
from tools.asset_compiler.level.geometry import Batch, inherited_flag, load_primitives, merge_batches, owner_of, place
from tools.asset_compiler.level.mesh import clean_collision_mesh
from tools.asset_compiler.level.settings import DEFAULT_SETTINGS
from tools.asset_compiler.sources import IMAGE_SUFFIXES, output_for_image

rounded = level_gltf.rounded


class _Textures:
    """Image index -> texture pack name, with the error for a missing file."""

    def __init__(self, path: Path, doc: dict[str, Any], src_root: Path, warnings: BuildWarnings, folder: Path) -> None:
        self.path, self.doc, self.src_root, self.warnings, self.folder = path, doc, src_root, warnings, folder
        self.used: set[str] = set()

    def pack_for(self, texture_ref: Any, node: str, material: str) -> str | None:
        if not isinstance(texture_ref, dict):
            return None
        textures = self.doc.get("textures", [])
        textures = textures if isinstance(textures, list) else []
        index = texture_ref.get("index")
        if not level_gltf.is_index(index, textures) or not isinstance(textures[index], dict):
            raise SourceError(self.path, None, f"node {node}: material {material}: texture {index!r} does not exist")
        source = textures[index].get("source")
        images = self.doc.get("images", [])
        if not level_gltf.is_index(source, images if isinstance(images, list) else []):
            raise SourceError(self.path, None, f"node {node}: material {material}: texture {index} has no image")
        image = level_gltf.image_file(self.path, self.doc, source, self.src_root)
        if image is None:
            self.warnings.warn(
                self.path, None, f"material {material}: image {source} is embedded; put it in a file to bake it"
            )
            return None
        if not image.is_file():
            raise SourceError(
                self.path, None, f"node {node}: material {material}: missing texture {images[source].get('uri')!r}"
            )
        if image.suffix.lower() not in IMAGE_SUFFIXES:
            raise SourceError(
                self.path, None, f"node {node}: material {material}: texture {image.name} is not PNG, TGA or JPEG"
            )
        output = output_for_image(self.src_root, image, self.folder)
        if output is None:
            raise SourceError(
                self.path,
                None,
                f"node {node}: material {material}: texture "
                f"{image.name} is neither in textures/ nor "
                "in the level's folder",
            )
        self.used.add(output)
        return output


def material_entry(doc: dict[str, Any], index: int | None, textures: _Textures, node: str) -> dict[str, Any]:
    """What the renderer needs of a glTF material (index None: the glTF default)."""
    if index is None:
        return {"name": "default", **copy.deepcopy(MATERIAL_DEFAULTS)}
    materials = doc.get("materials", [])
    if not isinstance(materials, list) or not 0 <= index < len(materials) or not isinstance(materials[index], dict):
        raise SourceError(textures.path, None, f"node {node}: material {index} does not exist")
    m = materials[index]
    name = m.get("name", f"material_{index}")
    name = name[: level_gltf.MAX_NAME] if isinstance(name, str) else f"material_{index}"
    f = level_gltf.Fields(textures.path, f"material {name}")
    pbr = f.obj(m.get("pbrMetallicRoughness"), "pbrMetallicRoughness", {})
    normal = m.get("normalTexture")
    double_sided = m.get("doubleSided", False)
    if not isinstance(double_sided, bool):
        raise f.fail("doubleSided", "must be true or false")
    return {
        "name": name,
        "base_color": f.numbers(pbr.get("baseColorFactor", [1.0, 1.0, 1.0, 1.0]), "baseColorFactor", 4, 0.0, 1.0),
        "base_color_texture": textures.pack_for(pbr.get("baseColorTexture"), node, name),
        "normal_texture": textures.pack_for(normal, node, name),
        "normal_scale": f.number(normal.get("scale", 1.0), "normalTexture.scale", -1e6, 1e6)
        if isinstance(normal, dict)
        else 1.0,
        "metallic": f.number(pbr.get("metallicFactor", 1.0), "metallicFactor", 0.0, 1.0),
        "roughness": f.number(pbr.get("roughnessFactor", 1.0), "roughnessFactor", 0.0, 1.0),
        "emissive": f.numbers(m.get("emissiveFactor", [0.0, 0.0, 0.0]), "emissiveFactor", 3, 0.0, 1e6),
        "double_sided": double_sided,
        "alpha_mode": f.choice(m.get("alphaMode", "OPAQUE"), "alphaMode", ("OPAQUE", "MASK", "BLEND")),
        "alpha_cutoff": f.number(m.get("alphaCutoff", 0.5), "alphaCutoff", 0.0, 1e6),
    }


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    """The registry's entry point: the job's glTF file (its first input) and settings."""
    path = Path(job.inputs[0])
    settings = {**DEFAULT_SETTINGS, **job.settings}
    if path.suffix.lower() == ".blend":
        from tools.asset_compiler.level.blend import bake_blend

        return bake_blend(path, warnings, name=job.name, settings=settings)
    return bake_file(path, warnings, name=job.name, settings=settings, check_level=True)


def bake_file(
    path: Path,
    warnings: BuildWarnings,
    name: str | None = None,
    settings: dict[str, Any] | None = None,
    check_level: bool = False,
    folder: Path | None = None,
) -> BakeResult:
    """Bake one glTF file (any location: textures are named relative to its folders).

    ``check_level``: apply the level-wide rules (one player start, ...) that a build
    needs but a third-party test scene does not meet. ``folder``: the level folder the
    file stands for (default: its own), for a glTF exported elsewhere from a .blend.
    """
    settings = {**DEFAULT_SETTINGS, **(settings or {})}
    path = Path(path)
    folder = Path(folder) if folder is not None else path.parent
    src_root = folder.parent.parent
    doc, glb_bin = level_gltf.read_gltf_file(path)
    placed = level_gltf.scene_nodes(path, doc)
    by_path = {node.path: node for node in placed}
    textures = _Textures(path, doc, src_root, warnings, folder)

    entities: list[dict[str, Any]] = []
    entity_nodes: dict[tuple[int, ...], int] = {}
    for node in placed:
        entity = entity_from_extras(str(path), node.name, node.data.get("extras"))
        if entity is None:
            continue
        t, q, s = level_gltf.decompose(node.world)
        entity.update(name=node.name, position=rounded(t), rotation=rounded(q), scale=rounded(s), bounds=None)
        entity_nodes[node.path] = len(entities)
        entities.append(entity)

    meshes = load_primitives(path, doc, warnings, glb_bin)
    materials: list[dict[str, Any]] = []
    material_slot: dict[int | None, int] = {}
    batches: dict[tuple[int, int], Batch] = {}
    collision = Section()
    plane_z = float(settings["plane_z"])
    weld = float(settings["weld"])
    for node in placed:
        mesh_index = node.data.get("mesh")
        if mesh_index is None:
            continue
        if not isinstance(mesh_index, int) or not 0 <= mesh_index < len(doc.get("meshes", [])):
            raise SourceError(path, None, f"node {node.name}: mesh {mesh_index!r} does not exist")
        owner, owner_path = owner_of(node, entity_nodes)
        if owner >= 0 and abs(np.linalg.det(by_path[owner_path].world[:3, :3])) < 1e-18:
            raise SourceError(path, None, f"node {by_path[owner_path].name}: an entity's transform must not flatten it")
        matrix = node.world if owner < 0 else np.linalg.inv(by_path[owner_path].world) @ node.world
        visible = inherited_flag(node, by_path, "visible", True)
        solid = owner < 0 and inherited_flag(node, by_path, "collision", True)
        collide_parts = []
        for primitive in meshes.for_node(node):
            placed_mesh = place(primitive, matrix)
            if placed_mesh.empty:
                continue
            if visible:
                if primitive.material not in material_slot:
                    material_slot[primitive.material] = len(materials)
                    materials.append(material_entry(doc, primitive.material, textures, node.name))
                slot = material_slot[primitive.material]
                batches.setdefault((owner, slot), Batch(slot, owner)).parts.append(placed_mesh)
            if solid:
                collide_parts.append(placed_mesh)
            if owner >= 0:
                _grow_bounds(entities[owner], placed_mesh.positions)
        if collide_parts:
            positions = np.concatenate([p.positions for p in collide_parts])
            offsets = np.cumsum([0] + [len(p.positions) for p in collide_parts[:-1]])
            faces = np.concatenate([p.faces + o for p, o in zip(collide_parts, offsets, strict=True)])
            positions, faces = clean_collision_mesh(positions, faces, weld)
            collision.extend(section_at_plane(positions, faces, plane_z))

    if check_level:
        check_level_rules(str(path), entities, bool(collision.polygons or collision.chains))
    geometry = merge_batches(list(batches.values()))
    for what, array in (("vertex positions", geometry.positions), ("collision", collision.segments())):
        if len(array) and (not np.isfinite(array).all() or np.abs(array).max() > level_gltf.MAX_COORDINATE):
            raise SourceError(path, None, f"{what} out of range (over {level_gltf.MAX_COORDINATE:g} m, or not finite)")
    for what, array in (("normals", geometry.normals), ("tangents", geometry.tangents), ("uvs", geometry.uvs)):
        if len(array) and not np.isfinite(array).all():
            raise SourceError(path, None, f"{what} are not finite numbers")
    grid = occupancy_grid(collision, float(settings["cell"]))
    lights = level_gltf.lights(path, doc, placed)
    cameras = level_gltf.cameras(path, doc, placed)
    bounds = (
        [rounded(geometry.positions.min(axis=0)), rounded(geometry.positions.max(axis=0))]
        if len(geometry.positions)
        else None
    )
    return level_pack(
        name=name or folder.name,
        source=path.name,
        materials=materials,
        textures=sorted(textures.used),
        lights=lights,
        cameras=cameras,
        entities=entities,
        bounds=bounds,
        geometry=geometry,
        collision=Collision(
            plane_z=plane_z,
            segments=collision.segments(),
            polygons=tuple(collision.polygons),
            chains=tuple(collision.chains),
            grid=grid.occupancy,
            grid_origin=rounded(grid.origin),
            cell=float(settings["cell"]),
        ),
        weld=weld,
    )


def _grow_bounds(entity: dict[str, Any], positions: np.ndarray) -> None:
    low, high = positions.min(axis=0), positions.max(axis=0)
    if entity["bounds"] is not None:
        low = np.minimum(low, entity["bounds"][0])
        high = np.maximum(high, entity["bounds"][1])
    entity["bounds"] = [rounded(low), rounded(high)]
