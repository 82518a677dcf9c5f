"""Level packs (``kind: "level"``): the section names, the metadata, the writer and the reader.

The layout is docs/levels.md, "The level pack". The compiler's level bake (glTF ->
cleaned, batched geometry and the play-plane collision) lays its results out with
:func:`level_pack`; :func:`load_level` maps the pack once and hands out views: the
geometry batches (zero-copy slices of one vertex and one index buffer), materials
naming their texture packs, lights, cameras, entities and the collision (segments,
closed polygons, open chains, the grid). Every range is checked before it is used.
The level's frame is the game's: x right, y up, metres; play happens at z = 0.
"""

from __future__ import annotations

import math
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from game.assets.limits import MAX_CELL_COUNT, MAX_PROPERTY  # the one table of limits (docs/limits.md)
from game.assets.names import check_pack_name
from game.assets.pack import Pack, PackError, open_pack
from game.assets.schema import Fields

KIND = "level"
VERTEX_POSITION = "vertex.position"
VERTEX_NORMAL = "vertex.normal"
VERTEX_TANGENT = "vertex.tangent"
VERTEX_UV = "vertex.uv"
INDEX = "index"
BATCHES = "batches"
COLLISION_SEGMENTS = "collision.segments"
COLLISION_POLYGON_POINTS = "collision.polygon_points"
COLLISION_POLYGON_RANGES = "collision.polygon_ranges"
COLLISION_CHAIN_POINTS = "collision.chain_points"
COLLISION_CHAIN_RANGES = "collision.chain_ranges"
COLLISION_GRID = "collision.grid"
LEVEL_SECTIONS = (
    VERTEX_POSITION,
    VERTEX_NORMAL,
    VERTEX_TANGENT,
    VERTEX_UV,
    INDEX,
    BATCHES,
    COLLISION_SEGMENTS,
    COLLISION_POLYGON_POINTS,
    COLLISION_POLYGON_RANGES,
    COLLISION_CHAIN_POINTS,
    COLLISION_CHAIN_RANGES,
    COLLISION_GRID,
)
# a row of the ``batches`` section
BATCH_COLUMNS = ("first_index", "index_count", "first_vertex", "vertex_count", "material", "entity")


@dataclass
class LevelGeometry:
    """Every batch's vertices and indices, batch after batch, as the pack stores them."""

    positions: np.ndarray  # (n, 3) f4
    normals: np.ndarray  # (n, 3) f4
    tangents: np.ndarray  # (n, 4) f4, w: bitangent = cross(N, T) * w along +v
    uvs: np.ndarray  # (n, 2) f4, origin top-left
    indices: np.ndarray  # (m * 3,) u4, each batch's relative to its first vertex
    batches: np.ndarray  # (b, 6) i4: BATCH_COLUMNS; entity -1 is static level geometry


@dataclass(frozen=True)
class GeometryBatch:
    """One draw call: a material's triangles, static (entity -1) or an entity's own."""

    material: int
    entity: int
    positions: np.ndarray  # (n, 3) f4
    normals: np.ndarray  # (n, 3) f4
    tangents: np.ndarray  # (n, 4) f4; bitangent = cross(N, T) * w points along +v (down)
    uvs: np.ndarray  # (n, 2) f4, origin top-left (glTF)
    indices: np.ndarray  # (m,) u4, relative to this batch's first vertex

    @property
    def triangle_count(self) -> int:
        return len(self.indices) // 3


@dataclass(frozen=True)
class Entity:
    type: str
    name: str
    position: tuple[float, float, float]
    rotation: tuple[float, float, float, float]  # quaternion x, y, z, w
    scale: tuple[float, float, float]
    properties: dict[str, Any]
    bounds: tuple[tuple[float, ...], tuple[float, ...]] | None  # local AABB of its mesh


@dataclass(frozen=True)
class Collision:
    plane_z: float
    segments: np.ndarray  # (s, 2, 2) every edge of the section
    polygons: tuple[np.ndarray, ...]  # closed loops (k, 2), counter-clockwise = solid
    chains: tuple[np.ndarray, ...]  # open polylines (k, 2)
    grid: np.ndarray  # (rows, cols) u1, row 0 at the lowest y
    grid_origin: tuple[float, float]
    cell: float

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the grid cell holding world point (x, y)."""
        return (
            int(np.floor((y - self.grid_origin[1]) / self.cell)),
            int(np.floor((x - self.grid_origin[0]) / self.cell)),
        )

    def solid_at(self, x: float, y: float) -> bool:
        row, col = self.cell_of(x, y)
        rows, cols = self.grid.shape
        return 0 <= row < rows and 0 <= col < cols and bool(self.grid[row, col])


@dataclass
class Level:
    name: str
    path: Path
    meta: dict[str, Any]
    materials: list[dict[str, Any]]
    textures: list[str]  # texture pack paths relative to the asset root
    batches: list[GeometryBatch]
    lights: list[dict[str, Any]]
    cameras: list[dict[str, Any]]
    entities: list[Entity]
    collision: Collision
    pack: Pack

    def entities_of(self, kind: str) -> list[Entity]:
        return [e for e in self.entities if e.type == kind]

    def static_batches(self) -> list[GeometryBatch]:
        return [b for b in self.batches if b.entity < 0]

    def close(self) -> None:
        self.pack.close()


# ---------------------------------------------------------------- writer


def level_pack(
    *,
    name: str,
    source: str,
    materials: list[dict[str, Any]],
    textures: list[str],
    lights: list[dict[str, Any]],
    cameras: list[dict[str, Any]],
    entities: list[dict[str, Any]],
    bounds: list[list[float]] | None,
    geometry: LevelGeometry,
    collision: Collision,
    weld: float,
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The pack's metadata and arrays; ``weld`` is recorded with the collision it shaped."""
    polygon_points, polygon_ranges = _ranges(list(collision.polygons))
    chain_points, chain_ranges = _ranges(list(collision.chains))
    meta = {
        "kind": KIND,
        "name": name,
        "source": source,
        "frame": "y_up_metres",
        "uv_origin": "top_left",
        "materials": materials,
        "textures": textures,
        "lights": lights,
        "cameras": cameras,
        "entities": entities,
        "bounds": bounds,
        "collision": {
            "plane_z": collision.plane_z,
            "cell": collision.cell,
            "grid_origin": collision.grid_origin,
            "grid_size": [int(collision.grid.shape[1]), int(collision.grid.shape[0])],
            "polygons": len(collision.polygons),
            "open_chains": len(collision.chains),
            "weld": weld,
        },
        "stats": {
            "vertices": int(len(geometry.positions)),
            "triangles": int(len(geometry.indices) // 3),
            "batches": int(len(geometry.batches)),
        },
    }
    arrays = {
        VERTEX_POSITION: geometry.positions,
        VERTEX_NORMAL: geometry.normals,
        VERTEX_TANGENT: geometry.tangents,
        VERTEX_UV: geometry.uvs,
        INDEX: geometry.indices,
        BATCHES: geometry.batches,
        COLLISION_SEGMENTS: collision.segments,
        COLLISION_POLYGON_POINTS: polygon_points,
        COLLISION_POLYGON_RANGES: polygon_ranges,
        COLLISION_CHAIN_POINTS: chain_points,
        COLLISION_CHAIN_RANGES: chain_ranges,
        COLLISION_GRID: collision.grid,
    }
    return meta, arrays


def _ranges(loops: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Concatenated points and (start, count) rows: the inverse of :func:`_split`."""
    if not loops:
        return np.zeros((0, 2), "<f4"), np.zeros((0, 2), "<i4")
    counts = np.array([len(loop) for loop in loops])
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    return (np.concatenate(loops).astype("<f4"), np.column_stack([starts, counts]).astype("<i4"))


# ---------------------------------------------------------------- what the game reads of entities

# The level vocabulary's one home is tools/asset_compiler/level/schema.py (standard library
# only: the Blender add-on carries a copy); game/ never imports tools/, so the reader keeps
# this table of what each entity's properties must be for the game to use them, and a test
# (tests/tools/asset_compiler/level/test_reader_schema.py) keeps it equal to the schema's.
FACINGS = ("left", "right")
WEAPONS = ("rifle", "shotgun")
ITEMS = ("ammo", "health", "rifle", "shotgun", "keycard_red", "keycard_blue", "keycard_yellow")
KEYS = ("none", "red", "blue", "yellow")


@dataclass(frozen=True)
class PropertyRule:
    """One entity property as the game reads it: kind ("distance" >= 0, "positive" > 0,
    "count" whole > 0, "choice", "text"), its choices, its upper bound, whether required."""

    kind: str
    choices: tuple[str, ...] = ()
    maximum: float | None = None
    required: bool = False

    def problem(self, value: Any) -> str | None:
        """None when the game can use ``value``, else what was expected."""
        number = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        if self.kind == "distance":
            ok, expected = number and value >= 0, "a number >= 0"
        elif self.kind == "positive":
            ok, expected = number and value > 0, "a number > 0"
        elif self.kind == "count":
            ok, expected = isinstance(value, int) and not isinstance(value, bool) and value > 0, "a whole number > 0"
        elif self.kind == "choice":
            return None if isinstance(value, str) and value in self.choices else f"one of {', '.join(self.choices)}"
        else:
            return None if isinstance(value, str) else "a string"
        if self.maximum is not None:
            ok, expected = ok and value <= self.maximum, f"{expected} and <= {self.maximum:g}"
        return None if ok else expected


ENTITY_PROPERTIES: dict[str, dict[str, PropertyRule]] = {
    "player_start": {"facing": PropertyRule("choice", FACINGS)},
    "guard": {
        "patrol": PropertyRule("distance", maximum=MAX_PROPERTY),
        "facing": PropertyRule("choice", FACINGS),
        "weapon": PropertyRule("choice", WEAPONS),
    },
    "pickup": {"item": PropertyRule("choice", ITEMS, required=True), "amount": PropertyRule("count", maximum=999)},
    "door": {"key": PropertyRule("choice", KEYS), "open_height": PropertyRule("distance", maximum=MAX_PROPERTY)},
    "elevator": {
        "travel": PropertyRule("distance", maximum=MAX_PROPERTY, required=True),
        "speed": PropertyRule("positive", maximum=MAX_PROPERTY),
        "wait": PropertyRule("distance", maximum=MAX_PROPERTY),
    },
    "exit": {"next": PropertyRule("text")},
    "checkpoint": {},
    "crate": {"mass": PropertyRule("positive", maximum=MAX_PROPERTY)},
}
ENTITY_TYPES = tuple(ENTITY_PROPERTIES)


# ---------------------------------------------------------------- reader

LIGHT_TYPES = ("directional", "point", "spot")
CAMERA_TYPES = ("perspective", "orthographic")
MATERIAL_DEFAULTS: dict[str, Any] = {
    "base_color": [1.0, 1.0, 1.0, 1.0],
    "base_color_texture": None,
    "normal_texture": None,
    "normal_scale": 1.0,
    "metallic": 1.0,
    "roughness": 1.0,
    "emissive": [0.0, 0.0, 0.0],
    "double_sided": False,
    "alpha_mode": "OPAQUE",
    "alpha_cutoff": 0.5,
}


def _split(points: np.ndarray, ranges: np.ndarray, path: Path, what: str) -> tuple[np.ndarray, ...]:
    out = []
    for start, count in ranges.tolist():
        if start < 0 or count < 0 or start + count > len(points):
            raise PackError(f"{path}: {what} range {start}+{count} out of bounds")
        out.append(points[start : start + count])
    return tuple(out)


def load_level(path: str | Path) -> Level:
    """Open a level pack; every range read from it is checked before it is used.

    The returned level holds the pack open (its arrays are views); on any error the
    pack is closed before the error leaves.
    """
    path = Path(path)
    with ExitStack() as on_error:
        pack = on_error.enter_context(open_pack(path))
        level = read_level(pack)
        on_error.pop_all()  # success: the level owns the pack now
    return level


def read_level(pack: Pack) -> Level:
    """The level of an open pack, everything the game relies on checked first.

    The metadata's schema (materials, textures, lights, cameras, entities and their
    properties, the collision's numbers), every section's dtype and shape, every batch
    range and index, finite numbers where the physics and the camera compute with them,
    and each texture a material names: a pack name listed in ``textures`` (resolved by
    the runtime inside the asset root only: :func:`game.assets.names.resolve_pack`).
    """
    path = Path(pack.path)
    meta = pack.meta
    f = Fields(path)
    if meta.get("kind") != KIND:
        raise PackError(f"{path}: not a level pack (kind {meta.get('kind')!r})")
    missing = [name for name in LEVEL_SECTIONS if name not in pack.sections]
    if missing:
        raise PackError(f"{path}: level pack lacks section {missing[0]}")
    positions = f.section(pack, VERTEX_POSITION, "<f4", (None, 3), finite=True)
    normals = f.section(pack, VERTEX_NORMAL, "<f4", (None, 3), finite=True)
    tangents = f.section(pack, VERTEX_TANGENT, "<f4", (None, 4), finite=True)
    uvs = f.section(pack, VERTEX_UV, "<f4", (None, 2), finite=True)
    indices = f.section(pack, INDEX, "<u4", (None,))
    n_vertices = len(positions)
    if not (len(normals) == len(tangents) == len(uvs) == n_vertices):
        raise PackError(f"{path}: vertex sections differ in length")
    textures = [
        check_pack_name(f.string(name, f"textures[{i}]", 1024), path, f"textures[{i}]")
        for i, name in enumerate(f.items(meta.get("textures", []), "textures"))
    ]
    materials = [
        _material(f, f"materials[{i}]", m, set(textures))
        for i, m in enumerate(f.items(meta.get("materials", []), "materials"))
    ]
    entities = [_entity(f, f"entities[{i}]", e) for i, e in enumerate(f.items(meta.get("entities", []), "entities"))]
    batches = []
    for row in f.section(pack, BATCHES, "<i4", (None, len(BATCH_COLUMNS))).tolist():
        first_index, index_count, first_vertex, vertex_count, material, entity = row
        if (
            first_index < 0
            or index_count < 0
            or index_count % 3
            or first_index + index_count > len(indices)
            or first_vertex < 0
            or vertex_count < 0
            or first_vertex + vertex_count > n_vertices
            or not 0 <= material < len(materials)
            or not -1 <= entity < len(entities)
        ):
            raise PackError(f"{path}: batch {row} out of bounds")
        vs = slice(first_vertex, first_vertex + vertex_count)
        batch_indices = indices[first_index : first_index + index_count]
        if index_count and int(batch_indices.max()) >= vertex_count:
            raise PackError(f"{path}: batch {row} indexes past its vertices")
        batches.append(
            GeometryBatch(material, entity, positions[vs], normals[vs], tangents[vs], uvs[vs], batch_indices)
        )
    info = f.obj(meta.get("collision", {}), "collision")
    grid = f.section(pack, COLLISION_GRID, "u1", (None, None))
    if grid.size > MAX_CELL_COUNT:
        raise PackError(f"{path}: collision grid of {grid.size} cells, at most {MAX_CELL_COUNT}")
    ranges = {
        what: f.section(pack, name, "<i4", (None, 2))
        for what, name in (("polygon", COLLISION_POLYGON_RANGES), ("chain", COLLISION_CHAIN_RANGES))
    }
    collision = Collision(
        f.number(info.get("plane_z", 0.0), "collision.plane_z"),
        f.section(pack, COLLISION_SEGMENTS, "<f4", (None, 2, 2), finite=True),
        _split(
            f.section(pack, COLLISION_POLYGON_POINTS, "<f4", (None, 2), finite=True), ranges["polygon"], path, "polygon"
        ),
        _split(f.section(pack, COLLISION_CHAIN_POINTS, "<f4", (None, 2), finite=True), ranges["chain"], path, "chain"),
        grid,
        f.vector(info.get("grid_origin", [0.0, 0.0]), "collision.grid_origin", 2),
        f.number(info.get("cell", 0.5), "collision.cell", hi=1e3, above=0.0),
    )
    bounds = meta.get("bounds")
    if bounds is not None:
        bounds = f.items(bounds, "bounds")
        if len(bounds) != 2:
            raise f.fail("bounds", "must be null or [[x, y, z], [x, y, z]]")
        bounds = [list(f.vector(b, f"bounds[{i}]", 3)) for i, b in enumerate(bounds)]
    checked_meta = {**meta, "bounds": bounds}
    return Level(
        f.string(meta.get("name", path.stem), "name"),
        path,
        checked_meta,
        materials,
        textures,
        batches,
        [_light(f, f"lights[{i}]", light) for i, light in enumerate(f.items(meta.get("lights", []), "lights"))],
        [_camera(f, f"cameras[{i}]", c) for i, c in enumerate(f.items(meta.get("cameras", []), "cameras"))],
        entities,
        collision,
        pack,
    )


def _material(f: Fields, where: str, value: Any, textures: set[str]) -> dict[str, Any]:
    """A material with every field the renderer reads, checked (absent ones: the glTF defaults)."""
    m = {**MATERIAL_DEFAULTS, **f.obj(value, where)}
    out = dict(m)
    out["name"] = f.string(m.get("name", ""), f"{where}.name")
    out["base_color"] = list(f.vector(m["base_color"], f"{where}.base_color", 4))
    out["emissive"] = list(f.vector(m["emissive"], f"{where}.emissive", 3))
    for key in ("normal_scale", "alpha_cutoff"):
        out[key] = f.number(m[key], f"{where}.{key}", -1e6, 1e6)
    for key in ("metallic", "roughness"):
        out[key] = f.number(m[key], f"{where}.{key}", 0.0, 1.0)
    out["double_sided"] = f.boolean(m["double_sided"], f"{where}.double_sided")
    out["alpha_mode"] = f.string(m["alpha_mode"], f"{where}.alpha_mode")
    for key in ("base_color_texture", "normal_texture"):
        name = m[key]
        if name is not None:
            name = check_pack_name(f.string(name, f"{where}.{key}", 1024), f.path, f"{where}.{key}")
            if name not in textures:
                raise f.fail(f"{where}.{key}", f"{name!r} is not among the level's textures")
        out[key] = name
    return out


def _entity(f: Fields, where: str, value: Any) -> Entity:
    e = f.obj(value, where)
    kind = f.choice(f.get(e, "type", where), f"{where}.type", ENTITY_TYPES)
    rules = ENTITY_PROPERTIES[kind]
    properties = f.obj(e.get("properties", {}), f"{where}.properties")
    for key, prop in properties.items():
        if key not in rules:
            raise f.fail(f"{where}.properties", f"a {kind} has no property {key!r}")
        problem = rules[key].problem(prop)
        if problem:
            raise f.fail(f"{where}.properties.{key}", f"expected {problem}, not {prop!r}")
    for key, rule in rules.items():
        if rule.required and key not in properties:
            raise f.fail(f"{where}.properties", f"a {kind} needs {key!r}")
    bounds = e.get("bounds")
    if bounds is not None:
        bounds = f.items(bounds, f"{where}.bounds")
        if len(bounds) != 2:
            raise f.fail(f"{where}.bounds", "must be null or [[x, y, z], [x, y, z]]")
        bounds = (f.vector(bounds[0], f"{where}.bounds[0]", 3), f.vector(bounds[1], f"{where}.bounds[1]", 3))
    return Entity(
        kind,
        f.string(f.get(e, "name", where), f"{where}.name"),
        f.vector(f.get(e, "position", where), f"{where}.position", 3),
        f.vector(f.get(e, "rotation", where), f"{where}.rotation", 4),
        f.vector(f.get(e, "scale", where), f"{where}.scale", 3),
        dict(properties),
        bounds,
    )


def _light(f: Fields, where: str, value: Any) -> dict[str, Any]:
    light = dict(f.obj(value, where))
    light["type"] = f.choice(f.get(light, "type", where), f"{where}.type", LIGHT_TYPES)
    light["name"] = f.string(light.get("name", ""), f"{where}.name")
    light["color"] = list(f.vector(f.get(light, "color", where), f"{where}.color", 3))
    light["intensity"] = f.number(f.get(light, "intensity", where), f"{where}.intensity", 0.0, 1e9)
    light["position"] = list(f.vector(f.get(light, "position", where), f"{where}.position", 3))
    light["direction"] = list(f.vector(f.get(light, "direction", where), f"{where}.direction", 3))
    light["range"] = f.optional(light.get("range"), f.number, f"{where}.range", hi=1e6, above=0.0)
    light["shadow"] = f.boolean(light.get("shadow", False), f"{where}.shadow")
    for key in ("inner_cone", "outer_cone"):
        if key in light:
            light[key] = f.number(light[key], f"{where}.{key}", 0.0, math.pi)
    return light


def _camera(f: Fields, where: str, value: Any) -> dict[str, Any]:
    camera = dict(f.obj(value, where))
    camera["type"] = f.choice(f.get(camera, "type", where), f"{where}.type", CAMERA_TYPES)
    camera["name"] = f.string(camera.get("name", ""), f"{where}.name")
    camera["position"] = list(f.vector(f.get(camera, "position", where), f"{where}.position", 3))
    camera["rotation"] = list(f.vector(f.get(camera, "rotation", where), f"{where}.rotation", 4))
    for key in ("yfov", "znear", "zfar", "aspect", "xmag", "ymag"):
        if camera.get(key) is not None:
            camera[key] = f.number(camera[key], f"{where}.{key}", -1e9, 1e9)
    return camera
