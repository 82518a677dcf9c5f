"""A model pack as runtime objects: a skeleton, its meshes and its clips, all views over the mmap.

The pack's format (sections, metadata, checks) is game.assets.model; this wraps what it
reads as the animation system's own types, so the format layer needs no game.anim.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from game.anim.clip import Clip
from game.anim.skeleton import Skeleton
from game.assets.model import MeshData, read_model
from game.assets.pack import Pack

__all__ = ["MeshData", "ModelAsset", "load_model"]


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


def load_model(source: str | os.PathLike[str] | Pack, verify: bool = True) -> ModelAsset:
    """Open a model pack (or take an open one), check it and wrap its arrays; no copies."""
    data = read_model(source, verify=verify)
    skeleton = Skeleton(
        names=data.joints,
        parents=data.parents,
        bind_pos=data.bind_pos,
        bind_quat=data.bind_quat,
        inverse_bind=data.inverse_bind,
    )
    clips = {}
    for info in data.clips:
        mask = np.zeros(len(data.joints), dtype=bool)
        mask[info.prioritized] = True
        clips[info.name] = Clip(
            name=info.name,
            frame_rate=info.frame_rate,
            pos=info.pos,
            quat=info.quat,
            loop=info.loop,
            priority=info.priority,
            prioritized=mask,
            fade=info.fade,
            bounds=info.bounds,
        )
    return ModelAsset(data.name, skeleton, data.meshes, clips, data.bounds, data.scale, data.pack)
