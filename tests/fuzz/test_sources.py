"""Mutated sources of every kind the compiler reads, baked in-process: MD5 (the real files in
shared/assets_real), glTF (shared/gltf_real, and the shipped .blend levels exported once),
particle JSON, anim.toml and textures.toml. Each bakes, and then its pack validates and
plays, or is refused with the project's one-line errors; nothing runs over 10 s."""

from __future__ import annotations

import contextlib
import json
import shutil
import struct
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from game.assets.pack import encode_pack, load_pack_bytes
from tests.conftest import ASSETS_REAL, REPO, SHARED
from tests.fuzz.exercise import USES
from tests.fuzz.helpers import EXPECTED, examples, mutate_text, mutate_tree, within
from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.validate import check_pack

GLTF_REAL = SHARED / "gltf_real"
MD5_MODELS = ["simplecube", "simplecube_crlf", "boarman", "bob", "unv_telenode"]
SMALL_GLTF = [
    "khronos_BoxInterleaved/BoxInterleaved.gltf",
    "khronos_BoxTextured/glTF/BoxTextured.gltf",
    "khronos_BoxTextured/glTF-Binary/BoxTextured.glb",
    "khronos_Box_draco/Box.glb",
    "khronos_Cameras/Cameras.gltf",
    "khronos_SimpleMorph/SimpleMorph.gltf",
    "khronos_SimpleSparseAccessor/SimpleSparseAccessor.gltf",
    "blenderio_02_node_hierarchy/02_node_hierarchy.gltf",
    "blenderio_04_lights_b341/04_lights.gltf",
    "blender_level/level.gltf",
    "bevy/gltf_extras.glb",
]
EFFECTS = sorted((REPO / "assets_src" / "particles").glob("*.particle.json"))


def check_baked(meta: dict, arrays: dict) -> None:
    """A bake that succeeded must make a pack the game takes: it validates and plays."""
    try:
        blob = encode_pack(meta, arrays)
    except (TypeError, ValueError) as exc:  # the bake handed the writer something it cannot store
        raise AssertionError(f"the bake succeeded but its pack cannot be written: {exc}") from None
    pack = load_pack_bytes(blob, name="baked.swpak")
    kind = check_pack(pack)
    with contextlib.suppress(EXPECTED):  # the game refusing it in one line (a level without a player_start)
        USES[kind](pack)


def _bake(bake, *args) -> None:
    with within():
        try:
            meta, arrays = bake(*args)
        except EXPECTED:
            return
        check_baked(meta, arrays)


def _write_mutated(data: st.DataObject, source: Path, target: Path) -> None:
    text = source.read_bytes().decode("utf-8", "surrogateescape")
    mutated = mutate_text(data, text).encode("utf-8", "surrogateescape")
    if data.draw(st.booleans(), label="raw bytes"):
        at = data.draw(st.integers(0, len(mutated)), label="offset")
        mutated = mutated[:at] + data.draw(st.binary(min_size=1, max_size=8), label="bytes") + mutated[at:]
    target.write_bytes(mutated)


@pytest.mark.skipif(not ASSETS_REAL.is_dir(), reason="shared/assets_real is not here")
@examples(25)
@given(data=st.data())
def test_mutated_md5_models(data) -> None:
    from tools.asset_compiler.model.bake import bake_folder

    name = data.draw(st.sampled_from(MD5_MODELS), label="model")
    with tempfile.TemporaryDirectory() as root:
        folder = Path(root) / name
        shutil.copytree(ASSETS_REAL / name, folder)
        files = sorted(p for p in folder.iterdir() if p.suffix in (".md5mesh", ".md5anim"))
        victim = data.draw(st.sampled_from(files), label="file")
        _write_mutated(data, ASSETS_REAL / name / victim.name, victim)
        _bake(bake_folder, folder, BuildWarnings())


@pytest.mark.skipif(not ASSETS_REAL.is_dir(), reason="shared/assets_real is not here")
@examples(15)
@given(data=st.data())
def test_mutated_anim_toml(data) -> None:
    from tools.asset_compiler.model.bake import bake_folder

    with tempfile.TemporaryDirectory() as root:
        folder = Path(root) / "bob"
        shutil.copytree(ASSETS_REAL / "bob", folder)
        text = "[model]\nscale = 39.37\nhidden = []\n\n[animations.Bob]\npriority = 1\nloop = true\nfade = 0.2\n"
        text += 'prioritized = ["origin/**"]\n'
        if data.draw(st.booleans(), label="structured"):
            text += data.draw(
                st.sampled_from(
                    [
                        "x = " + "[" * 5000 + "]" * 5000,
                        "[animations.Bob2]\npriority = " + "9" * 5000,
                        "[model]\nscale = inf",
                        "fade = nan",
                        "y = 1e999",
                        "z = {a = {b = {c = {d = 1}}}}",
                        'prioritized = ["' + "x" * 3000 + '"]',
                    ]
                )
            )
        (folder / "bob.anim.toml").write_text(mutate_text(data, text, count=2), encoding="utf-8")
        _bake(bake_folder, folder, BuildWarnings())


def _gltf_sources(shipped: list[Path]) -> list[Path]:
    return [GLTF_REAL / name for name in SMALL_GLTF if (GLTF_REAL / name).is_file()] + shipped


def _split_glb(raw: bytes) -> tuple[dict, bytes | None]:
    length = struct.unpack_from("<I", raw, 12)[0]
    doc = json.loads(raw[20 : 20 + length])
    rest = raw[20 + length :]
    return doc, (rest[8:] if len(rest) >= 8 else None)


def _write_glb(path: Path, doc: dict, binary: bytes | None) -> None:
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text
    if binary is not None:
        binary += b"\0" * (-len(binary) % 4)
        chunks += struct.pack("<I4s", len(binary), b"BIN\0") + binary
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks)


@examples(30)
@given(data=st.data())
def test_mutated_gltf_levels(shipped_gltf, data) -> None:
    from tools.asset_compiler.level.bake import bake_file

    sources = _gltf_sources(shipped_gltf)
    source = data.draw(st.sampled_from(sources), label="gltf")
    with tempfile.TemporaryDirectory() as root:
        folder = Path(root) / "levels" / "fuzzed"
        shutil.copytree(source.parent, folder)
        if source in shipped_gltf:  # the shipped levels use textures/ beside levels/
            shutil.copytree(source.parent.parent.parent / "textures", Path(root) / "textures")
        target = folder / source.name
        raw = source.read_bytes()
        if source.suffix == ".glb":
            doc, binary = _split_glb(raw)
            _write_glb(target, mutate_tree(data, doc), binary)
        elif data.draw(st.integers(0, 9), label="as text") == 0:
            _write_mutated(data, source, target)
        else:
            target.write_text(json.dumps(mutate_tree(data, json.loads(raw))), encoding="utf-8")
        _bake(bake_file, target, BuildWarnings())


@examples(30)
@given(data=st.data())
def test_mutated_particle_effects(data) -> None:
    from tools.asset_compiler.particle.bake import bake_file

    source = data.draw(st.sampled_from(EFFECTS), label="effect")
    with tempfile.TemporaryDirectory() as root:
        folder = Path(root) / "particles"
        shutil.copytree(source.parent, folder)
        target = folder / source.name
        if data.draw(st.integers(0, 9), label="as text") == 0:
            _write_mutated(data, source, target)
        else:
            target.write_text(json.dumps(mutate_tree(data, json.loads(source.read_text()), count=4)))
        _bake(bake_file, target, BuildWarnings())


@examples(15)
@given(data=st.data())
def test_mutated_texture_settings(data) -> None:
    from tools.asset_compiler.texture.bake import bake
    from tools.asset_compiler.texture.discover import discover

    with tempfile.TemporaryDirectory() as root:
        textures = Path(root) / "textures"
        textures.mkdir()
        for name in ("crate.png", "crate_h.png"):
            shutil.copy(REPO / "assets_src" / "textures" / name, textures / name)
        text = (REPO / "assets_src" / "textures" / "textures.toml").read_text()
        (textures / "textures.toml").write_text(mutate_text(data, text, count=2), encoding="utf-8")
        with within():
            try:
                jobs = discover(Path(root))
            except EXPECTED:
                return
        job = data.draw(st.sampled_from(jobs), label="texture")
        _bake(bake, job, BuildWarnings())
