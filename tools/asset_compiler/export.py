"""Export a model pack, posed, as Wavefront OBJ (for checking bakes in other tools)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from game.anim.animator import Animator
from game.anim.model import ModelAsset
from game.anim.skinning import CpuSkin
from game.assets.pack import atomic_write_bytes
from tools.asset_compiler.model.bake import SOURCE_TO_GAME_ROT, to_source_positions

_ANIM_SPEC = re.compile(r"^(?P<name>[^@]+)@(?P<time>[-+]?\d*\.?\d+(?:[eE][-+]?\d+)?)$")


@dataclass
class AnimSpec:
    name: str
    time: float


def parse_anim_spec(text: str) -> AnimSpec:
    """``NAME@SECONDS`` -> AnimSpec; ValueError with a readable message otherwise."""
    match = _ANIM_SPEC.match(text.strip())
    if not match:
        raise ValueError(f"'{text}' is not NAME@SECONDS (e.g. run@0.5)")
    time = float(match.group("time"))
    if time < 0:
        raise ValueError(f"'{text}': time must be >= 0")
    return AnimSpec(match.group("name"), time)


def pose_animator(model: ModelAsset, specs: list[AnimSpec]) -> Animator:
    """An animator playing each spec at its time, started in the order given.

    Each animation counts as started ``time`` seconds ago, so fades apply as in play.
    """
    animator = Animator.from_model(model)
    for spec in specs:
        inst = animator.play(spec.name, time=spec.time)
        inst.age = spec.time
        if not inst.loop and spec.time > inst.clip.duration:
            inst.time = inst.clip.duration
    return animator


def skinned_meshes(model: ModelAsset, animator: Animator) -> list[tuple[str, np.ndarray, np.ndarray, int]]:
    """(name, positions, normals, mesh index) of every visible mesh, CPU-skinned exactly."""
    mats = animator.model_matrices().astype(np.float64)
    out = []
    for index, mesh in enumerate(model.meshes):
        if not mesh.visible or mesh.num_vertices == 0:
            continue
        skin = CpuSkin.from_mesh(mesh, model.skeleton)
        _, normals, _ = skin.skin(mats)  # skinned as the GPU does, every weight
        out.append((mesh.name, skin.positions(mats), normals.astype(np.float64), index))
    return out


def gpu_skinned_meshes(model: ModelAsset, animator: Animator) -> list[tuple[str, np.ndarray, np.ndarray, int]]:
    """The same as :func:`skinned_meshes`, skinned by the game's vertex shader on the GPU."""
    from game.render.context import create_headless_context
    from game.render.gpu_skinning import gpu_skin

    ctx = create_headless_context()
    palette = animator.skin_palette()
    out = []
    for index, mesh in enumerate(model.meshes):
        if not mesh.visible or mesh.num_vertices == 0:
            continue
        pos, nrm = gpu_skin(
            ctx, mesh.positions, mesh.normals, mesh.tangents, mesh.skin_joints, mesh.skin_weights, palette
        )
        out.append((mesh.name, np.asarray(pos, np.float64), np.asarray(nrm, np.float64), index))
    return out


def write_obj(
    path: str | Path, model: ModelAsset, meshes: list[tuple[str, np.ndarray, np.ndarray, int]], space: str = "source"
) -> None:
    """Write OBJ: an ``o`` line per mesh, then v, vt, vn and f v/vt/vn lines.

    ``space`` "source" writes the MD5 file's own frame and units; "game" Y-up metres.
    vt is written with OBJ's bottom-left origin (v flipped).
    """
    chunks = [f"# Sweet Water export of {model.name} ({space} space)\n"]
    base = 1
    for name, pos, nrm, index in meshes:
        mesh = model.meshes[index]
        if space == "source":
            pos = to_source_positions(pos, model.scale)
            nrm = np.asarray(nrm, dtype=np.float64) @ SOURCE_TO_GAME_ROT
        n = len(pos)
        uv = np.asarray(mesh.uvs, dtype=np.float64).copy()
        uv[:, 1] = 1.0 - uv[:, 1]
        tri = np.asarray(mesh.triangles, dtype=np.int64) + base
        chunks.append(f"o {name}\n")
        chunks.append(("v %.6f %.6f %.6f\n" * n) % tuple(np.asarray(pos, np.float64).ravel()))
        chunks.append(("vt %.6f %.6f\n" * n) % tuple(uv.ravel()))
        chunks.append(("vn %.6f %.6f %.6f\n" * n) % tuple(np.asarray(nrm, np.float64).ravel()))
        faces = np.repeat(tri, 3, axis=1).ravel()
        chunks.append(("f %d/%d/%d %d/%d/%d %d/%d/%d\n" * len(tri)) % tuple(faces))
        base += n
    atomic_write_bytes(path, "".join(chunks).encode("utf-8"))


def read_obj_positions(path: str | Path) -> dict[str, np.ndarray]:
    """Vertex positions per ``o`` object of an OBJ file (used by tests and tools)."""
    objects: dict[str, list[list[float]]] = {}
    current = None
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        if line.startswith("o "):
            current = line[2:].strip()
            objects[current] = []
        elif line.startswith("v ") and current is not None:
            objects[current].append([float(x) for x in line.split()[1:4]])
    return {k: np.asarray(v, dtype=np.float64).reshape(-1, 3) for k, v in objects.items()}
