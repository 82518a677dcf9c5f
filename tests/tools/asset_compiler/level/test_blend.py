"""The .blend worker pool: one worker serves many files, and every failure of Blender is
one line, never a hang and never an empty level. Stand-in workers keep these fast; the
real-bpy cases are in tests/tools/blender_addon/."""

from __future__ import annotations

import importlib.util
import shutil
import sys
import textwrap
from pathlib import Path

import pytest

from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.level import bake as level_bake
from tools.asset_compiler.level import blend
from tools.asset_compiler.level import discover as level_discover

REPO = Path(__file__).resolve().parents[4]


@pytest.fixture(autouse=True)
def _fresh_worker():
    blend.close_worker()
    yield
    blend.close_worker()


def _fake_worker(tmp_path: Path, monkeypatch, body: str) -> Path:
    """SWEETWATER_BLEND_WORKER = a Python script; returns the file each start appends to."""
    starts = tmp_path / "starts.txt"
    script = tmp_path / "fake_worker.py"
    script.write_text(
        textwrap.dedent(
            f"""
            import json, os, shutil, sys, time
            open({str(starts)!r}, "a").write(f"{{os.getpid()}}\\n")
            def send(message):
                sys.stdout.write(json.dumps(message) + "\\n"); sys.stdout.flush()
            """
        )
        + textwrap.dedent(body)
    )
    monkeypatch.setenv("SWEETWATER_BLEND_WORKER", f"{sys.executable} {script}")
    monkeypatch.setenv("SWEETWATER_BLEND_TIMEOUT", "5")
    return starts


def _small_level(tmp_path: Path, names: list[str]) -> Path:
    """src/ with one (fake) .blend per name and a real glTF the stand-in 'exports'."""
    spec = importlib.util.spec_from_file_location("generate_levels", REPO / "assets_src" / "generate_levels.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    lv = gen.GltfLevel("ref")
    lv.block("Floor", (-1.0, -1.0, -2.0), (10.0, 0.0, 2.0), "Concrete")
    lv.entity("PlayerStart", (1.0, 0.0, 0.0), {"entity": "player_start"})
    lv.write(tmp_path / "ref")
    src = tmp_path / "src"
    (src / "textures").mkdir(parents=True)
    shutil.copy(REPO / "assets_src" / "textures" / "concrete.png", src / "textures")
    shutil.copy(REPO / "assets_src" / "textures" / "concrete_h.png", src / "textures")
    for name in names:
        (src / "levels" / name).mkdir(parents=True)
        (src / "levels" / name / f"{name}.blend").write_bytes(b"BLENDER-v402 " + name.encode())
    return src


SERVE_REFERENCE = """
send({"ready": "fake"})
for line in sys.stdin:
    request = json.loads(line)
    if request.get("quit"):
        break
    ref = os.path.join(os.path.dirname(__file__), "ref")
    out = request["out"]
    shutil.copy(os.path.join(ref, "ref.bin"), os.path.dirname(out))
    text = open(os.path.join(ref, "ref.gltf")).read()
    text = text.replace("../../textures/", REF_TEXTURES)
    open(out, "w").write(text)
    send({"ok": True})
"""


def test_one_worker_serves_every_blend_of_a_build_process(tmp_path: Path, monkeypatch) -> None:
    src = _small_level(tmp_path, ["a", "b", "c"])
    starts = _fake_worker(tmp_path, monkeypatch, f"REF_TEXTURES = {str(src / 'textures') + '/'!r}\n" + SERVE_REFERENCE)
    jobs = level_discover.discover(src)
    # the .blend and every image it may name (textures/ and its folder: which ones only Blender knows)
    images = tuple(sorted(p for p in (src / "textures").iterdir() if p.suffix == ".png"))
    assert images and [j.inputs for j in jobs] == [(src / "levels" / n / f"{n}.blend", *images) for n in "abc"]
    metas = [level_bake.bake(job, BuildWarnings())[0] for job in jobs]
    assert [m["source"] for m in metas] == ["a.blend", "b.blend", "c.blend"]
    assert metas[0]["materials"][0]["base_color_texture"] == "textures/concrete.swpak"
    assert len(starts.read_text().split()) == 1  # Blender started once, not once per file


@pytest.mark.parametrize(
    "body,message",
    [
        ("time.sleep(60)\n", "Blender did not answer in 5 s (starting); the worker was stopped"),
        ("sys.exit(3)\n", "Blender stopped (starting, exit code 3)"),
        (
            'send({"error": "cannot import bpy (ModuleNotFoundError: No module named \'bpy\')"})\n',
            "Blender is not available: cannot import bpy (ModuleNotFoundError: No module named 'bpy'); "
            "install Blender's bpy module: pip install -e '.[blender]'",
        ),
        (
            'send({"ready": "fake"})\nsys.stdin.readline()\ntime.sleep(60)\n',
            "Blender did not answer in 5 s (exporting); the worker was stopped",
        ),
        (
            'send({"ready": "fake"})\nsys.stdin.readline()\nos._exit(9)\n',
            "Blender stopped (exporting, exit code 9)",
        ),
        (
            'send({"ready": "fake"})\nsys.stdin.readline()\nsend({"ok": True})\n',
            "Blender could not export it: no glTF written",
        ),
    ],
    ids=["hangs_starting", "dies_starting", "no_bpy", "hangs_exporting", "dies_exporting", "writes_nothing"],
)
def test_a_broken_blender_is_one_line(tmp_path: Path, monkeypatch, body: str, message: str) -> None:
    src = _small_level(tmp_path, ["a"])
    _fake_worker(tmp_path, monkeypatch, body)
    (job,) = level_discover.discover(src)
    with pytest.raises(SourceError) as err:
        level_bake.bake(job, BuildWarnings())
    assert str(err.value) == f"{job.inputs[0]}: {message}"


def test_a_worker_that_failed_is_replaced_for_the_next_file(tmp_path: Path, monkeypatch) -> None:
    src = _small_level(tmp_path, ["a", "b"])
    body = f"REF_TEXTURES = {str(src / 'textures') + '/'!r}\n" + SERVE_REFERENCE.replace(
        '    send({"ok": True})', '    send({"ok": True})\n    if request["blend"].endswith("a.blend"): os._exit(1)'
    )
    starts = _fake_worker(tmp_path, monkeypatch, body)
    for job in level_discover.discover(src):
        level_bake.bake(job, BuildWarnings())
    assert len(starts.read_text().split()) == 2


def test_a_missing_worker_program_is_one_line(tmp_path: Path, monkeypatch) -> None:
    src = _small_level(tmp_path, ["a"])
    monkeypatch.setenv("SWEETWATER_BLEND_WORKER", str(tmp_path / "no-such-python"))
    (job,) = level_discover.discover(src)
    with pytest.raises(SourceError, match=r"a\.blend: cannot start Blender \(.*No such file.*\); install"):
        level_bake.bake(job, BuildWarnings())
