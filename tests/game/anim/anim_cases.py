"""Seeded animation and skinning cases, and their outputs recorded from the numpy code
of 2026-12-17 (commit 869aa92, before the JIT kernels): ``golden/anim_869aa92.npz``.

The kernels must give the same results as that code (to 1e-6), so the outputs are kept
as data rather than recomputed from code that may change. The real soldier and guard
models' skeletons, clips and skin weights are stored with them, so a change in the
asset compiler does not move the reference.

Re-record only on purpose (it overwrites the reference)::

    PYTHONPATH=. python -m tests.game.anim.anim_cases record build/assets
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from game.anim.animator import Animator, evaluate_animators
from game.anim.blend import ClipBank, evaluate_batch
from game.anim.clip import Clip
from game.anim.quat import qnormalize
from game.anim.skeleton import Skeleton

GOLDEN = Path(__file__).parent / "golden" / "anim_869aa92.npz"
REAL_NAMES = ("soldier", "guard")


def random_parents(rng: np.random.Generator, joints: int) -> np.ndarray:
    """A random hierarchy, parents before children, with a second root when large."""
    parents = np.array([-1] + [int(rng.integers(0, j)) for j in range(1, joints)], dtype=np.int64)
    if joints > 8:
        parents[joints // 2] = -1
    return parents


def humanoid_parents(joints: int = 60) -> np.ndarray:
    """The bench's 60-joint humanoid: spine and head, arms with 3-joint fingers, legs."""
    parents = [-1, 0, 1, 2, 3, 4]

    def chain(parent: int, length: int) -> int:
        for _ in range(length):
            parents.append(parent)
            parent = len(parents) - 1
        return parent

    for _side in range(2):
        hand = chain(3, 4)
        for _finger in range(5):
            chain(hand, 3)
    for _side in range(2):
        chain(0, 4)
    while len(parents) < joints:
        chain(5, 1)
    return np.array(parents[:joints], dtype=np.int64)


def make_skeleton(parents: np.ndarray, rng: np.random.Generator) -> Skeleton:
    joints = len(parents)
    bind_pos = (rng.normal(size=(joints, 3)) * 0.3).astype(np.float32)
    bind_quat = qnormalize(rng.normal(size=(joints, 4))).astype(np.float32)
    return Skeleton(
        [f"j{i}" for i in range(joints)],
        parents,
        bind_pos,
        bind_quat,
        np.tile(np.eye(4, dtype=np.float32), (joints, 1, 1)),
    )


def random_clip(rng: np.random.Generator, name: str, joints: int, frames: int, **kw) -> Clip:
    """Bone-like tracks: small offsets, rotations that move a little frame to frame, with
    sign flips (shortest path), repeated keys (slerp's lerp branch) and wild jumps."""
    pos = np.cumsum(rng.normal(size=(frames, joints, 3)) * 0.05, axis=0) + rng.normal(size=(1, joints, 3)) * 0.3
    base = qnormalize(rng.normal(size=(1, joints, 4)))
    quat = qnormalize(base + np.cumsum(rng.normal(size=(frames, joints, 4)) * 0.15, axis=0))
    flip = rng.random((frames, joints)) < 0.2
    quat[flip] *= -1
    if frames > 2:
        quat[1] = quat[0]  # equal keys
        quat[2, : joints // 3] = qnormalize(rng.normal(size=(joints // 3, 4)))  # a jump
    return Clip(name, kw.pop("rate", 30.0), pos.astype(np.float32), quat.astype(np.float32), **kw)


def random_rig(seed: int, joints: int, humanoid: bool = False) -> tuple[Skeleton, list[Clip]]:
    rng = np.random.default_rng(seed)
    parents = humanoid_parents(joints) if humanoid else random_parents(rng, joints)
    skeleton = make_skeleton(parents, rng)
    clips = []
    for k, frames in enumerate((31, 1, 12, 25, 2)):
        mask = rng.random(joints) < (1.0 if k == 0 else 0.5)
        clips.append(
            random_clip(
                rng,
                f"c{k}",
                joints,
                frames,
                rate=(30.0, 24.0, 15.0, 30.0, 60.0)[k],
                loop=k in (0, 3),
                priority=(0, 1, 2, 3, 3)[k],
                prioritized=mask,
                fade=(0.0, 0.1, 0.25, 0.2, 0.0)[k],
            )
        )
    return skeleton, clips


RIGS = {  # name -> (seed, joints, humanoid)
    "tiny": (11, 1, False),
    "small": (12, 7, False),
    "random60": (13, 60, False),
    "humanoid60": (14, 60, True),
}


def batch_inputs(seed: int, clips: int, count: int = 16, layers: int = 4) -> tuple[np.ndarray, ...]:
    """(clip, time, weight, loop) for ``count`` characters: times before 0 and past the
    end, weights 0, fading and 1, loop flags overridden on some."""
    rng = np.random.default_rng(seed)
    clip = np.stack([rng.permutation(clips)[:layers] for _ in range(count)]).astype(np.int64)
    time = rng.uniform(-0.5, 3.0, size=(count, layers))
    time[:, 0] = rng.uniform(0.0, 2.0, size=count)
    weight = rng.choice([0.0, 0.25, 0.5, 0.9, 1.0, 1.0], size=(count, layers))
    weight[:3] = [1.0, 0.5, 0.5, 0.5][:layers]  # the bench's fading-layers case
    loop = rng.random((count, layers)) < 0.5
    return clip, time, weight, loop


def scripted_animators(skeleton: Skeleton, clips: list[Clip], seed: int) -> list[Animator]:
    """Animators after play / stop / advance sequences: fades in and out, one-shots ending,
    paused layers, an idle one (bind pose)."""
    rng = np.random.default_rng(seed)
    bank = ClipBank.from_clips(clips)
    names = [c.name for c in clips]
    animators = []
    for k in range(12):
        a = Animator(skeleton, clips, bank)
        for _ in range(1 + k % 4):
            name = names[int(rng.integers(len(names)))]
            a.play(name, time=float(rng.uniform(0, 1)), speed=float(rng.choice([1.0, 0.5, 2.0])))
            a.advance(float(rng.uniform(0.0, 0.3)))
        if k % 3 == 1 and a.instances:
            a.stop(a.instances[0].name)
            a.advance(0.05)
        if k % 5 == 2 and a.instances:
            a.instances[-1].paused = True
            a.advance(0.4)
        animators.append(a)
    animators.append(Animator(skeleton, clips, bank))
    return animators


def real_rig(data: dict, name: str) -> tuple[Skeleton, list[Clip]]:
    """A real model's skeleton and clips from the stored arrays."""
    p = f"{name}."
    skeleton = Skeleton(
        [f"j{i}" for i in range(len(data[p + "parents"]))],
        data[p + "parents"],
        data[p + "bind_pos"],
        data[p + "bind_quat"],
        data[p + "inverse_bind"],
    )
    clips = []
    for k, clip_name in enumerate(str(data[p + "clip_names"]).split(",")):
        c = f"{p}clip{k}."
        rate, loop, priority, fade = data[c + "info"]
        clips.append(
            Clip(
                clip_name,
                float(rate),
                data[c + "pos"],
                data[c + "quat"],
                loop=bool(loop),
                priority=int(priority),
                prioritized=data[c + "mask"],
                fade=float(fade),
            )
        )
    return skeleton, clips


def real_poses(skeleton: Skeleton, clips: list[Clip]) -> list[Animator]:
    """Each clip alone at three times, then the game's mixes (locomotion + aim + fire)."""
    bank = ClipBank.from_clips(clips)
    by_name = {c.name: c for c in clips}
    out = []
    for clip in clips:
        for t in (0.0, 0.37 * clip.duration, clip.duration + 0.1):
            a = Animator(skeleton, clips, bank)
            a.play(clip.name, time=t)
            a.advance(1.0)
            out.append(a)
    base = "patrol" if "patrol" in by_name else "run"
    action = "aim" if "aim" in by_name else "reload"
    for k, dt in enumerate((0.03, 0.1, 0.5)):
        a = Animator(skeleton, clips, bank)
        a.play("idle", time=0.2 * k)
        a.advance(0.3)
        a.play(base)  # fading in over idle
        a.advance(dt)
        a.play(action)
        a.advance(dt)
        a.play("fire")
        a.advance(dt * 0.5)
        a.stop(base)
        a.advance(0.02)
        out.append(a)
    return out


def skin_case(data: dict, name: str) -> list[dict[str, np.ndarray]]:
    """The stored meshes' MD5 weights, bind normals and tangents, GPU influences, and
    today's skinned positions at three of the stored poses."""
    meshes = []
    k = 0
    while f"{name}.mesh{k}.weight_start" in data:
        p = f"{name}.mesh{k}."
        meshes.append({key[len(p) :]: data[key] for key in data if key.startswith(p)})
        k += 1
    return meshes


def record(assets: Path) -> None:
    """Write the reference: today's outputs on every case (see the module docstring)."""
    from game.anim.model import load_model
    from game.anim.skinning import CpuSkin

    out: dict[str, np.ndarray] = {}
    for rig, (seed, joints, humanoid) in RIGS.items():
        skeleton, clips = random_rig(seed, joints, humanoid)
        bank = ClipBank.from_clips(clips)
        clip, time, weight, loop = batch_inputs(seed + 100, len(clips))
        out[f"{rig}.batch"] = evaluate_batch(bank, skeleton, clip, time, weight, loop)
        out[f"{rig}.batch_clip_loop"] = evaluate_batch(bank, skeleton, clip, time, weight)
        animators = scripted_animators(skeleton, clips, seed + 200)
        out[f"{rig}.animators_one"] = np.stack([a.model_matrices() for a in animators])
        out[f"{rig}.animators_batched"] = evaluate_animators(animators)
    for name in REAL_NAMES:
        model = load_model(assets / "models" / f"{name}.swpak")
        sk = model.skeleton
        p = f"{name}."
        out[p + "parents"] = np.asarray(sk.parents)
        out[p + "bind_pos"] = np.asarray(sk.bind_pos)
        out[p + "bind_quat"] = np.asarray(sk.bind_quat)
        out[p + "inverse_bind"] = np.asarray(sk.inverse_bind)
        out[p + "clip_names"] = np.array(",".join(model.clips))
        for k, clip in enumerate(model.clips.values()):
            c = f"{p}clip{k}."
            out[c + "pos"] = np.asarray(clip.pos)
            out[c + "quat"] = np.asarray(clip.quat)
            out[c + "mask"] = np.asarray(clip.prioritized)
            out[c + "info"] = np.array([clip.frame_rate, clip.loop, clip.priority, clip.fade], np.float64)
        skeleton, clips = real_rig(out, name)
        animators = real_poses(skeleton, clips)
        out[p + "poses_one"] = np.stack([a.model_matrices() for a in animators])
        out[p + "poses_batched"] = evaluate_animators(animators)
        for k, mesh in enumerate(model.meshes):
            m = f"{p}mesh{k}."
            for key in ("weight_start", "weight_count", "weight_joint", "weight_bias", "weight_pos"):
                out[m + key] = np.asarray(mesh.weights[key])
            out[m + "normals"] = np.asarray(mesh.normals)
            out[m + "tangents"] = np.asarray(mesh.tangents)
            out[m + "skin_joints"] = np.asarray(mesh.skin_joints)
            out[m + "skin_weights"] = np.asarray(mesh.skin_weights)
            skin = CpuSkin.from_pack_mesh({**mesh.weights, "triangles": mesh.triangles}, sk.num_joints)
            poses = out[p + "poses_one"][[0, len(animators) // 2, -1]].astype(np.float64)
            out[m + "positions"] = skin.positions(poses).astype(np.float32)
    GOLDEN.parent.mkdir(exist_ok=True)
    np.savez_compressed(GOLDEN, **out)
    print(f"wrote {GOLDEN} ({GOLDEN.stat().st_size // 1024} KiB, {len(out)} arrays)")


if __name__ == "__main__" and sys.argv[1:2] == ["record"]:
    record(Path(sys.argv[2]))
