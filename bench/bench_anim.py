"""Animation and skinning (issue 14, targets 1-3), each beside its baseline in the same run.

- figures marked "cpu" are this thread's CPU time (one core's cost even while other
  processes take the cores); the others wall time, best of several runs;
- sample + blend + local-to-model, 100 characters x 60 joints x 3 layers: the top layer
  at weight 1, and layers 1-2 fading at 0.5 (all three sampled and blended); numba on
  one core (target <= 1.5 ms), and over all cores; the baseline is today's numpy code
  (``sample_blended`` + ``compose_matrices``, still the fallback without numba);
- local-to-model alone, 100 characters (2x ozz's 0.10 ms: <= 0.2 ms), kernel vs numpy
  ``compose_matrices`` (blending is fused with sampling in the kernel: no figure alone);
- one character, ``Animator.model_matrices`` (target <= 30 us), kernels vs numpy;
- 1024 characters over all cores (ozz: about 1.6 ms on 2 cores);
- skinning 100k vertices x 4 influences, every weight: positions, and positions +
  normals + tangents (target >= 40 M vertices/s on one core); baselines: the sparse
  product with face-recomputed normals (the code before), gather + einsum, the seed loop;
- the kernels' compile time into an empty cache and their load time from it (a second
  start), each in a fresh process.

    python -m bench anim
"""

from __future__ import annotations

import copy
import dataclasses
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def best_time(fn, repeats: int = 7, inner: int = 1, clock=time.perf_counter) -> float:
    """Best mean seconds per call (wall clock by default): the least noisy estimate on a
    shared machine."""
    best = float("inf")
    for _ in range(repeats):
        start = clock()
        for _ in range(inner):
            fn()
        best = min(best, (clock() - start) / inner)
    return best


def cpu_time(fn, repeats: int = 7, inner: int = 1) -> float:
    """Best mean CPU seconds of this thread per call: one core's cost even where other
    processes take the cores (single-threaded code only)."""
    return best_time(fn, repeats, inner, time.thread_time)


def workload(characters: int = 100, seed: int = 3):
    """bench_md5's workload: three clips (31, 25, 16 frames, a key on every joint every
    frame), clip k overriding joints 10k and up; per character one time per layer."""
    from bench.bench_md5 import humanoid_skeleton
    from game.anim.blend import ClipBank
    from game.anim.clip import Clip
    from game.anim.quat import qnormalize

    skeleton = humanoid_skeleton(60)
    joints = skeleton.num_joints
    rng = np.random.default_rng(seed)
    clips = []
    for k, (priority, frames) in enumerate(((0, 31), (1, 25), (3, 16))):
        mask = np.zeros(joints, bool)
        mask[k * 10 :] = True
        pos = rng.normal(size=(frames, joints, 3)).astype(np.float32)
        quat = qnormalize(rng.normal(size=(frames, joints, 4))).astype(np.float32)
        clips.append(Clip(f"c{k}", 30.0, pos, quat, priority=priority, prioritized=mask))
    bank = ClipBank.from_clips(clips)
    clip = np.tile(np.arange(3), (characters, 1))
    times = rng.random((characters, 3))
    return skeleton, clips, bank, clip, times


def bench_animation(figures: dict) -> None:
    from game.anim import blend, jit
    from game.anim.animator import Animator
    from game.anim.blend import evaluate_batch, sample_blended
    from game.anim.skeleton import compose_matrices

    k = jit.kernels()
    figures["jit_kernels"] = jit.stats.get("outcome", "?")
    skeleton, clips, bank, clip, times = workload(100)
    cases = {"top layer at 1": np.ones((100, 3)), "layers 1-2 fading at 0.5": np.tile([1.0, 0.5, 0.5], (100, 1))}
    for label, weight in cases.items():

        def numpy_path(weight=weight) -> np.ndarray:
            pos, quat = sample_blended(bank, clip, times, weight)
            return compose_matrices(skeleton.parents, skeleton.levels, pos, quat)

        t_numpy = best_time(numpy_path, 3, 2)
        c_numpy = cpu_time(numpy_path, 3, 2)
        figures[f"anim_100x60x3_{label}: numpy baseline ms"] = t_numpy * 1e3
        figures[f"anim_100x60x3_{label}: numpy baseline cpu ms"] = c_numpy * 1e3
        if k is None:
            continue
        saved = blend.PARALLEL_FROM
        try:
            blend.PARALLEL_FROM = 10**9
            t_one = best_time(lambda weight=weight: evaluate_batch(bank, skeleton, clip, times, weight), 9, 10)
            c_one = cpu_time(lambda weight=weight: evaluate_batch(bank, skeleton, clip, times, weight), 9, 10)
            blend.PARALLEL_FROM = 1
            t_all = best_time(lambda weight=weight: evaluate_batch(bank, skeleton, clip, times, weight), 9, 10)
        finally:
            blend.PARALLEL_FROM = saved
        np.testing.assert_allclose(evaluate_batch(bank, skeleton, clip, times, weight), numpy_path(), atol=1e-5)
        figures[f"anim_100x60x3_{label}: numba 1 core ms (target <= 1.5)"] = t_one * 1e3
        figures[f"anim_100x60x3_{label}: numba 1 core cpu ms (target <= 1.5)"] = c_one * 1e3
        figures[f"anim_100x60x3_{label}: numba {os.cpu_count()} cores ms"] = t_all * 1e3
        figures[f"anim_100x60x3_{label}: speedup 1 core vs numpy (cpu)"] = c_numpy / c_one
    # one character through the Animator (bookkeeping included): layers 1-2 half faded in
    fading = [dataclasses.replace(c, fade=1.0 if k else 0.0) for k, c in enumerate(clips)]
    animator = Animator(skeleton, fading)
    for c in fading:
        animator.play(c.name, time=0.3)
    for inst in animator.instances:
        inst.age = 0.5
    assert [round(i.weight(), 3) for i in animator.layers()] == [1.0, 0.5, 0.5]
    t_kernel = best_time(animator.model_matrices, 9, 200)
    c_kernel = cpu_time(animator.model_matrices, 9, 200)
    saved_kernels = jit.kernels
    try:
        jit.kernels = lambda wait=None: None
        c_numpy_one = cpu_time(animator.model_matrices, 5, 20)
    finally:
        jit.kernels = saved_kernels
    if k is not None:
        figures["anim_one_character_us (Animator.model_matrices, 3 fading layers; target <= 30)"] = t_kernel * 1e6
        figures["anim_one_character_cpu_us (target <= 30)"] = c_kernel * 1e6
    figures["anim_one_character_cpu_us: numpy baseline"] = c_numpy_one * 1e6
    if k is not None:
        figures["anim_one_character: speedup vs numpy (cpu)"] = c_numpy_one / c_kernel
        skeleton, clips, bank, clip, times = workload(1024, seed=4)
        weight = np.tile([1.0, 0.5, 0.5], (1024, 1))
        t_1024 = best_time(lambda: evaluate_batch(bank, skeleton, clip, times, weight), 7, 3)
        figures[f"anim_1024_characters_fading_ms ({os.cpu_count()} cores; ozz about 1.6 on 2)"] = t_1024 * 1e3


def bench_compose(figures: dict) -> None:
    """Local-to-model alone (the issue's third stage), 100 characters x 60 joints: the
    kernels' quaternion-translation composition beside the numpy ``compose_matrices``."""
    from numba import njit

    from game.anim import jit, kernels
    from game.anim.quat import qnormalize
    from game.anim.skeleton import compose_matrices

    if jit.kernels() is None:
        return
    skeleton = workload(1)[0]
    rng = np.random.default_rng(5)
    pos = rng.normal(size=(100, skeleton.num_joints, 3)).astype(np.float32)
    quat = qnormalize(rng.normal(size=(100, skeleton.num_joints, 4))).astype(np.float32)
    local = np.ascontiguousarray(np.concatenate([pos, quat], axis=2), np.float64)
    parents = np.asarray(skeleton.parents, np.int64)
    compose = kernels.compose

    @njit
    def compose_all(parents, local, out, scratch):
        for n in range(local.shape[0]):
            compose(parents, local[n], scratch, out, n)

    out = np.empty((100, skeleton.num_joints, 4, 4))
    scratch = np.empty((skeleton.num_joints, 7))
    compose_all(parents, local, out, scratch)
    np.testing.assert_allclose(out, compose_matrices(skeleton.parents, skeleton.levels, pos, quat), atol=2e-5)
    c_numpy = cpu_time(lambda: compose_matrices(skeleton.parents, skeleton.levels, pos, quat), 5, 3)
    c_kernel = cpu_time(lambda: compose_all(parents, local, out, scratch), 9, 20)
    figures["local_to_model_100x60: numpy compose_matrices cpu ms (baseline)"] = c_numpy * 1e3
    figures["local_to_model_100x60: numba cpu ms (ozz 0.10; 2x ozz: target <= 0.2)"] = c_kernel * 1e3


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


def face_normals(skin, positions: np.ndarray) -> np.ndarray:
    """The CPU normals before issue 14 (area-weighted face normals, a second sparse
    product), kept here as the baseline."""
    import scipy.sparse as sp

    tri = skin.triangles
    incidence = sp.csr_matrix(
        (np.ones(3 * len(tri)), (tri.ravel(), np.repeat(np.arange(len(tri)), 3))), shape=(skin.num_verts, len(tri))
    )
    a, b, c = positions[tri[:, 0]], positions[tri[:, 1]], positions[tri[:, 2]]
    summed = incidence @ np.cross(b - a, c - a)
    length = np.linalg.norm(summed, axis=-1, keepdims=True)
    return summed / np.where(length > 0, length, 1.0)


def bench_skinning(figures: dict) -> None:
    from game.anim import jit
    from game.anim.quat import qnormalize, qrot, transform_matrices
    from game.anim.skinning import CpuSkin

    verts, joints = 100_000, 60
    start, count, joint, bias, wpos, tris = synthetic_mesh(verts, joints, 4)
    rng = np.random.default_rng(1)
    pos = rng.normal(size=(joints, 3))
    quat = qnormalize(rng.normal(size=(joints, 4)))
    mats = transform_matrices(pos, quat)
    normals = qnormalize(rng.normal(size=(verts, 3))).astype(np.float32)
    tangents = np.concatenate([qnormalize(rng.normal(size=(verts, 3))), np.ones((verts, 1))], 1).astype(np.float32)
    inverse_bind = np.tile(np.eye(4, dtype=np.float32), (joints, 1, 1))
    skin = CpuSkin(
        start, count, joint, bias, wpos, tris, joints, normals=normals, tangents=tangents, inverse_bind=inverse_bind
    )
    mats32 = mats.astype(np.float32)
    stacked = mats[:, :3, :].transpose(0, 2, 1).reshape(4 * joints, 3)
    matrix = skin.matrix
    t_sparse = cpu_time(lambda: matrix @ stacked, 5, 3)
    t_sparse_normals = cpu_time(lambda: face_normals(skin, matrix @ stacked), 3, 1)
    figures["skin_100k_x4: sparse positions (baseline) Mverts/s per core (cpu)"] = verts / t_sparse / 1e6
    figures["skin_100k_x4: sparse positions + face normals (baseline) Mverts/s per core (cpu)"] = (
        verts / t_sparse_normals / 1e6
    )

    j4, b4, w4, m34 = joint.reshape(verts, 4), bias.reshape(verts, 4), wpos.reshape(verts, 4, 3), mats[:, :3, :]

    def gather_einsum() -> np.ndarray:
        g = m34[j4]  # (V, 4, 3, 4)
        return np.einsum("vk,vkij,vkj->vi", b4, g[..., :3], w4) + np.einsum("vk,vki->vi", b4, g[..., 3])

    figures["skin_100k_x4: numpy gather + einsum positions Mverts/s"] = verts / best_time(gather_einsum, 3) / 1e6
    loop_verts = 1_000

    def seed_loop() -> None:  # the seed's per-vertex, per-weight loop
        out = np.zeros((loop_verts, 3))
        for v in range(loop_verts):
            for w in range(start[v], start[v] + count[v]):
                j = joint[w]
                out[v] += bias[w] * (pos[j] + qrot(quat[j], wpos[w]))

    figures["skin_100k_x4: seed loop Mverts/s"] = loop_verts / best_time(seed_loop, 1) / 1e6
    if jit.kernels() is None:
        return
    np.testing.assert_allclose(skin.positions(mats), matrix @ stacked, atol=1e-9)
    t_exact = cpu_time(lambda: skin.positions(mats), 7, 3)
    t_skin = cpu_time(lambda: skin.skin(mats32), 9, 5)
    no_tangents = copy.copy(skin)  # the same mesh without its tangents
    no_tangents.bind_tangents = None
    t_skin_normals = cpu_time(lambda: no_tangents.skin(mats32), 9, 5)
    t_skin_wall = best_time(lambda: skin.skin(mats32), 9, 5)
    t_skin_all = best_time(lambda: skin.skin(mats32, parallel=True), 9, 5)
    figures["skin_100k_x4: numba exact positions (float64) Mverts/s per core (cpu)"] = verts / t_exact / 1e6
    figures["skin_100k_x4: numba positions + normals Mverts/s per core (cpu; target >= 40)"] = (
        verts / t_skin_normals / 1e6
    )
    figures["skin_100k_x4: numba positions + normals + tangents Mverts/s per core (cpu; target >= 40)"] = (
        verts / t_skin / 1e6
    )
    figures["skin_100k_x4: numba positions + normals + tangents, 1 core wall Mverts/s"] = verts / t_skin_wall / 1e6
    figures[f"skin_100k_x4: numba positions + normals + tangents, {os.cpu_count()} cores Mverts/s"] = (
        verts / t_skin_all / 1e6
    )
    figures["skin_100k_x4: speedup with normals vs the baseline (cpu)"] = t_sparse_normals / t_skin


def bench_jit(figures: dict) -> None:
    """Compile into an empty cache, then load from it, each in a fresh process."""
    code = (
        "import time; t = time.perf_counter()\n"
        "from game.anim import jit\n"
        "ok = jit.kernels(wait=True) is not None\n"
        "print(time.perf_counter() - t, jit.stats.get('import_s', 0), ok)\n"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(REPO)}
        runs = []
        for _ in range(3):
            done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=REPO)
            if done.returncode != 0 or not done.stdout.split():
                figures["jit"] = f"failed: {done.stderr[-300:]}"
                return
            total, imported, ok = done.stdout.split()
            if ok != "True":
                figures["jit"] = "numba not available: numpy fallback"
                return
            runs.append((float(total), float(imported)))
    figures["jit_first_start_compile_s (empty cache, whole load)"] = runs[0][0]
    figures["jit_second_start_load_s (from the cache)"] = min(r[0] for r in runs[1:])
    figures["jit_second_start_numba_import_s"] = min(r[1] for r in runs[1:])


def run() -> dict:
    figures: dict = {}
    bench_animation(figures)
    bench_compose(figures)
    bench_skinning(figures)
    bench_jit(figures)
    return figures


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key:<90} {value:,.4g}" if isinstance(value, float) else f"{key:<90} {value}")
