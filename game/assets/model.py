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

from game.assets.pack import Pack, PackError, open_pack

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


def read_model(source: str | os.PathLike[str] | Pack, verify: bool = True) -> ModelData:
    """Open a model pack (or take an open one) and check it; every array is a view, no copies.

    Every index the runtime follows (triangles, skin joints, weight ranges, frame ranges,
    parents) is checked, so a hand-edited pack is refused with a PackError, not followed.
    """
    pack = source if isinstance(source, Pack) else open_pack(source, verify=verify)
    meta = pack.meta
    if meta.get("kind") != KIND:
        raise PackError(f"{pack.path}: not a model pack (kind {meta.get('kind')!r})")
    try:
        names = list(meta["joints"])
        num_joints = len(names)
        _check_shape(pack, SKELETON_PARENTS, (num_joints,))
        _check_shape(pack, SKELETON_BIND_POS, (num_joints, 3))
        _check_shape(pack, SKELETON_BIND_QUAT, (num_joints, 4))
        _check_shape(pack, SKELETON_INVERSE_BIND, (num_joints, 4, 4))
        parents = pack[SKELETON_PARENTS]
        if num_joints == 0 or (parents >= np.arange(num_joints)).any() or (parents < -1).any():
            raise PackError(f"{pack.path}: skeleton parents out of order")
        meshes = [_read_mesh(pack, i, info, num_joints) for i, info in enumerate(meta["meshes"])]
        tracks = pack[ANIM_POS], pack[ANIM_QUAT], pack[ANIM_BOUNDS]
        clips = [_read_clip(pack, info, num_joints, *tracks) for info in meta["animations"]]
        bounds = np.asarray(meta["bounds"], dtype=np.float32).reshape(2, 3)
        source_info = meta.get("source", {})
        scale = float(source_info.get("scale", 1.0))
    except KeyError as exc:
        raise PackError(f"{pack.path}: model pack is missing {exc}") from None
    except (TypeError, ValueError) as exc:
        raise PackError(f"{pack.path}: malformed model metadata: {exc}") from None
    return ModelData(
        name=str(meta.get("name", Path(pack.path).stem)),
        joints=names,
        parents=parents,
        bind_pos=pack[SKELETON_BIND_POS],
        bind_quat=pack[SKELETON_BIND_QUAT],
        inverse_bind=pack[SKELETON_INVERSE_BIND],
        meshes=meshes,
        clips=clips,
        bounds=bounds,
        scale=scale,
        source=dict(source_info),
        pack=pack,
    )


def _read_mesh(pack: Pack, index: int, info: dict[str, Any], num_joints: int) -> MeshData:
    v0, nv = int(info["first_vertex"]), int(info["vertices"])
    t0, nt = int(info["first_triangle"]), int(info["triangles"])
    w0, nw = int(info["first_weight"]), int(info["weights"])
    k = int(info["influences"])
    ranges = {"triangles": (t0, nt), "weight_joint": (w0, nw), "weight_bias": (w0, nw), "weight_pos": (w0, nw)}
    views = {}
    for key in VERTEX_KEYS + WEIGHT_KEYS:
        full = pack[mesh_section(key)]
        first, count = ranges.get(key, (v0, nv))
        if first < 0 or count < 0 or first + count > len(full):
            raise PackError(f"{pack.path}: mesh {index}: {key} range out of bounds")
        views[key] = full[first : first + count]
    for key in ("skin_joints", "skin_weights"):
        views[key] = views[key][:, :k]
    textures = {
        slot: pack[texture_section(index, slot)] for slot in TEXTURE_SLOTS if texture_section(index, slot) in pack
    }
    weights = {key: views.pop(key) for key in WEIGHT_KEYS}
    _check_mesh(pack, index, views, weights, num_joints)
    return MeshData(
        name=info["name"],
        shader=info["shader"],
        visible=bool(info["visible"]),
        weights=weights,
        textures=textures,
        texture_files=dict(info.get("textures") or {}),
        **views,
    )


def _read_clip(
    pack: Pack, info: dict[str, Any], num_joints: int, all_pos: np.ndarray, all_quat: np.ndarray, all_bounds: np.ndarray
) -> ClipData:
    frames, first = int(info["frames"]), int(info["first_frame"])
    if (
        frames < 1
        or first < 0
        or first + frames > len(all_pos)
        or all_pos.shape[1:] != (num_joints, 3)
        or all_quat.shape != all_pos.shape[:2] + (4,)
    ):
        raise PackError(f"{pack.path}: animation {info['name']!r}: frames out of bounds")
    if not float(info["frame_rate"]) > 0:
        raise PackError(f"{pack.path}: animation {info['name']!r}: frame rate must be positive")
    prioritized = np.asarray(info["prioritized"], dtype=np.int64)
    if prioritized.size and (prioritized.min() < 0 or prioritized.max() >= num_joints):
        raise PackError(f"{pack.path}: animation {info['name']!r}: prioritized joint out of range")
    span = slice(first, first + frames)
    return ClipData(
        name=info["name"],
        frame_rate=float(info["frame_rate"]),
        pos=all_pos[span],
        quat=all_quat[span],
        bounds=all_bounds[span],
        loop=bool(info["loop"]),
        priority=int(info["priority"]),
        prioritized=prioritized,
        fade=float(info["fade"]),
        source=str(info.get("source", "")),
    )


def _check_shape(pack: Pack, name: str, shape: tuple[int, ...]) -> None:
    if tuple(pack[name].shape) != shape:
        raise PackError(f"{pack.path}: section {name!r} has shape {pack[name].shape}, expected {shape}")


def _check_mesh(
    pack: Pack, index: int, arrays: dict[str, np.ndarray], weights: dict[str, np.ndarray], num_joints: int
) -> None:
    """Indices that the runtime will follow must stay in range: refuse the pack if not."""
    where = f"{pack.path}: mesh {index}"
    verts = len(arrays["positions"])
    for key, cols in (("normals", 3), ("tangents", 4), ("uvs", 2)):
        if arrays[key].shape != (verts, cols):
            raise PackError(f"{where}: {key} shape {arrays[key].shape} does not match {verts} vertices")
    tris = arrays["triangles"]
    if tris.ndim != 2 or tris.shape[1] != 3 or (tris.size and int(tris.max()) >= verts):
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
