"""What keeps builds fast (issue 14, "Builds"), checked as behaviour rather than timed: a no-op
build imports none of the libraries that bake and resolves no paths per input, a level bake
needs no trimesh, and packs are flushed to disk off the critical path. The timings themselves
are in ``python -m bench build``."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from tests.tools.asset_compiler.level.gltf_samples import quad_level
from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH
from tools.asset_compiler.build import build
from tools.asset_compiler.state import RACY_NS

REPO = Path(__file__).resolve().parents[3]
HEAVY = ("numpy", "PIL", "trimesh", "pymeshlab", "scipy", "game.particles", "tomllib", "concurrent.futures.process")


def source_tree(root: Path, models: int) -> Path:
    """Models, a level with a texture, an effect with a sprite, a sound, textures.toml: every kind."""
    for i in range(models):
        folder = root / "models" / f"m{i}"
        folder.mkdir(parents=True)
        (folder / f"m{i}.md5mesh").write_text(MESH)
        (folder / "wave.md5anim").write_text(ANIM)
    level = root / "levels" / "quad"
    level.mkdir(parents=True)
    builder = quad_level()  # the quad turned into a floor across the play plane, and a player start on it
    builder.doc["nodes"][0].update(rotation=[0.7071068, 0.0, 0.0, 0.7071068], translation=[0.0, 0.0, -0.5])
    builder.node(name="PlayerStart", translation=[0.5, 0.5, 0.0], extras={"entity": "player_start"})
    builder.write_gltf(level / "quad.gltf")
    particles = root / "particles"
    (particles / "textures").mkdir(parents=True)
    shutil.copyfile(REPO / "assets_src" / "particles" / "textures" / "glow.png", particles / "textures" / "glow.png")
    effect = {"version": 1, "emitters": [{"name": "a", "render": {"texture": "textures/glow.png"}}]}
    (particles / "glow.particle.json").write_text(json.dumps(effect))
    (root / "textures").mkdir()
    shutil.copyfile(REPO / "assets_src" / "textures" / "crate.png", root / "textures" / "crate.png")
    (root / "textures" / "textures.toml").write_text("[crate]\nmax_size = 64\n")
    (root / "sounds").mkdir()
    shutil.copyfile(REPO / "assets_src" / "sounds" / "jump.wav", root / "sounds" / "jump.wav")
    return root


def settled(root: Path) -> Path:
    """Sources last changed more than the racy window before the build that records them
    (a build re-reads what changed within a second of its state file, by design)."""
    time.sleep(RACY_NS / 1e9 + 0.1)
    return root


def test_a_noop_build_imports_nothing_that_bakes(tmp_path):
    src, out = settled(source_tree(tmp_path / "src", 2)), tmp_path / "out"
    assert build(src, out).ok
    code = (
        "import sys\n"
        "from tools.asset_compiler.cli import main\n"
        f"code = main(['build', {str(src)!r}, '-o', {str(out)!r}, '-j', '2'])\n"
        f"print(code, [m for m in {HEAVY!r} if m in sys.modules])\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.stdout.strip().splitlines()[-1] == "0 []", result.stdout + result.stderr
    assert "0 built" in result.stdout


def test_a_noop_build_resolves_no_path_per_input(tmp_path, monkeypatch):
    """Path.resolve ran twice on every input: three quarters of a no-op build at 300 models."""
    calls = {"n": 0}
    real_realpath = os.path.realpath

    def counting(path, *args, **kwargs):
        calls["n"] += 1
        return real_realpath(path, *args, **kwargs)

    counts = []
    for models in (2, 12):
        src, out = settled(source_tree(tmp_path / f"src{models}", models)), tmp_path / f"out{models}"
        assert build(src, out).ok
        calls["n"] = 0
        monkeypatch.setattr(os.path, "realpath", counting)
        report = build(src, out)
        monkeypatch.undo()
        assert report.count("built") == 0
        counts.append(calls["n"])
    assert counts[0] == counts[1], counts  # what is left is per build (OUT itself, the level's images), not per input


def test_a_level_bake_imports_no_trimesh_nor_pymeshlab(tmp_path):
    code = (
        "import sys\n"
        "import tools.asset_compiler.level.bake\n"
        "print([m for m in ('trimesh', 'pymeshlab', 'scipy', 'networkx') if m in sys.modules])\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)}, capture_output=True
    )
    assert result.stdout.decode().strip() == "[]", result.stderr.decode()


def test_a_small_level_bake_imports_no_mesh_library(tmp_path):
    """The 1 KB level of bench_build bakes with numpy alone: pymeshlab's import was 0.2 s of it."""
    level = tmp_path / "src" / "levels" / "quad"
    builder = quad_level()
    builder.doc["nodes"][0].update(rotation=[0.7071068, 0.0, 0.0, 0.7071068], translation=[0.0, 0.0, -0.5])
    builder.node(name="PlayerStart", translation=[0.5, 0.5, 0.0], extras={"entity": "player_start"})
    builder.write_gltf(level / "quad.gltf")
    code = (
        "import sys\n"
        "from tools.asset_compiler.build import build\n"
        f"report = build({str(tmp_path / 'src')!r}, {str(tmp_path / 'out')!r}, jobs=1)\n"
        "assert report.ok, [r.error for r in report.results]\n"
        "print([m for m in ('trimesh', 'pymeshlab', 'scipy', 'networkx') if m in sys.modules])\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)}, capture_output=True
    )
    assert result.stdout.decode().strip().splitlines()[-1:] == ["[]"], result.stderr.decode()


def _random_mesh(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Vertices on a coarse lattice (so some coincide or lie within the weld distance),
    faces with repeats, degenerate ones and unused vertices."""
    n = int(rng.integers(3, 60))
    positions = rng.integers(0, 4, size=(n, 3)).astype(np.float64)
    positions += rng.normal(scale=3e-5, size=(n, 3)) * (rng.random((n, 1)) < 0.5)
    faces = rng.integers(0, n, size=(int(rng.integers(1, 80)), 3))
    return positions, faces


def test_the_collision_clean_up_is_pymeshlabs_on_every_case():
    """merge close vertices, remove duplicate and null faces, remove unreferenced vertices:
    the same vertices and the same set of faces as MeshLab's filters of those names."""
    pymeshlab = pytest.importorskip("pymeshlab")
    from tools.asset_compiler.level.mesh import clean_collision_mesh

    rng = np.random.default_rng(11)
    for _ in range(200):
        positions, faces = _random_mesh(rng)
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(vertex_matrix=positions, face_matrix=faces.astype(np.int32)))
        ms.meshing_merge_close_vertices(threshold=pymeshlab.PureValue(1e-4))
        ms.meshing_remove_duplicate_faces()
        ms.meshing_remove_null_faces()
        ms.meshing_remove_unreferenced_vertices()
        theirs = ms.current_mesh()
        ours_v, ours_f = clean_collision_mesh(positions, faces, 1e-4)
        np.testing.assert_allclose(ours_v, theirs.vertex_matrix(), atol=1e-12)
        assert {tuple(sorted(f)) for f in ours_f.tolist()} == {tuple(sorted(f)) for f in theirs.face_matrix().tolist()}
        assert len(ours_f) == len(theirs.face_matrix())


def _reference_plane_cut(positions: np.ndarray, faces: np.ndarray, z: float) -> np.ndarray:
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.Trimesh(vertices=positions, faces=faces, process=False)
    return np.asarray(trimesh.intersections.mesh_plane(mesh, [0.0, 0.0, 1.0], [0.0, 0.0, z])).reshape(-1, 2, 3)


def test_the_plane_cut_is_trimeshs_on_every_case():
    from tools.asset_compiler.level.collision import mesh_plane

    rng = np.random.default_rng(7)
    for _ in range(200):
        n = int(rng.integers(3, 40))
        positions = rng.normal(size=(n, 3))
        positions[rng.random(n) < 0.3, 2] = 0.0  # vertices and edges on the plane: every case
        faces = rng.integers(0, n, size=(int(rng.integers(1, 60)), 3))
        faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
        ours, theirs = mesh_plane(positions, faces, 0.0), _reference_plane_cut(positions, faces, 0.0)
        assert ours.shape == theirs.shape
        np.testing.assert_allclose(ours, theirs, atol=1e-12)


def test_shipped_levels_collide_as_before():
    """The sections of the shipped levels are the ones trimesh's cut gave."""
    from tools.asset_compiler.errors import BuildWarnings
    from tools.asset_compiler.level import collision
    from tools.asset_compiler.level import discover as level_discover
    from tools.asset_compiler.level.bake import bake

    jobs = level_discover.discover(REPO / "assets_src")
    assert jobs
    for job in jobs:
        ours = bake(job, BuildWarnings())
        real = collision.mesh_plane
        collision.mesh_plane = lambda p, f, z=0.0: _reference_plane_cut(np.asarray(p, float), np.asarray(f), z)
        try:
            theirs = bake(job, BuildWarnings())
        finally:
            collision.mesh_plane = real
        for name in theirs[1]:
            np.testing.assert_array_equal(ours[1][name], theirs[1][name], err_msg=f"{job.name}: {name}")
        assert ours[0] == theirs[0]


def test_packs_are_flushed_off_the_critical_path(tmp_path, monkeypatch):
    """One fsync per pack in the baking thread kept two workers from overlapping."""
    src, out = source_tree(tmp_path / "src", 3), tmp_path / "out"
    synced: list[tuple[str, str]] = []
    real = os.fsync

    def fsync(fd: int) -> None:
        synced.append((threading.current_thread().name, os.readlink(f"/proc/self/fd/{fd}")))
        real(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    assert build(src, out).ok
    packs = [(thread, path) for thread, path in synced if path.endswith(".swpak")]
    assert len(packs) == len(list(out.rglob("*.swpak"))) and all(thread == "fsync" for thread, _ in packs)


def test_remembered_scans_follow_their_sources(tmp_path):
    """Discovery remembers what an effect and a glTF name, and scans them again when they change."""
    src, out = source_tree(tmp_path / "src", 1), tmp_path / "out"
    assert build(src, out).ok
    particles = src / "particles"
    shutil.copyfile(particles / "textures" / "glow.png", particles / "textures" / "other.png")
    effect = {"version": 1, "emitters": [{"name": "a", "render": {"texture": "textures/other.png"}}]}
    (particles / "glow.particle.json").write_text(json.dumps(effect))
    report = build(src, out)
    assert [r.job.output for r in report.results if r.status == "built"] == ["particles/glow.swpak"]
    (by_output,) = [r.job for r in report.results if r.job.output == "particles/glow.swpak"]
    assert [p.name for p in by_output.inputs] == ["glow.particle.json", "other.png"]
    shutil.copyfile(src / "textures" / "crate.png", particles / "textures" / "other.png")  # the sprite changes
    assert [r.job.output for r in build(src, out).results if r.status == "built"] == ["particles/glow.swpak"]
    # a level that starts using an image makes its texture pack
    level = src / "levels" / "quad"
    shutil.copyfile(src / "textures" / "crate.png", level / "wall.png")
    doc = json.loads((level / "quad.gltf").read_text())
    doc["images"] = [{"uri": "wall.png"}]
    doc["textures"] = [{"source": 0}]
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    for mesh in doc["meshes"]:
        for primitive in mesh["primitives"]:
            primitive["material"] = 0
    (level / "quad.gltf").write_text(json.dumps(doc))
    report = build(src, out)
    built = sorted(r.job.output for r in report.results if r.status == "built")
    assert built == ["levels/quad.swpak", "textures/levels/quad/wall.swpak"], [r.error for r in report.results]
