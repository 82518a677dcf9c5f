"""Model packs (``kind: "model"``): the section names, the metadata, the writer and the reader.

The layout is docs/pack-format.md, "Model packs". The compiler's model bake computes the
arrays (tools/asset_compiler/model/bake.py) and lays them out with :func:`model_pack`;
:func:`read_model` checks every index the runtime will follow and hands out views over
the pack, no copies. ``game.anim.model.load_model`` wraps those views as a skeleton and
clips. Numpy only: this is the format, not the runtime.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from game.assets.limits import MAX_FADE, MAX_FRAME_RATE, MAX_JOINTS  # the one table of limits (docs/limits.md)
from game.assets.pack import Pack, PackError, open_pack
from game.assets.schema import Fields

KIND = "model"
SKELETON_PARENTS = "skeleton.parents"
SKELETON_BIND_POS = "skeleton.bind_pos"
SKELETON_BIND_QUAT = "skeleton.bind_quat"
SKELETON_INVERSE_BIND = "skeleton.inverse_bind"
ANIM_POS = "anim.pos"
ANIM_QUAT = "anim.quat"
ANIM_BOUNDS = "anim.bounds"
TEXTURE_SLOTS = ("color", "normal")
MIN_INFLUENCES = 4  # skin arrays are 4 wide, or 8 where some vertex has more influences

# every mesh's arrays concatenated into one section each, ``mesh.<key>`` (few sections:
# fast to open): key -> (dtype, columns: a number, "K" for the influences, None for 1-D)
MESH_ARRAYS: dict[str, tuple[type, int | str | None]] = {
    "positions": (np.float32, 3),
    "normals": (np.float32, 3),
    "tangents": (np.float32, 4),
    "uvs": (np.float32, 2),
    "triangles": (np.uint32, 3),
    "skin_joints": (np.uint16, "K"),
    "skin_weights": (np.float32, "K"),
    "weight_start": (np.uint32, None),
    "weight_count": (np.uint32, None),
    "weight_joint": (np.uint32, None),
    "weight_bias": (np.float32, None),
    "weight_pos": (np.float32, 3),
}
VERTEX_KEYS = ("positions", "normals", "tangents", "uvs", "triangles", "skin_joints", "skin_weights")
WEIGHT_KEYS = ("weight_start", "weight_count", "weight_joint", "weight_bias", "weight_pos")


def mesh_section(key: str) -> str:
    """The section holding every mesh's ``key`` array."""
    return f"mesh.{key}"


def texture_section(mesh: int, slot: str) -> str:
    """The section of mesh ``mesh``'s embedded ``slot`` ("color" or "normal") texture."""
    return f"tex.{mesh}.{slot}"


@dataclass
class MeshData:
    """One mesh of a model. Read from a pack, the arrays are read-only views into it."""

    name: str
    shader: str
    visible: bool
    positions: np.ndarray  # (V, 3)
    normals: np.ndarray  # (V, 3)
    tangents: np.ndarray  # (V, 4), w: cross(N, T) * w points along +v
    uvs: np.ndarray  # (V, 2), origin top-left
    triangles: np.ndarray  # (T, 3), counter-clockwise, indices local to the mesh
    skin_joints: np.ndarray  # (V, K) the GPU skin
    skin_weights: np.ndarray  # (V, K)
    weights: dict[str, np.ndarray]  # weight_start/count/joint/bias/pos: the exact CPU skin
    textures: dict[str, np.ndarray] = field(default_factory=dict)  # "color"/"normal" -> (H, W, 4) u1
    texture_files: dict[str, str] = field(default_factory=dict)  # slot -> the source image's name

    @property
    def num_vertices(self) -> int:
        return len(self.positions)


@dataclass
class ClipData:
    """One animation: parent-relative tracks and how it plays (game.anim.clip.Clip at run time)."""

    name: str
    frame_rate: float
    pos: np.ndarray  # (F, J, 3)
    quat: np.ndarray  # (F, J, 4) x, y, z, w
    bounds: np.ndarray  # (F, 2, 3) skinned AABB of every frame
    loop: bool = True
    priority: int = 0
    prioritized: Any = ()  # joint indices this clip overrides
    fade: float = 0.0
    source: str = ""  # the .md5anim file's name


@dataclass
class ModelData:
    """A model pack's contents as stored; read from a pack, every array is a view into it."""

    name: str
    joints: list[str]
    parents: np.ndarray  # (J,) -1 for roots; a parent always precedes its child
    bind_pos: np.ndarray  # (J, 3) model space
    bind_quat: np.ndarray  # (J, 4)
    inverse_bind: np.ndarray  # (J, 4, 4) column vectors
    meshes: list[MeshData]
    clips: list[ClipData]
    bounds: np.ndarray  # (2, 3) bind pose AABB
    scale: float  # source units -> metres
    source: dict[str, Any]  # the mesh file, its scale, the frame conversion (metadata only)
    pack: Pack | None = None


# ---------------------------------------------------------------- writer


def model_pack(model: ModelData, compiler: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The pack's metadata and arrays: meshes and clips concatenated, their ranges in the metadata."""
    arrays: dict[str, np.ndarray] = {
        SKELETON_PARENTS: np.asarray(model.parents).astype(np.int32),
        SKELETON_BIND_POS: np.asarray(model.bind_pos).astype(np.float32),
        SKELETON_BIND_QUAT: np.asarray(model.bind_quat).astype(np.float32),
        SKELETON_INVERSE_BIND: np.asarray(model.inverse_bind).astype(np.float32),
    }
    parts: dict[str, list[np.ndarray]] = {key: [] for key in MESH_ARRAYS}
    mesh_meta = []
    k_max = MIN_INFLUENCES
    first_vertex = first_triangle = first_weight = 0
    for index, mesh in enumerate(model.meshes):
        for key in VERTEX_KEYS:
            parts[key].append(getattr(mesh, key))
        for key in WEIGHT_KEYS:
            parts[key].append(mesh.weights[key])
        for slot, image in mesh.textures.items():
            arrays[texture_section(index, slot)] = image
        influences = int(mesh.skin_joints.shape[1])
        k_max = max(k_max, influences)
        vertices, triangles, weights = len(mesh.positions), len(mesh.triangles), len(mesh.weights["weight_joint"])
        mesh_meta.append(
            {
                "name": mesh.name,
                "shader": mesh.shader,
                "visible": mesh.visible,
                "vertices": vertices,
                "triangles": triangles,
                "weights": weights,
                "first_vertex": first_vertex,
                "first_triangle": first_triangle,
                "first_weight": first_weight,
                "influences": influences,
                "textures": dict(mesh.texture_files),
            }
        )
        first_vertex += vertices
        first_triangle += triangles
        first_weight += weights
    for key, (dtype, width) in MESH_ARRAYS.items():
        pieces = parts[key]
        if width == "K":  # pad every mesh to the widest K
            pieces = [np.pad(p, ((0, 0), (0, k_max - p.shape[1]))) for p in pieces]
        shape = (0,) if width is None else (0, k_max if width == "K" else int(width))
        arrays[mesh_section(key)] = (np.concatenate(pieces) if pieces else np.zeros(shape)).astype(dtype)

    num_joints = len(model.joints)
    anim_meta = []
    first_frame = 0
    for clip in model.clips:
        frames = len(clip.pos)
        anim_meta.append(
            {
                "name": clip.name,
                "frames": frames,
                "frame_rate": clip.frame_rate,
                "first_frame": first_frame,
                "loop": clip.loop,
                "priority": clip.priority,
                "prioritized": list(clip.prioritized),
                "fade": clip.fade,
                "duration": (frames - 1) / clip.frame_rate,
                "source": clip.source,
            }
        )
        first_frame += frames
    arrays[ANIM_POS] = _stack([c.pos for c in model.clips], (0, num_joints, 3))
    arrays[ANIM_QUAT] = _stack([c.quat for c in model.clips], (0, num_joints, 4))
    arrays[ANIM_BOUNDS] = _stack([c.bounds for c in model.clips], (0, 2, 3))

    meta: dict[str, Any] = {
        "kind": KIND,
        "name": model.name,
        "compiler": compiler,
        "joints": list(model.joints),
        "meshes": mesh_meta,
        "animations": anim_meta,
        "bounds": np.asarray(model.bounds).tolist(),
        "source": model.source,
    }
    return meta, arrays


def _stack(pieces: list[np.ndarray], empty: tuple[int, ...]) -> np.ndarray:
    return (np.concatenate(pieces) if pieces else np.zeros(empty)).astype(np.float32)


# ---------------------------------------------------------------- reader

MESH_SHAPES: dict[str, tuple[int | None, ...]] = {
    key: (None,) if width is None else (None, width if isinstance(width, int) else None)  # "K": any width
    for key, (_, width) in MESH_ARRAYS.items()
}


def read_model(source: str | os.PathLike[str] | Pack, verify: bool = True) -> ModelData:
    """Open a model pack (or take an open one) and check it; every array is a view, no copies.

    Everything the runtime relies on is checked first: the metadata's schema (types,
    ranges, required keys), every section's dtype and shape, the skeleton a forest in
    topological order (each parent before its child, so no cycle can exist), every index
    the runtime follows (triangles, skin joints, weight ranges, frame ranges,
    prioritized joints) and finite numbers in the skeleton, the weights and the tracks.
    Anything else is a one-line PackError, never followed.
    """
    if isinstance(source, Pack):
        return _read_model(source)
    pack = open_pack(source, verify=verify)
    try:
        return _read_model(pack)
    except BaseException:
        pack.close()
        raise


def _read_model(pack: Pack) -> ModelData:
    meta = pack.meta
    f = Fields(pack.path)
    if meta.get("kind") != KIND:
        raise PackError(f"{pack.path}: not a model pack (kind {meta.get('kind')!r})")
    names = [f.string(n, f"joints[{j}]") for j, n in enumerate(f.items(f.get(meta, "joints", ""), "joints"))]
    num_joints = len(names)
    if not 1 <= num_joints <= MAX_JOINTS:
        raise f.fail("joints", f"{num_joints} joints; a model has 1..{MAX_JOINTS}")
    parents = f.section(pack, SKELETON_PARENTS, np.int32, (num_joints,))
    if ((parents < -1) | (parents >= np.arange(num_joints))).any():
        bad = int(np.flatnonzero((parents < -1) | (parents >= np.arange(num_joints)))[0])
        raise PackError(
            f"{pack.path}: skeleton parents out of order: joint {bad}'s parent is {int(parents[bad])} "
            "(a parent must come before its child; -1 for a root)"
        )
    bind_pos = f.section(pack, SKELETON_BIND_POS, np.float32, (num_joints, 3), finite=True)
    bind_quat = f.section(pack, SKELETON_BIND_QUAT, np.float32, (num_joints, 4), finite=True)
    inverse_bind = f.section(pack, SKELETON_INVERSE_BIND, np.float32, (num_joints, 4, 4), finite=True)
    full = {
        key: f.section(pack, mesh_section(key), dtype, MESH_SHAPES[key], finite=dtype is np.float32)
        for key, (dtype, _) in MESH_ARRAYS.items()
    }
    width = full["skin_joints"].shape[1]
    if full["skin_weights"].shape[1] != width or not MIN_INFLUENCES <= width <= 2 * MIN_INFLUENCES:
        raise PackError(f"{pack.path}: skin sections are {width} wide; they must match and be 4 or 8")
    meshes_meta = f.items(f.get(meta, "meshes", ""), "meshes")
    meshes = [
        _read_mesh(pack, f, i, f.obj(info, f"meshes[{i}]"), num_joints, full) for i, info in enumerate(meshes_meta)
    ]
    tracks = (
        f.section(pack, ANIM_POS, np.float32, (None, num_joints, 3), finite=True),
        f.section(pack, ANIM_QUAT, np.float32, (None, num_joints, 4), finite=True),
        f.section(pack, ANIM_BOUNDS, np.float32, (None, 2, 3), finite=True),
    )
    if not len(tracks[0]) == len(tracks[1]) == len(tracks[2]):
        raise PackError(f"{pack.path}: animation sections differ in frame count")
    clips = []
    for i, info in enumerate(f.items(f.get(meta, "animations", ""), "animations")):
        clips.append(_read_clip(pack, f, f"animations[{i}]", f.obj(info, f"animations[{i}]"), num_joints, *tracks))
    seen: set[str] = set()
    for clip in clips:
        if clip.name in seen:
            raise f.fail("animations", f"two animations are named {clip.name!r}")
        seen.add(clip.name)
    bounds_meta = f.items(f.get(meta, "bounds", ""), "bounds")
    if len(bounds_meta) != 2:
        raise f.fail("bounds", "must be [[x, y, z], [x, y, z]]")
    bounds = np.array([f.vector(b, f"bounds[{i}]", 3) for i, b in enumerate(bounds_meta)], dtype=np.float32)
    source_info = f.obj(f.get(meta, "source", "", {}), "source")
    scale = f.number(f.get(source_info, "scale", "source", 1.0), "source.scale", above=0.0)
    name = f.string(f.get(meta, "name", "", Path(pack.path).stem), "name")
    return ModelData(
        name=name,
        joints=names,
        parents=parents,
        bind_pos=bind_pos,
        bind_quat=bind_quat,
        inverse_bind=inverse_bind,
        meshes=meshes,
        clips=clips,
        bounds=bounds,
        scale=scale,
        source=dict(source_info),
        pack=pack,
    )


def _read_mesh(
    pack: Pack, f: Fields, index: int, info: dict[str, Any], num_joints: int, full: dict[str, np.ndarray]
) -> MeshData:
    where = f"meshes[{index}]"

    def count(key: str) -> int:
        return f.integer(f.get(info, key, where), f"{where}.{key}", 0)

    v0, nv = count("first_vertex"), count("vertices")
    t0, nt = count("first_triangle"), count("triangles")
    w0, nw = count("first_weight"), count("weights")
    k = f.integer(f.get(info, "influences", where), f"{where}.influences", 1, full["skin_joints"].shape[1])
    ranges = {"triangles": (t0, nt), "weight_joint": (w0, nw), "weight_bias": (w0, nw), "weight_pos": (w0, nw)}
    views = {}
    for key in VERTEX_KEYS + WEIGHT_KEYS:
        first, n = ranges.get(key, (v0, nv))
        if first + n > len(full[key]):
            raise PackError(f"{pack.path}: mesh {index}: {key} range out of bounds")
        views[key] = full[key][first : first + n]
    for key in ("skin_joints", "skin_weights"):
        views[key] = views[key][:, :k]
    textures = {}
    for slot in TEXTURE_SLOTS:
        name = texture_section(index, slot)
        if name in pack.sections:
            textures[slot] = f.section(pack, name, np.uint8, (None, None, 4))
            if not textures[slot].size:
                raise PackError(f"{pack.path}: section {name!r} is an empty image")
    files = f.obj(f.get(info, "textures", where, {}), f"{where}.textures")
    texture_files = {
        f.choice(slot, f"{where}.textures", TEXTURE_SLOTS): f.string(file, f"{where}.textures.{slot}")
        for slot, file in files.items()
    }
    weights = {key: views.pop(key) for key in WEIGHT_KEYS}
    _check_mesh(pack, index, views, weights, num_joints)
    return MeshData(
        name=f.string(f.get(info, "name", where), f"{where}.name"),
        shader=f.string(f.get(info, "shader", where), f"{where}.shader", 4096),
        visible=f.boolean(f.get(info, "visible", where), f"{where}.visible"),
        weights=weights,
        textures=textures,
        texture_files=texture_files,
        **views,
    )


def _read_clip(
    pack: Pack,
    f: Fields,
    where: str,
    info: dict[str, Any],
    num_joints: int,
    all_pos: np.ndarray,
    all_quat: np.ndarray,
    all_bounds: np.ndarray,
) -> ClipData:
    name = f.string(f.get(info, "name", where), f"{where}.name")
    frames = f.integer(f.get(info, "frames", where), f"{where}.frames", 1)
    first = f.integer(f.get(info, "first_frame", where), f"{where}.first_frame", 0)
    if first + frames > len(all_pos):
        raise PackError(f"{pack.path}: animation {name!r}: frames out of bounds")
    frame_rate = f.number(f.get(info, "frame_rate", where), f"{where}.frame_rate", hi=MAX_FRAME_RATE, above=0.0)
    joints = f.items(f.get(info, "prioritized", where), f"{where}.prioritized", num_joints)
    prioritized = np.array(
        [f.integer(j, f"{where}.prioritized[{i}]", 0, num_joints - 1) for i, j in enumerate(joints)], dtype=np.int64
    )
    span = slice(first, first + frames)
    return ClipData(
        name=name,
        frame_rate=frame_rate,
        pos=all_pos[span],
        quat=all_quat[span],
        bounds=all_bounds[span],
        loop=f.boolean(f.get(info, "loop", where), f"{where}.loop"),
        priority=f.integer(f.get(info, "priority", where), f"{where}.priority", -1000, 1000),
        prioritized=prioritized,
        fade=f.number(f.get(info, "fade", where), f"{where}.fade", 0.0, MAX_FADE),
        source=f.string(f.get(info, "source", where, ""), f"{where}.source", 4096),
    )


def _check_mesh(
    pack: Pack, index: int, arrays: dict[str, np.ndarray], weights: dict[str, np.ndarray], num_joints: int
) -> None:
    """Indices that the runtime will follow must stay in range (every index dtype is unsigned)."""
    where = f"{pack.path}: mesh {index}"
    verts = len(arrays["positions"])
    for key, cols in (("normals", 3), ("tangents", 4), ("uvs", 2)):
        if arrays[key].shape != (verts, cols):
            raise PackError(f"{where}: {key} shape {arrays[key].shape} does not match {verts} vertices")
    tris = arrays["triangles"]
    if tris.size and int(tris.max()) >= verts:
        raise PackError(f"{where}: triangle indices out of range")
    joints = arrays["skin_joints"]
    if joints.shape[0] != verts or (joints.size and int(joints.max()) >= num_joints):
        raise PackError(f"{where}: skin joint indices out of range")
    start, count = weights["weight_start"], weights["weight_count"]
    nweights = len(weights["weight_joint"])
    if len(start) != verts or len(count) != verts or (verts and int((start.astype(np.int64) + count).max()) > nweights):
        raise PackError(f"{where}: weight ranges out of range")
    if nweights and int(weights["weight_joint"].max()) >= num_joints:
        raise PackError(f"{where}: weight joint indices out of range")
