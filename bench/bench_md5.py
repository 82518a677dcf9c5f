"""MD5 pipeline benchmarks (issue 2's targets), each against a baseline in the same run.

- pack open + touch every array vs parsing the same MD5 text (target >= 100x)
- CPU skinning, 4 influences: sparse product vs the seed's per-vertex loop and a plain
  numpy gather + einsum (target >= 10 M vertices/s and >= 1000x the loop)
- sample + blend (3 layers) + compose: one character of 60 joints, and 100 of them
  batched (target <= 2 ms for the batch)
- a no-op rebuild of assets_src (target <= 0.5 s)

    .venv/bin/python -m bench md5
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from game.anim.animator import Animator, evaluate_animators
from game.anim.blend import ClipBank, evaluate_batch
from game.anim.clip import Clip
from game.anim.quat import qnormalize, qrot, transform_matrices
from game.anim.skeleton import Skeleton
from game.anim.skinning import CpuSkin
from game.assets.pack import open_pack

REPO = Path(__file__).resolve().parents[1]
REAL = REPO.parent / "shared" / "assets_real"


def best_time(fn, repeats: int = 5, inner: int = 1) -> float:
    """Best mean seconds per call: the least noisy estimate on a shared machine."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            fn()
        best = min(best, (time.perf_counter() - start) / inner)
    return best


def bench_pack_vs_parse(figures: dict) -> None:
    from game.assets.pack import write_pack
    from tools.asset_compiler.errors import BuildWarnings
    from tools.asset_compiler.jobs import BuildJob
    from tools.asset_compiler.model.bake import bake
    from tools.asset_compiler.model.md5 import parse_md5anim, parse_md5mesh

    folder = REAL / "unv_human" if (REAL / "unv_human").is_dir() else None
    if folder is None:
        figures["pack_vs_parse"] = "skipped: ../shared/assets_real missing"
        return
    tmp = Path(tempfile.mkdtemp())
    try:
        job = BuildJob("model", "unv_human", "m.swpak", (), {"folder": str(folder)})
        meta, arrays = bake(job, BuildWarnings())
        pack_path = tmp / "m.swpak"
        write_pack(pack_path, meta, arrays)
        mesh_file, anims = folder / "body.md5mesh", sorted(folder.glob("*.md5anim"))

        def parse() -> None:
            parse_md5mesh(mesh_file)
            for a in anims:
                parse_md5anim(a).local_tracks()

        def open_touch(verify: bool) -> None:
            with open_pack(pack_path, verify=verify) as pack:
                for name in pack:
                    pack[name].sum()

        t_parse = best_time(parse, 3)
        t_open = best_time(lambda: open_touch(True), 10, 5)
        t_open_fast = best_time(lambda: open_touch(False), 10, 5)
        figures["parse_md5_text_ms (unv_human mesh + 2 anims)"] = t_parse * 1e3
        figures["open_pack_touch_all_ms (checksums on)"] = t_open * 1e3
        figures["open_pack_touch_all_ms (checksums off)"] = t_open_fast * 1e3
        figures["open_vs_parse_speedup (target >= 100)"] = t_parse / t_open
    finally:
        shutil.rmtree(tmp)


def synthetic_mesh(verts: int, joints: int, influences: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    count = np.full(verts, influences)
    start = np.arange(verts) * influences
    joint = rng.integers(0, joints, verts * influences)
    bias = rng.random(verts * influences) + 0.1
    bias /= np.repeat(np.add.reduceat(bias, start), influences)
    wpos = rng.normal(size=(verts * influences, 3))
    tris = np.stack([np.arange(verts - 2), np.arange(1, verts - 1), np.arange(2, verts)], axis=1)
    return start, count, joint, bias, wpos, tris


def bench_skinning(figures: dict) -> None:
    verts, joints = 100_000, 60
    start, count, joint, bias, wpos, tris = synthetic_mesh(verts, joints, 4)
    rng = np.random.default_rng(1)
    pos = rng.normal(size=(joints, 3))
    quat = qnormalize(rng.normal(size=(joints, 4)))
    mats = transform_matrices(pos, quat)
    skin = CpuSkin(start, count, joint, bias, wpos, tris, joints)
    t_sparse = best_time(lambda: skin.positions(mats), 5, 3)

    j4 = joint.reshape(verts, 4)
    b4 = bias.reshape(verts, 4)
    w4 = wpos.reshape(verts, 4, 3)
    m34 = mats[:, :3, :]

    def gather_einsum() -> np.ndarray:
        g = m34[j4]  # (V, 4, 3, 4)
        return np.einsum("vk,vkij,vkj->vi", b4, g[..., :3], w4) + np.einsum("vk,vki->vi", b4, g[..., 3])

    t_einsum = best_time(gather_einsum, 3)
    np.testing.assert_allclose(gather_einsum(), skin.positions(mats), atol=1e-9)

    loop_verts = 2_000

    def seed_loop() -> None:  # the seed's per-vertex, per-weight loop
        out = np.zeros((loop_verts, 3))
        for v in range(loop_verts):
            for w in range(start[v], start[v] + count[v]):
                j = joint[w]
                out[v] += bias[w] * (pos[j] + qrot(quat[j], wpos[w]))

    t_loop = best_time(seed_loop, 1) / loop_verts * verts
    figures["skinning_sparse_Mverts_per_s (target >= 10)"] = verts / t_sparse / 1e6
    figures["skinning_gather_einsum_Mverts_per_s"] = verts / t_einsum / 1e6
    figures["skinning_seed_loop_Mverts_per_s"] = verts / t_loop / 1e6
    figures["skinning_sparse_vs_loop (target >= 1000)"] = t_loop / t_sparse
    figures["skinning_sparse_vs_einsum"] = t_einsum / t_sparse


def humanoid_skeleton(joints: int = 60) -> Skeleton:
    """A 60-joint humanoid: spine and head, two arms with five 3-joint fingers, two legs."""
    parents = [-1, 0, 1, 2, 3, 4]  # hips, spine x3, neck, head

    def chain(parent: int, length: int) -> int:
        for _ in range(length):
            parents.append(parent)
            parent = len(parents) - 1
        return parent

    for _side in range(2):
        hand = chain(3, 4)  # clavicle, upper, lower, hand
        for _finger in range(5):
            chain(hand, 3)
    for _side in range(2):
        chain(0, 4)  # thigh, shin, foot, toe
    while len(parents) < joints:
        chain(5, 1)  # head props (jaw, eyes...)
    parents = np.array(parents[:joints])
    names = [f"j{i}" for i in range(joints)]
    eye = np.tile(np.eye(4, dtype=np.float32), (joints, 1, 1))
    return Skeleton(
        names, parents, np.zeros((joints, 3), np.float32), np.tile(np.array([0, 0, 0, 1], np.float32), (joints, 1)), eye
    )


def bench_animation(figures: dict) -> None:
    skeleton = humanoid_skeleton(60)
    joints = skeleton.num_joints
    rng = np.random.default_rng(3)
    clips = []
    for k, (priority, frames) in enumerate(((0, 31), (1, 25), (3, 16))):
        mask = np.zeros(joints, bool)
        mask[k * 10 :] = True
        clips.append(
            Clip(
                f"c{k}",
                30.0,
                rng.normal(size=(frames, joints, 3)).astype(np.float32),
                qnormalize(rng.normal(size=(frames, joints, 4))).astype(np.float32),
                priority=priority,
                prioritized=mask,
            )
        )
    bank = ClipBank.from_clips(clips)
    animators = []
    for _ in range(100):
        a = Animator(skeleton, clips, bank)
        for c in clips:
            a.play(c.name, time=float(rng.random()))
        animators.append(a)
    clip = np.tile(np.arange(3), (100, 1))
    times = rng.random((100, 3))
    weight = np.ones((100, 3))
    t_one = best_time(lambda: animators[0].model_matrices(), 5, 20)
    t_batch_arrays = best_time(lambda: evaluate_batch(bank, skeleton, clip, times, weight), 5, 10)
    t_batch = best_time(lambda: evaluate_animators(animators), 5, 10)
    t_serial = best_time(lambda: [a.model_matrices() for a in animators], 3, 1)
    figures["anim_one_character_us (60 joints, 3 layers)"] = t_one * 1e6
    figures["anim_100_characters_batched_ms (target <= 2)"] = t_batch_arrays * 1e3
    figures["anim_100_characters_with_animator_bookkeeping_ms"] = t_batch * 1e3
    figures["anim_100_characters_one_by_one_ms"] = t_serial * 1e3
    figures["anim_batched_vs_one_by_one"] = t_serial / t_batch


def bench_noop_rebuild(figures: dict) -> None:
    src = REPO / "assets_src"
    if not src.is_dir():
        figures["noop_rebuild_s"] = "skipped: no assets_src"
        return
    out = Path(tempfile.mkdtemp())
    try:
        cmd = [sys.executable, "-m", "tools.asset_compiler.cli", "build", str(src), "-o", str(out), "-q", "-j", "2"]
        first = time.perf_counter()
        subprocess.run(cmd, check=True, cwd=REPO)
        figures["clean_build_s (-j 2)"] = time.perf_counter() - first
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            subprocess.run(cmd, check=True, cwd=REPO)
            best = min(best, time.perf_counter() - start)
        figures["noop_rebuild_s (target <= 0.5, whole process)"] = best
    finally:
        shutil.rmtree(out)


def run() -> dict:
    figures: dict = {}
    bench_pack_vs_parse(figures)
    bench_skinning(figures)
    bench_animation(figures)
    bench_noop_rebuild(figures)
    return figures


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key:<58} {value:,.4g}" if isinstance(value, float) else f"{key:<58} {value}")
