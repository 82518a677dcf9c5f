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
    weights: dict[str, np.ndarray]           # weight_start/count/joint/bias/pos: the exact CPU skin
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
    bounds: np.ndarray                       # (2, 3) bind pose
    scale: float                             # source units -> metres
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
        skeleton = Skeleton(names=names, parents=pack["skeleton.parents"],
                            bind_pos=pack["skeleton.bind_pos"], bind_quat=pack["skeleton.bind_quat"],
                            inverse_bind=pack["skeleton.inverse_bind"])
        num_joints = len(names)
        _check_shape(pack, "skeleton.parents", (num_joints,))
        meshes = []
        for i, info in enumerate(meta["meshes"]):
            prefix = f"mesh.{i}."
            arrays = {key: pack[prefix + key] for key in _MESH_KEYS}
            weights = {key: pack[prefix + key] for key in _WEIGHT_KEYS}
            textures = {slot: pack[prefix + f"tex_{slot}"] for slot in ("color", "normal")
                        if prefix + f"tex_{slot}" in pack}
            _check_mesh(pack, i, arrays, weights, num_joints)
            meshes.append(MeshData(name=info["name"], shader=info["shader"],
                                   visible=bool(info["visible"]), weights=weights,
                                   textures=textures, **arrays))
        clips = {}
        for k, info in enumerate(meta["animations"]):
            pos, quat = pack[f"anim.{k}.pos"], pack[f"anim.{k}.quat"]
            frames = int(info["frames"])
            _check_shape(pack, f"anim.{k}.pos", (frames, num_joints, 3))
            _check_shape(pack, f"anim.{k}.quat", (frames, num_joints, 4))
            mask = np.zeros(num_joints, dtype=bool)
            prioritized = np.asarray(info["prioritized"], dtype=np.int64)
            if prioritized.size and (prioritized.min() < 0 or prioritized.max() >= num_joints):
                raise PackError(f"{pack.path}: animation {info['name']!r}: prioritized joint out of range")
            mask[prioritized] = True
            clips[info["name"]] = Clip(
                name=info["name"], frame_rate=float(info["frame_rate"]), pos=pos, quat=quat,
                loop=bool(info["loop"]), priority=int(info["priority"]), prioritized=mask,
                fade=float(info["fade"]), bounds=pack[f"anim.{k}.bounds"])
        bounds = np.asarray(meta["bounds"], dtype=np.float32).reshape(2, 3)
        scale = float(meta.get("source", {}).get("scale", 1.0))
    except KeyError as exc:
        raise PackError(f"{pack.path}: model pack is missing {exc}") from None
    except (TypeError, ValueError) as exc:
        raise PackError(f"{pack.path}: malformed model metadata: {exc}") from None
    return ModelAsset(name=str(meta.get("name", Path(pack.path).stem)), skeleton=skeleton,
                      meshes=meshes, clips=clips, bounds=bounds, scale=scale, pack=pack)


def _check_shape(pack: Pack, name: str, shape: tuple[int, ...]) -> None:
    if tuple(pack[name].shape) != shape:
        raise PackError(f"{pack.path}: section {name!r} has shape {pack[name].shape}, expected {shape}")


def _check_mesh(pack: Pack, index: int, arrays: dict[str, np.ndarray],
                weights: dict[str, np.ndarray], num_joints: int) -> None:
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
    if len(start) != verts or len(count) != verts or (
            verts and int((start.astype(np.int64) + count).max()) > nweights):
        raise PackError(f"{where}: weight ranges out of range")
    if nweights and int(weights["weight_joint"].max()) >= num_joints:
        raise PackError(f"{where}: weight joint indices out of range")
