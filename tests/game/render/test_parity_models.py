"""GPU skinning (the game's mesh.vert via transform feedback) against the CPU skinning
(every MD5 weight) on every real and shipped model, at several animation times:
positions within 1e-5 of the posed bounding-box diagonal (issues 3 and 14), normals
(skinned on the CPU as on the GPU) within 1e-5."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.gl
REPO = Path(__file__).resolve().parents[3]
SOURCE_ROOTS = [REPO.parent / "shared" / "assets_real", REPO / "assets_src" / "models"]
MODELS = sorted(
    d
    for root in SOURCE_ROOTS
    if root.is_dir()
    for d in root.iterdir()
    if d.is_dir() and not d.name.startswith("_") and any(d.glob("*.md5mesh"))
)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    pytest.importorskip("tools.asset_compiler.cli")
    src = tmp_path_factory.mktemp("parity_src")
    for d in MODELS:
        shutil.copytree(d, src / "models" / d.name, dirs_exist_ok=True)
    out = tmp_path_factory.mktemp("parity_out")
    result = subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", "build", str(src), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=REPO,
    )
    return out, result


@pytest.mark.parametrize("source", MODELS, ids=[d.name for d in MODELS])
def test_gpu_matches_exact_cpu_skinning(ctx, built, source):
    from game.anim.animator import Animator
    from game.anim.model import load_model
    from game.anim.skinning import CpuSkin
    from game.render.gpu_skinning import GpuSkinner

    out, result = built
    packs = list(out.rglob(f"{source.name}.swpak"))
    assert packs, f"{source.name} did not build: {result.stdout[-1500:]} {result.stderr[-1500:]}"
    model = load_model(packs[0])
    animator = Animator.from_model(model)
    skinners = [
        GpuSkinner(ctx, m.positions, m.normals, m.tangents, m.skin_joints, m.skin_weights) for m in model.meshes
    ]
    cpus = [CpuSkin.from_mesh(m, model.skeleton) for m in model.meshes]
    poses = [("bind", 0.0)] + [(name, t) for name in list(model.clips)[:3] for t in (0.0, 0.37)]
    try:
        for clip, t in poses:
            animator.stop_all()
            if clip != "bind":
                animator.play(clip)
                animator.advance(t)
            matrices, palette = animator.model_matrices(), animator.skin_palette()
            for mesh, skinner, cpu in zip(model.meshes, skinners, cpus, strict=True):
                got, normals = skinner.skin(palette)
                if len(mesh.positions) == 0:  # real packs have empty meshes
                    assert got.shape == (0, 3)
                    continue
                expected = cpu.positions(matrices)
                diag = float(np.linalg.norm(expected.max(0) - expected.min(0)))
                err = float(np.abs(got - expected).max())
                assert err <= 1e-5 * max(diag, 1e-6), f"{mesh.name} at {clip}@{t}: {err:.3g} > 1e-5 x {diag:.3g}"
                fast, cpu_normals, _ = cpu.skin(matrices)
                err = float(np.abs(got - fast).max())
                assert err <= 1e-5 * max(diag, 1e-6), f"{mesh.name} at {clip}@{t}: float32 CPU skin {err:.3g}"
                err = float(np.abs(normals - cpu_normals).max())
                assert err <= 1e-5, f"{mesh.name} at {clip}@{t}: normals differ by {err:.3g}"
                assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    finally:
        for s in skinners:
            s.release()
