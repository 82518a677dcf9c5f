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

from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from game.assets.pack import Pack, PackError, open_pack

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


# ---------------------------------------------------------------- reader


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
        level = _read_level(path, pack)
        on_error.pop_all()  # success: the level owns the pack now
    return level


def _read_level(path: Path, pack: Pack) -> Level:
    meta = pack.meta
    if meta.get("kind") != KIND:
        raise PackError(f"{path}: not a level pack (kind {meta.get('kind')!r})")
    missing = [name for name in LEVEL_SECTIONS if name not in pack.sections]
    if missing:
        raise PackError(f"{path}: level pack lacks section {missing[0]}")
    positions, normals = pack[VERTEX_POSITION], pack[VERTEX_NORMAL]
    tangents, uvs, indices = pack[VERTEX_TANGENT], pack[VERTEX_UV], pack[INDEX]
    n_vertices = len(positions)
    if not (len(normals) == len(tangents) == len(uvs) == n_vertices):
        raise PackError(f"{path}: vertex sections differ in length")
    materials = list(meta.get("materials", []))
    entities_meta = list(meta.get("entities", []))
    batches = []
    for row in pack[BATCHES].tolist():
        first_index, index_count, first_vertex, vertex_count, material, entity = row
        if (
            first_index < 0
            or index_count < 0
            or first_index + index_count > len(indices)
            or first_vertex < 0
            or vertex_count < 0
            or first_vertex + vertex_count > n_vertices
            or not 0 <= material < len(materials)
            or not -1 <= entity < len(entities_meta)
        ):
            raise PackError(f"{path}: batch {row} out of bounds")
        vs = slice(first_vertex, first_vertex + vertex_count)
        batch_indices = indices[first_index : first_index + index_count]
        if index_count and int(batch_indices.max()) >= vertex_count:
            raise PackError(f"{path}: batch {row} indexes past its vertices")
        batches.append(
            GeometryBatch(material, entity, positions[vs], normals[vs], tangents[vs], uvs[vs], batch_indices)
        )
    entities = [
        Entity(
            e["type"],
            e["name"],
            tuple(e["position"]),
            tuple(e["rotation"]),
            tuple(e["scale"]),
            dict(e.get("properties", {})),
            None if e.get("bounds") is None else (tuple(e["bounds"][0]), tuple(e["bounds"][1])),
        )
        for e in entities_meta
    ]
    info = meta.get("collision", {})
    collision = Collision(
        float(info.get("plane_z", 0.0)),
        pack[COLLISION_SEGMENTS],
        _split(pack[COLLISION_POLYGON_POINTS], pack[COLLISION_POLYGON_RANGES], path, "polygon"),
        _split(pack[COLLISION_CHAIN_POINTS], pack[COLLISION_CHAIN_RANGES], path, "chain"),
        pack[COLLISION_GRID],
        tuple(info.get("grid_origin", (0.0, 0.0))),
        float(info.get("cell", 0.5)),
    )
    return Level(
        str(meta.get("name", path.stem)),
        path,
        meta,
        materials,
        list(meta.get("textures", [])),
        batches,
        list(meta.get("lights", [])),
        list(meta.get("cameras", [])),
        entities,
        collision,
        pack,
    )
