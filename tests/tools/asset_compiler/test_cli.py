"""The sweetwater-assets CLI as a build engineer uses it: build, inspect, validate, export."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH

REPO = Path(__file__).resolve().parents[3]


def run(*args, cwd=None):
    """Run the real console entry point in a subprocess (exit codes and streams as a user sees)."""
    return subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd or REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )


@pytest.fixture()
def src(tmp_path):
    root = tmp_path / "src"
    for name in ("alpha", "beta"):
        folder = root / "models" / name
        folder.mkdir(parents=True)
        (folder / f"{name}.md5mesh").write_text(MESH)
        (folder / "wave.md5anim").write_text(ANIM)
    return root


def snapshot(out: Path) -> dict[str, int]:
    return {str(p.relative_to(out)): p.stat().st_mtime_ns for p in sorted(out.rglob("*")) if p.is_file()}


def test_build_incremental_and_noop_writes_nothing(src, tmp_path):
    out = tmp_path / "out"
    first = run("build", src, "-o", out, "-j", "2")
    assert first.returncode == 0, first.stderr
    assert "2 built, 0 up to date" in first.stdout + first.stderr
    before = snapshot(out)
    second = run("build", src, "-o", out)
    assert second.returncode == 0
    assert "0 built, 2 up to date" in second.stdout + second.stderr
    assert snapshot(out) == before  # a no-op rebuild writes nothing
    # touching a file without changing it rebuilds nothing; changing it rebuilds one model
    os.utime(src / "models/alpha/wave.md5anim")
    assert "0 built, 2 up to date" in (r := run("build", src, "-o", out)).stdout + r.stderr
    (src / "models/alpha/wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 30"))
    third = run("build", src, "-o", out, "-v")
    assert "built models/alpha.swpak" in third.stdout and "beta" not in third.stdout.split("up to date")[0]
    assert "1 built, 1 up to date" in third.stdout + third.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    assert set(manifest["outputs"]) == {"models/alpha.swpak", "models/beta.swpak"}
    assert len(manifest["outputs"]["models/alpha.swpak"]["sha256"]) == 64


def test_build_is_deterministic(src, tmp_path):
    run("build", src, "-o", tmp_path / "a")
    run("build", src, "-o", tmp_path / "b", "-j", "2")
    for name in ("models/alpha.swpak", "models/beta.swpak", "manifest.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_force_dry_run_and_stale_outputs(src, tmp_path):
    out = tmp_path / "out"
    dry = run("build", src, "-o", out, "--dry-run")
    assert dry.returncode == 0 and "would build models/alpha.swpak" in dry.stdout
    assert not (out / "models").exists()
    run("build", src, "-o", out)
    forced = run("build", src, "-o", out, "--force")
    assert "2 built" in forced.stdout + forced.stderr
    shutil.rmtree(src / "models" / "beta")
    again = run("build", src, "-o", out)
    assert "1 stale removed" in again.stdout + again.stderr
    assert not (out / "models/beta.swpak").exists()


def test_bad_source_is_one_line_exit_1_and_keeps_old_pack(src, tmp_path):
    out = tmp_path / "out"
    run("build", src, "-o", out)
    good = (out / "models/alpha.swpak").read_bytes()
    (src / "models/alpha/alpha.md5mesh").write_text(MESH.replace("tri 0 0 1 2", "tri 0 0 1 9"))
    result = run("build", src, "-o", out)
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    error_lines = [line for line in result.stderr.splitlines() if "alpha.md5mesh" in line]
    assert len(error_lines) == 1 and ":20: tri 0: vertex index out of range" in error_lines[0]
    assert "1 failed" in result.stderr
    assert (out / "models/alpha.swpak").read_bytes() == good  # nothing lost
    debug = run("--debug", "build", src, "-o", out)
    assert debug.returncode == 1


def test_usage_errors_exit_2(tmp_path):
    assert run("build").returncode == 2
    assert run("export", "x.swpak").returncode == 2
    assert run("frobnicate").returncode == 2
    assert run("--help").returncode == 0
    for command in ("build", "inspect", "validate", "export"):
        assert run(command, "--help").returncode == 0


def test_inspect_validate_export(src, tmp_path):
    out = tmp_path / "out"
    run("build", src, "-o", out)
    pack = out / "models/alpha.swpak"
    text = run("inspect", pack)
    assert text.returncode == 0
    assert "skeleton: 2 joints" in text.stdout and "tip bone" in text.stdout
    assert "wave: 2 frames @ 24 fps" in text.stdout and "priority 0" in text.stdout
    data = json.loads(run("inspect", pack, "--json").stdout)
    assert data["meta"]["kind"] == "model" and data["meta"]["animations"][0]["name"] == "wave"
    assert run("validate", pack, out / "models/beta.swpak").returncode == 0
    obj = tmp_path / "a.obj"
    exported = run("export", pack, "-o", obj, "--anim", "wave@0.02")
    assert exported.returncode == 0, exported.stderr
    lines = obj.read_text().splitlines()
    assert sum(x.startswith("v ") for x in lines) == 3 and sum(x.startswith("f ") for x in lines) == 1
    assert run("export", pack, "-o", obj, "--anim", "nope@1").returncode == 2
    assert run("export", pack, "-o", obj, "--anim", "wave").returncode == 2


def test_corrupt_and_truncated_packs_refused(src, tmp_path):
    out = tmp_path / "out"
    run("build", src, "-o", out)
    data = (out / "models/alpha.swpak").read_bytes()
    flipped = tmp_path / "flipped.swpak"
    flipped.write_bytes(data[:500] + bytes([data[500] ^ 4]) + data[501:])
    truncated = tmp_path / "truncated.swpak"
    truncated.write_bytes(data[: len(data) // 2])
    for bad in (flipped, truncated):
        for command in (["validate", bad], ["inspect", bad], ["export", bad, "-o", tmp_path / "x.obj"]):
            result = run(*command)
            assert result.returncode == 1, command
            assert "Traceback" not in result.stderr
            assert result.stderr.strip().startswith(str(bad))
            assert len(result.stderr.strip().splitlines()) == 1


def _egl_available() -> bool:
    try:
        from game.render.context import create_headless_context

        create_headless_context()
        return True
    except Exception:
        return False


@pytest.mark.skipif(not _egl_available(), reason="no OpenGL 3.3 through EGL here")
def test_preview_and_gpu_export(real_packs, tmp_path):
    from PIL import Image

    from tools.asset_compiler.export import read_obj_positions

    pack = real_packs["bob"]
    shot = tmp_path / "bob.png"
    result = run("preview", pack, "--anim", "Bob@0.5", "--size", "320x240", "-o", shot)
    assert result.returncode == 0, result.stderr
    image = np.asarray(Image.open(shot))
    assert image.shape[:2] == (240, 320)
    assert image[..., :3].std() > 10  # a lit model on a floor, not a flat fill
    cpu, gpu = tmp_path / "cpu.obj", tmp_path / "gpu.obj"
    assert run("export", pack, "--anim", "Bob@0.5", "-o", cpu).returncode == 0
    assert run("export", pack, "--anim", "Bob@0.5", "--gpu", "-o", gpu).returncode == 0
    a, b = read_obj_positions(cpu), read_obj_positions(gpu)
    points = np.concatenate(list(a.values()))
    diag = np.linalg.norm(np.ptp(points, axis=0))
    for name in a:
        assert np.abs(a[name] - b[name]).max() <= 1e-4 * diag
    assert run("preview", pack, "--size", "big", "-o", shot).returncode == 2


def test_check_determinism(src):
    result = run("build", src, "-o", src.parent / "unused", "--check-determinism")
    assert result.returncode == 0 and "deterministic" in result.stdout


def test_watch_rebuilds_on_change(src, tmp_path):
    import threading
    import time

    from tools.asset_compiler.build import build
    from tools.asset_compiler.watch import watch_sources

    out = tmp_path / "out"
    build(src, out)
    reports = []
    stop = threading.Event()
    thread = threading.Thread(
        target=watch_sources,
        args=(src, lambda: reports.append(build(src, out)), stop),
        kwargs={"quiet": 0.05},
        daemon=True,
    )
    thread.start()
    time.sleep(1.5)  # the observer starts in the thread: give it time on a loaded machine
    (src / "models/beta/wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 12"))
    deadline = time.time() + 10
    while not reports and time.time() < deadline:
        time.sleep(0.05)
    stop.set()
    thread.join(5)
    assert reports and reports[0].count("built") == 1
    assert [r.job.name for r in reports[0].results if r.status == "built"] == ["beta"]


def test_export_and_preview_never_overwrite_a_pack(src, tmp_path):
    out = tmp_path / "out"
    run("build", src, "-o", out)
    pack, other = out / "models/alpha.swpak", out / "models/beta.swpak"
    before = {p: p.read_bytes() for p in (pack, other)}
    link = tmp_path / "alias.obj"
    link.symlink_to(pack)
    for command in ("export", "preview"):
        for target in (pack, other, link, out / "models/new.swpak"):
            result = run(command, pack, "-o", target)
            assert result.returncode == 1, (command, target, result.stderr)
            assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert {p: p.read_bytes() for p in (pack, other)} == before
    assert run("validate", pack, other).returncode == 0


def test_watch_survives_bad_sources(src, tmp_path):
    """A deeply nested particle file and a new empty level folder are reported; watching goes on."""
    import time

    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tools.asset_compiler.cli", "build", str(src), "-o", str(out), "--watch"],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    try:
        beta = out / "models/beta.swpak"
        deadline = time.time() + 30
        while not beta.exists() and time.time() < deadline:
            time.sleep(0.1)
        assert beta.exists()
        time.sleep(2)  # the watcher starts after the first build
        (src / "particles").mkdir()
        (src / "particles/deep.particle.json").write_text('{"a": ' + "[" * 100_000 + "]" * 100_000 + "}")
        time.sleep(2)
        (src / "levels/empty").mkdir(parents=True)
        time.sleep(2)
        assert proc.poll() is None, proc.stderr.read()
        before = beta.stat().st_mtime_ns
        (src / "models/beta/wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 12"))
        deadline = time.time() + 20
        while beta.stat().st_mtime_ns == before and time.time() < deadline:
            time.sleep(0.1)
        (src / "levels/empty").rmdir()
        (src / "particles/deep.particle.json").unlink()
        (src / "models/beta/wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 12"))
        time.sleep(1)
        assert proc.poll() is None
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=10)
    assert "Traceback" not in err
    assert "deep.particle.json" in err and "levels/empty" in err, err
