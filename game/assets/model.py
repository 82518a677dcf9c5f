"""A model pack as runtime objects: skeleton, meshes and clips, all views over the mmap."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from game.anim.clip import Clip
from game.anim.skeleton import Skeleton
from game.assets.pack import Pack, PackError, open_pack


@dataclass
class MeshData:
    """One mesh of a model; arrays are read-only views into the pack."""

    name: str
    shader: str
    visible: bool
    positions: np.ndarray
    normals: np.ndarray
    tangents: np.ndarray
    uvs: np.ndarray
    triangles: np.ndarray
    skin_joints: np.ndarray
    skin_weights: np.ndarray
    weights: dict[str, np.ndarray]  # weight_start/count/joint/bias/pos: the exact CPU skin
    textures: dict[str, np.ndarray] = field(default_factory=dict)  # "color"/"normal" -> (H, W, 4) u1

    @property
    def num_vertices(self) -> int:
        return len(self.positions)


@dataclass
class ModelAsset:
    name: str
    skeleton: Skeleton
    meshes: list[MeshData]
    clips: dict[str, Clip]
    bounds: np.ndarray  # (2, 3) bind pose
    scale: float  # source units -> metres
    pack: Pack | None = None

    def clip(self, name: str) -> Clip:
        try:
            return self.clips[name]
        except KeyError:
            known = ", ".join(sorted(self.clips)) or "none"
            raise KeyError(f"model {self.name!r} has no animation {name!r} (has: {known})") from None


_MESH_KEYS = ("positions", "normals", "tangents", "uvs", "triangles", "skin_joints", "skin_weights")
_WEIGHT_KEYS = ("weight_start", "weight_count", "weight_joint", "weight_bias", "weight_pos")


def load_model(source: str | os.PathLike[str] | Pack, verify: bool = True) -> ModelAsset:
    """Open a model pack (or take an open one) and wrap its arrays; no copies."""
    pack = source if isinstance(source, Pack) else open_pack(source, verify=verify)
    meta = pack.meta
    if meta.get("kind") != "model":
        raise PackError(f"{pack.path}: not a model pack (kind {meta.get('kind')!r})")
    try:
        names = list(meta["joints"])
        skeleton = Skeleton(
            names=names,
            parents=pack["skeleton.parents"],
            bind_pos=pack["skeleton.bind_pos"],
            bind_quat=pack["skeleton.bind_quat"],
            inverse_bind=pack["skeleton.inverse_bind"],
        )
        num_joints = len(names)
        _check_shape(pack, "skeleton.parents", (num_joints,))
        _check_shape(pack, "skeleton.bind_pos", (num_joints, 3))
        _check_shape(pack, "skeleton.bind_quat", (num_joints, 4))
        _check_shape(pack, "skeleton.inverse_bind", (num_joints, 4, 4))
        parents = skeleton.parents
        if num_joints == 0 or (parents >= np.arange(num_joints)).any() or (parents < -1).any():
            raise PackError(f"{pack.path}: skeleton parents out of order")
        meshes = []
        for i, info in enumerate(meta["meshes"]):
            v0, nv = int(info["first_vertex"]), int(info["vertices"])
            t0, nt = int(info["first_triangle"]), int(info["triangles"])
            w0, nw = int(info["first_weight"]), int(info["weights"])
            k = int(info["influences"])
            ranges = {"triangles": (t0, nt), "weight_joint": (w0, nw), "weight_bias": (w0, nw), "weight_pos": (w0, nw)}
            views = {}
            for key in _MESH_KEYS + _WEIGHT_KEYS:
                full = pack[f"mesh.{key}"]
                first, count = ranges.get(key, (v0, nv))
                if first < 0 or count < 0 or first + count > len(full):
                    raise PackError(f"{pack.path}: mesh {i}: {key} range out of bounds")
                views[key] = full[first : first + count]
            for key in ("skin_joints", "skin_weights"):
                views[key] = views[key][:, :k]
            textures = {slot: pack[f"tex.{i}.{slot}"] for slot in ("color", "normal") if f"tex.{i}.{slot}" in pack}
            weights = {key: views.pop(key) for key in _WEIGHT_KEYS}
            _check_mesh(pack, i, views, weights, num_joints)
            meshes.append(
                MeshData(
                    name=info["name"],
                    shader=info["shader"],
                    visible=bool(info["visible"]),
                    weights=weights,
                    textures=textures,
                    **views,
                )
            )
        clips = {}
        all_pos, all_quat, all_bounds = pack["anim.pos"], pack["anim.quat"], pack["anim.bounds"]
        for info in meta["animations"]:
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
            span = slice(first, first + frames)
            mask = np.zeros(num_joints, dtype=bool)
            prioritized = np.asarray(info["prioritized"], dtype=np.int64)
            if prioritized.size and (prioritized.min() < 0 or prioritized.max() >= num_joints):
                raise PackError(f"{pack.path}: animation {info['name']!r}: prioritized joint out of range")
            mask[prioritized] = True
            clips[info["name"]] = Clip(
                name=info["name"],
                frame_rate=float(info["frame_rate"]),
                pos=all_pos[span],
                quat=all_quat[span],
                loop=bool(info["loop"]),
                priority=int(info["priority"]),
                prioritized=mask,
                fade=float(info["fade"]),
                bounds=all_bounds[span],
            )
        bounds = np.asarray(meta["bounds"], dtype=np.float32).reshape(2, 3)
        scale = float(meta.get("source", {}).get("scale", 1.0))
    except KeyError as exc:
        raise PackError(f"{pack.path}: model pack is missing {exc}") from None
    except (TypeError, ValueError) as exc:
        raise PackError(f"{pack.path}: malformed model metadata: {exc}") from None
    return ModelAsset(
        name=str(meta.get("name", Path(pack.path).stem)),
        skeleton=skeleton,
        meshes=meshes,
        clips=clips,
        bounds=bounds,
        scale=scale,
        pack=pack,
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
