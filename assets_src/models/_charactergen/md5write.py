"""Writing MD5Version 10 text (meshes and animations), the anim.toml and PNG textures.

Numbers are written with six decimals and no negative zero, so the output is
byte-for-byte repeatable. Quaternions are stored as x, y, z with w <= 0 (the reader
rebuilds w = -sqrt(1 - x^2 - y^2 - z^2)), negating a quaternion whose w is positive.
"""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

from .clips import FPS, Clip
from .geometry import MeshData
from .mathutil import qmul, qrot
from .skeleton import Skeleton

COMMANDLINE = "assets_src/generate_characters.py"


def num(v: float) -> str:
    s = f"{float(v):.6f}"
    return "0.000000" if s == "-0.000000" else s


def vec(v) -> str:
    return "( " + " ".join(num(x) for x in v) + " )"


def stored_xyz(q: np.ndarray) -> np.ndarray:
    """The x, y, z an MD5 file stores for q: the sign is chosen so that w <= 0."""
    q = q / np.linalg.norm(q)
    return -q[:3] if q[3] > 0 else q[:3]


def atomic_write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def md5mesh_text(sk: Skeleton, meshes: list[MeshData]) -> str:
    out = ["MD5Version 10", f'commandline "{COMMANDLINE}"', "", f"numJoints {len(sk.names)}",
           f"numMeshes {len(meshes)}", "", "joints {"]
    for j, name in enumerate(sk.names):
        p = sk.parents[j]
        comment = sk.names[p] if p >= 0 else ""
        out.append(f'\t"{name}"\t{p} {vec(sk.bind[j])} {vec(stored_xyz(np.array([0, 0, 0, 1.0])))}\t\t// {comment}')
    out.append("}")
    for mesh in meshes:
        out += ["", "mesh {", f"\t// meshes: {mesh.name}", f'\tname "{mesh.name}"', f'\tshader "{mesh.shader}"', "",
                f"\tnumverts {len(mesh.positions)}"]
        start = 0
        for i, (uv, w) in enumerate(zip(mesh.uvs, mesh.weights)):
            out.append(f"\tvert {i} {vec(uv)} {start} {len(w)}")
            start += len(w)
        out += ["", f"\tnumtris {len(mesh.triangles)}"]
        out += [f"\ttri {i} {a} {b} {c}" for i, (a, b, c) in enumerate(mesh.triangles)]
        out += ["", f"\tnumweights {start}"]
        k = 0
        for pos, w in zip(mesh.positions, mesh.weights):
            for joint, bias in w:
                # bind joint rotations are the identity: the offset is the weight position
                out.append(f"\tweight {k} {joint} {num(bias)} {vec(pos - sk.bind[joint])}")
                k += 1
        out.append("}")
    return "\n".join(out) + "\n"


class Skinner:
    """Skins the meshes' vertices for a model-space pose (used for bounds and floor contact)."""

    def __init__(self, sk: Skeleton, meshes: list[MeshData], solid_meshes: int | None = None) -> None:
        """solid_meshes: how many leading meshes count for floor contact (not the weapon)."""
        self.joint, self.bias, self.offset, self.vertex = [], [], [], []
        count = 0
        self.body_count = sum(len(m.positions) for m in meshes[:solid_meshes])
        for mesh in meshes:
            for pos, w in zip(mesh.positions, mesh.weights):
                for joint, bias in w:
                    self.joint.append(joint)
                    self.bias.append(bias)
                    self.offset.append(pos - sk.bind[joint])
                    self.vertex.append(count)
                count += 1
        self.joint = np.array(self.joint)
        self.bias = np.array(self.bias)
        self.offset = np.array(self.offset)
        self.vertex = np.array(self.vertex)
        self.count = count

    def skin(self, Q: np.ndarray, P: np.ndarray) -> np.ndarray:
        q = Q[self.joint]
        u = q[:, :3]
        t = 2.0 * np.cross(u, self.offset)
        rotated = self.offset + q[:, 3:4] * t + np.cross(u, t)
        contrib = (P[self.joint] + rotated) * self.bias[:, None]
        out = np.zeros((self.count, 3))
        np.add.at(out, self.vertex, contrib)
        return out


def compose(sk: Skeleton, lp: np.ndarray, lq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Model-space transforms from parent-relative ones: Q = Qp * q, P = Pp + Qp * p."""
    Q = np.zeros_like(lq)
    P = np.zeros_like(lp)
    for j, p in enumerate(sk.parents):
        if p < 0:
            Q[j], P[j] = lq[j], lp[j]
        else:
            Q[j] = qmul(Q[p], lq[j])
            P[j] = P[p] + qrot(Q[p], lp[j])
    return Q, P


def md5anim_text(sk: Skeleton, clip: Clip, local_frames: list[tuple[np.ndarray, np.ndarray]],
                 bounds: list[tuple[np.ndarray, np.ndarray]]) -> str:
    animated = set(sk.subtree(clip.root)) if clip.root else set(range(len(sk.names)))
    flags, starts, cursor = [], [], 0
    for j in range(len(sk.names)):
        f = 63 if j in animated else 0
        flags.append(f)
        starts.append(cursor if f else 0)
        cursor += 6 if f else 0
    out = ["MD5Version 10", f'commandline "{COMMANDLINE}"', "", f"numFrames {len(local_frames)}",
           f"numJoints {len(sk.names)}", f"frameRate {FPS}", f"numAnimatedComponents {cursor}", "",
           "hierarchy {"]
    for j, name in enumerate(sk.names):
        p = sk.parents[j]
        out.append(f'\t"{name}"\t{p} {flags[j]} {starts[j]}\t// {sk.names[p] if p >= 0 else ""}')
    out += ["}", "", "bounds {"]
    out += [f"\t{vec(lo)} {vec(hi)}" for lo, hi in bounds]
    out += ["}", "", "baseframe {"]
    identity = stored_xyz(np.array([0, 0, 0, 1.0]))
    out += [f"\t{vec(sk.offset(name) if sk.parents[j] >= 0 else sk.bind[j])} {vec(identity)}"
            for j, name in enumerate(sk.names)]
    out.append("}")
    for f, (lp, lq) in enumerate(local_frames):
        out += ["", f"frame {f} {{"]
        for j in range(len(sk.names)):
            if flags[j]:
                out.append("\t" + " ".join(num(x) for x in np.concatenate([lp[j], stored_xyz(lq[j])])))
        out.append("}")
    return "\n".join(out) + "\n"


def anim_toml_text(model: str, clips: list[Clip]) -> str:
    out = [f"# {model}: how each animation is played and blended.",
           "# Written by assets_src/generate_characters.py; the animation blender edits it (keeping comments).",
           "# priority 0..4 (higher overrides lower on its prioritized joints; \"name/**\" = that joint and",
           "# everything below it), loop, fade = cross-fade seconds when it starts and stops.",
           "", "[model]", "scale = 0.0254               # MD5 inches to metres"]
    for clip in clips:
        out += ["", f"[animations.{clip.name}]", f"priority = {clip.priority}",
                f"loop = {'true' if clip.loop else 'false'}"]
        if clip.prioritized is not None:
            out.append("prioritized = [" + ", ".join(f'"{p}"' for p in clip.prioritized) + "]")
        out.append(f"fade = {clip.fade}")
    return "\n".join(out) + "\n"


def png_bytes(pixels: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(pixels, "RGB").save(buf, format="PNG", compress_level=9)
    return buf.getvalue()
