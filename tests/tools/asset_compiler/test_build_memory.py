"""What keeps a build's memory flat in the number of jobs (issue 14, "Builds"), checked as
behaviour rather than measured: a model bake loads no library it does not use (numba
was most of a worker's 270 MiB), a bake leaves no reference cycle holding its pack
until the next full collection, and reading a source does not allocate its limit.
The figures themselves are in ``python -m bench build``."""

from __future__ import annotations

import gc
import io
import os
import shutil
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np

from game.assets.fileio import read_at_most
from tests.tools.asset_compiler.test_build_speed import source_tree
from tools.asset_compiler.build import bake_to_bytes, discover_jobs
from tools.asset_compiler.model.md5 import parse_md5mesh
from tools.asset_compiler.state import BuildState

REPO = Path(__file__).resolve().parents[3]
SOLDIER = REPO / "assets_src" / "models" / "soldier"
UNUSED_BY_A_MODEL_BAKE = ("numba", "llvmlite", "trimesh", "pymeshlab", "networkx", "game.particles")


def test_a_model_job_imports_no_numba_nor_mesh_library(tmp_path):
    """The worker's entry (run_job) on a real model: numba's import alone was 70 MiB of a
    worker and its kernels as much again, for a product the sparse one does as fast."""
    folder = tmp_path / "src" / "models" / "soldier"
    shutil.copytree(SOLDIER, folder)
    code = (
        "import sys\n"
        "from tools.asset_compiler.build import discover_jobs, run_job\n"
        "from tools.asset_compiler.state import BuildState\n"
        f"jobs = discover_jobs({str(tmp_path / 'src')!r}, BuildState())\n"
        f"results = [run_job(job, {str(tmp_path / 'out')!r}) for job in jobs]\n"
        "assert [r.status for r in results] == ['built'], [r.error for r in results]\n"
        f"print([m for m in {UNUSED_BY_A_MODEL_BAKE!r} if m in sys.modules])\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("SWEETWATER_JIT", None)  # numba enabled, as a user's build has it
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True)
    assert result.stdout.strip().splitlines()[-1:] == ["[]"], result.stdout + result.stderr


def test_the_bake_skins_as_the_kernels_do():
    """compiled=False (the bake's sparse product) and the numba kernels agree on the real model."""
    from game.anim import jit
    from game.anim.skinning import CpuSkin
    from tools.asset_compiler.model.bake import bake_folder

    model = parse_md5mesh(SOLDIER / "soldier.md5mesh")
    mats = np.tile(np.eye(4), (2, model.num_joints, 1, 1))
    mats[1, :, :3, 3] = np.linspace(-1.0, 1.0, model.num_joints * 3).reshape(-1, 3)
    for mesh in model.meshes:
        skin = CpuSkin(
            mesh.weight_start,
            mesh.weight_count,
            mesh.weight_joint,
            mesh.weight_bias,
            mesh.weight_pos,
            mesh.triangles,
            model.num_joints,
        )
        np.testing.assert_allclose(skin.positions(mats, compiled=False), skin.positions(mats), rtol=0, atol=1e-12)
    meta, arrays = bake_folder(SOLDIER)
    assert meta["kind"] == "model" and arrays
    assert jit.kernels() is None or "numba" in sys.modules  # the kernels above ran where numba loads


def test_a_bake_leaves_no_memory_to_the_collector(tmp_path):
    """Every kind: what a bake allocated is freed when its last reference goes, not at the
    next full collection (a class made per call held the pack's arrays, a pack per job,
    until one came). The bound is on the bytes a collection frees: a full collection also
    empties the interpreter's free lists (tens of KiB), and small cycles (a recursive
    closure) free next to nothing, where the soldier's pack is megabytes."""
    src = source_tree(tmp_path / "src", 1)
    shutil.copytree(SOLDIER, src / "models" / "soldier")  # a pack of 3.7 MB, its textures in it
    jobs = discover_jobs(src, BuildState())
    assert {job.kind for job in jobs} == {"level", "model", "particle", "sound", "texture"}
    for job in jobs:  # first bakes: imports and caches made once per process
        assert bake_to_bytes(job)[0].status == "built"
    gc.collect()
    gc.disable()
    tracemalloc.start()
    try:
        for job in jobs:
            result, data = bake_to_bytes(job)
            assert result.status == "built" and data
            del result, data
            before = tracemalloc.get_traced_memory()[0]
            gc.collect()
            assert before - tracemalloc.get_traced_memory()[0] < 1 << 20, job.output
    finally:
        tracemalloc.stop()
        gc.enable()


def test_reading_a_source_allocates_its_size_not_its_limit(tmp_path):
    from tools.asset_compiler.sources import read_source_bytes

    path = tmp_path / "a.md5mesh"
    path.write_bytes(b"x" * 1000)
    tracemalloc.start()
    try:
        assert read_source_bytes(path, 256 << 20, "an MD5 file") == b"x" * 1000
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1 << 20, peak


def test_read_at_most_reads_what_grew_up_to_one_past_the_limit():
    assert read_at_most(io.BytesIO(b"abc"), 3, 10) == b"abc"
    assert read_at_most(io.BytesIO(b"abcdef"), 3, 10) == b"abcdef"  # grew since the stat
    assert read_at_most(io.BytesIO(b"a" * 20), 3, 10) == b"a" * 11  # grew past the limit: one over says so
    assert read_at_most(io.BytesIO(b"a" * 20), 15, 10) == b"a" * 11  # over the limit by its stat already
    assert read_at_most(io.BytesIO(b"ab"), 5, 10) == b"ab"  # shrank
