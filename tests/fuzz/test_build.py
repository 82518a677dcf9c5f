"""The build under mutated sources, into an output folder holding good packs: it writes
nothing outside OUT, and a good pack is never replaced by a bad one (a job either fails
and leaves its old pack byte for byte, or succeeds and its pack validates)."""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.conftest import ASSETS_REAL, REPO, SHARED
from tests.fuzz.helpers import EXPECTED, examples, mutate_text, snapshot, within
from tools.asset_compiler.validate import validate_file

BOX = SHARED / "gltf_real" / "khronos_BoxTextured" / "glTF"
TEXT_SOURCES = (".md5mesh", ".json", ".gltf", ".toml")


def _make_src(root: Path) -> None:
    """One source of every kind, small: a real MD5 model with an anim.toml, a Khronos box
    level with its image, a particle effect with its sprite, a texture, a sound."""
    shutil.copytree(ASSETS_REAL / "simplecube", root / "models" / "cube")
    (root / "models" / "cube" / "cube.anim.toml").write_text("[model]\nscale = 0.5\n")
    shutil.copytree(BOX, root / "levels" / "box")
    _add_player_start(root / "levels" / "box" / "BoxTextured.gltf")
    particles = root / "particles"
    (particles / "textures").mkdir(parents=True)
    shutil.copy(REPO / "assets_src" / "particles" / "bullet_impact.particle.json", particles)
    for sprite in ("glow.png", "smoke_sheet.png"):
        if (REPO / "assets_src" / "particles" / "textures" / sprite).is_file():
            shutil.copy(REPO / "assets_src" / "particles" / "textures" / sprite, particles / "textures")
    (root / "textures").mkdir()
    shutil.copy(REPO / "assets_src" / "particles" / "textures" / "puff.png", root / "textures" / "puff.png")
    (root / "textures" / "textures.toml").write_text("[puff]\nmax_size = 16\n")
    (root / "sounds").mkdir()
    shutil.copy(REPO / "assets_src" / "sounds" / "dry_fire.wav", root / "sounds")


def _add_player_start(gltf: Path) -> None:
    """A level needs one player_start (the level schema): a node on top of the box."""
    doc = json.loads(gltf.read_text())
    doc["nodes"].append({"name": "PlayerStart", "translation": [0.0, 0.6, 0.0], "extras": {"entity": "player_start"}})
    doc["scenes"][doc.get("scene", 0)]["nodes"].append(len(doc["nodes"]) - 1)
    gltf.write_text(json.dumps(doc))


@pytest.fixture(scope="session")
def good_tree(tmp_path_factory) -> Path:
    """``src/`` and ``out/`` built from it (every job ok): each example starts from a copy."""
    if not ASSETS_REAL.is_dir() or not BOX.is_dir():
        pytest.skip("shared/assets_real or shared/gltf_real is not here")
    from tools.asset_compiler.build import build

    root = tmp_path_factory.mktemp("good_tree")
    _make_src(root / "src")
    report = build(root / "src", root / "out")
    assert report.ok and report.count("built") == 6, [r.error for r in report.results if r.error]
    return root


def _mutate_source(data: st.DataObject, src: Path) -> Path:
    files = sorted(p for p in src.rglob("*") if p.is_file())
    victim = data.draw(st.sampled_from(files), label="source")
    raw = victim.read_bytes()
    if victim.suffix in TEXT_SOURCES and data.draw(st.integers(0, 3), label="as bytes"):
        victim.write_bytes(mutate_text(data, raw.decode("utf-8", "surrogateescape")).encode("utf-8", "surrogateescape"))
        return victim
    op = data.draw(st.sampled_from(["flip", "cut", "empty", "grow"]), label="bytes op")
    blob = bytearray(raw)
    if op == "flip" and blob:
        for _ in range(data.draw(st.integers(1, 8), label="flips")):
            blob[data.draw(st.integers(0, len(blob) - 1), label="at")] ^= data.draw(st.integers(1, 255))
    elif op == "cut":
        blob = blob[: data.draw(st.integers(0, len(blob)), label="cut at")]
    elif op == "empty":
        blob = bytearray()
    elif op == "grow":
        blob += data.draw(st.binary(min_size=1, max_size=64), label="tail")
    victim.write_bytes(bytes(blob))
    return victim


@examples(12)
@given(data=st.data())
def test_a_mutated_source_never_replaces_a_good_pack_and_nothing_is_written_outside_out(good_tree, data) -> None:
    from tools.asset_compiler.build import build

    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        shutil.copytree(good_tree / "src", root / "src")
        shutil.copytree(good_tree / "out", root / "out")
        (root / "outside").mkdir()
        (root / "outside" / "keep.swpak").write_bytes(b"not yours")
        victim = _mutate_source(data, root / "src")
        before = {p.relative_to(root / "out"): p.read_bytes() for p in (root / "out").rglob("*.swpak")}
        outside = {k: v for k, v in snapshot(root).items() if not k.startswith("out/")}
        with within():
            try:
                report = build(root / "src", root / "out")
            except EXPECTED:
                report = None
        after_outside = {k: v for k, v in snapshot(root).items() if not k.startswith("out/")}
        assert after_outside == outside, f"the build wrote outside OUT (mutated {victim})"
        if report is None:
            return
        for result in report.results:
            pack = root / "out" / result.job.output
            if result.status == "failed":
                old = before.get(Path(result.job.output))
                now = pack.read_bytes() if pack.is_file() else None
                assert now == old, f"{result.job.output}: a failed job changed its old pack ({result.error})"
            elif result.status in ("built", "up-to-date"):
                try:
                    validate_file(pack)
                except EXPECTED as exc:
                    raise AssertionError(f"{result.job.output} ({result.status}) does not validate: {exc}") from None
