"""Assemble one character (skeleton, meshes, textures, clips) and write its source folder."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import atlas, clips
from .bodies import Build, body_mesh, head_mesh, weapon_mesh
from .geometry import MeshData
from .md5write import (Skinner, anim_toml_text, atomic_write, compose, md5anim_text, md5mesh_text,
                       png_bytes)
from .mathutil import IDENTITY, smoothstep
from .rig import Rig, to_local
from .skeleton import Skeleton, build_skeleton


@dataclass(frozen=True)
class Character:
    build: Build
    palette: atlas.Palette
    clip_set: str          # "soldier" or "guard"


SOLDIER = Character(Build("soldier", scale=1.0, bulk=1.0, helmet=False), atlas.SOLDIER, "soldier")
GUARD = Character(Build("guard", scale=1.03, bulk=1.07, helmet=True), atlas.GUARD, "guard")
CHARACTERS = (SOLDIER, GUARD)


def bake_clip(sk: Skeleton, rig: Rig, skinner: Skinner, clip: clips.Clip):
    """Local tracks per frame (unanimated joints = baseframe) and skinned bounds per frame."""
    animated = set(sk.subtree(clip.root)) if clip.root else set(range(len(sk.names)))
    base_p = np.array([sk.offset(n) if sk.parents[j] >= 0 else sk.bind[j] for j, n in enumerate(sk.names)])
    frames, bounds = [], []
    n = len(clip.frames)
    for f, (controls, arms) in enumerate(clip.frames):
        Q, P = rig.pose(controls, arms)
        lp, lq = to_local(sk, Q, P)
        for j in range(len(sk.names)):
            if sk.parents[j] >= 0 or j not in animated:
                lp[j] = base_p[j]           # bone lengths are the bind ones exactly
            if j not in animated:
                lq[j] = IDENTITY
        Qm, Pm = compose(sk, lp, lq)
        if clip.ground:
            low = skinner.skin(Qm, Pm)[:skinner.body_count, 2].min()
            t = f / max(1, n - 1)
            lift = max(0.0, -low)
            lift = lift + (-low - lift) * smoothstep((t - 0.55) / 0.17)
            lp[0, 2] += lift
            Qm, Pm = compose(sk, lp, lq)
        verts = skinner.skin(Qm, Pm)
        frames.append((lp, lq))
        bounds.append((verts.min(axis=0), verts.max(axis=0)))
    return frames, bounds


def meshes_for(c: Character, sk: Skeleton) -> list[MeshData]:
    return [body_mesh(sk, c.build), head_mesh(sk, c.build), weapon_mesh(sk, c.build)]


def write_character(c: Character, out_root: Path) -> list[Path]:
    """Write <out_root>/<name>/: md5mesh, one md5anim per clip, anim.toml and textures."""
    name = c.build.name
    folder = out_root / name
    sk = build_skeleton(c.build.scale)
    meshes = meshes_for(c, sk)
    skinner = Skinner(sk, meshes, solid_meshes=2)
    rig = Rig(sk, c.build.scale)
    clip_list = clips.soldier_clips() if c.clip_set == "soldier" else clips.guard_clips()
    written = []

    def put(filename: str, data: bytes) -> None:
        atomic_write(folder / filename, data)
        written.append(folder / filename)

    put(f"{name}.md5mesh", md5mesh_text(sk, meshes).encode())
    for clip in clip_list:
        frames, bounds = bake_clip(sk, rig, skinner, clip)
        put(f"{clip.name}.md5anim", md5anim_text(sk, clip, frames, bounds).encode())
    put(f"{name}.anim.toml", anim_toml_text(name, clip_list).encode())
    guard = c.clip_set == "guard"
    for part, (colour, normal) in (("body", atlas.paint_body(c.palette, guard)),
                                   ("head", atlas.paint_head(c.palette, guard)),
                                   ("weapon", atlas.paint_weapon(c.palette))):
        put(f"{name}_{part}.png", png_bytes(colour))
        put(f"{name}_{part}_n.png", png_bytes(normal))
    return written
