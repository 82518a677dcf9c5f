"""sweetwater-assets against a hostile mod (issue 11, items 9, 10 and 14): crafted packs and
sources end in one line and exit 1, never a hang or a traceback; no path in a source reaches
outside the source tree. Images and their limits (item 13): texture/test_texture_limits.py."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from game.assets import model as model_format
from game.assets.pack import encode_pack, write_pack
from tests.game.assets.test_kinds import two_joint_model
from tests.game.assets.test_level import tiny_level
from tests.tools.asset_compiler.level.gltf_samples import quad_level
from tools.asset_compiler.errors import BuildWarnings, SourceError

REPO = Path(__file__).resolve().parents[3]


def run(*args: Any, timeout: float = 60) -> subprocess.CompletedProcess:
    """The console entry point in a subprocess; a hang fails the test instead of stopping it."""
    return subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=timeout,
    )


def one_line_failure(result: subprocess.CompletedProcess, *needles: str) -> None:
    assert result.returncode == 1, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "internal error" not in lines[0] and "Traceback" not in result.stderr, result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def model_pack_file(tmp_path: Path, name: str = "bad.swpak", **arrays_or_meta: Any) -> Path:
    meta, arrays = model_format.model_pack(two_joint_model(), "test")
    for key, value in arrays_or_meta.items():
        (arrays if "." in key else meta)[key] = value
    path = tmp_path / name
    path.write_bytes(encode_pack(meta, arrays))
    return path


# ---------------------------------------------------------------- item 9: packs


@pytest.mark.parametrize("parents", [[-1, 1], [1, 0], [-1, 5]], ids=["self-parent", "cycle", "out of range"])
@pytest.mark.parametrize("command", ["inspect", "validate"])
def test_a_bad_skeleton_is_one_line_not_a_hang_or_a_traceback(tmp_path: Path, parents: list, command: str) -> None:
    path = model_pack_file(tmp_path, **{model_format.SKELETON_PARENTS: np.array(parents, np.int32)})
    result = run(command, path, timeout=60)
    one_line_failure(result, str(path), "skeleton parents out of order")


def test_inspect_still_shows_a_refused_packs_sections(tmp_path: Path) -> None:
    path = model_pack_file(tmp_path, **{model_format.SKELETON_PARENTS: np.array([1, 0], np.int32)})
    result = run("inspect", path)
    assert result.returncode == 1 and "skeleton.parents" in result.stdout and "skeleton:" not in result.stdout


@pytest.mark.parametrize(
    "edit,needle",
    [
        (lambda m, a: m.update(lights=[{"type": "point", "name": "p"}]), "lights[0].color: missing"),
        (lambda m, a: m["entities"][0]["properties"].update(key=7), "properties.key: expected"),
        (lambda m, a: m["materials"][0].update(normal_texture="../../x.swpak"), "normal_texture"),
    ],
    ids=["light without colour", "door key a number", "texture path"],
)
def test_validate_checks_a_level_as_the_game_reads_it(tmp_path: Path, edit, needle: str) -> None:
    meta, arrays = tiny_level()
    edit(meta, arrays)
    write_pack(tmp_path / "level.swpak", meta, arrays)
    one_line_failure(run("validate", tmp_path / "level.swpak"), str(tmp_path / "level.swpak"), needle)


def test_validate_says_ok_for_each_kind(built_assets: Path) -> None:
    packs = [built_assets / p for p in ("levels/hangar.swpak", "models/soldier.swpak", "textures/crate.swpak")]
    packs += [built_assets / "particles/fire.swpak", built_assets / "sounds/jump.swpak"]
    result = run("validate", *packs)
    assert result.returncode == 0, result.stderr
    for kind in ("level", "model", "texture", "particle", "sound"):
        assert f"ok ({kind})" in result.stdout


def test_an_unknown_kind_is_refused(tmp_path: Path) -> None:
    write_pack(tmp_path / "x.swpak", {"kind": "font"}, {})
    one_line_failure(run("validate", tmp_path / "x.swpak"), "unknown pack kind 'font'")


# ---------------------------------------------------------------- item 10: Python errors


@pytest.mark.parametrize("literal", ["1e400", "-1e400", "12345678901234567890123"], ids=["inf", "-inf", "huge"])
def test_pack_metadata_with_an_infinite_or_huge_count_is_one_line(tmp_path: Path, literal: str) -> None:
    """1e400 reads as infinity (int() of it raised OverflowError); a mod's own writer may put it there."""
    meta, arrays = model_format.model_pack(two_joint_model(), "test")
    text = json.dumps(meta, sort_keys=True).replace('"frames": 3', f'"frames": {literal}')
    assert literal in text
    path = tmp_path / "inf.swpak"
    path.write_bytes(encode_with_meta(text.encode(), arrays))
    for command in ("validate", "inspect"):
        one_line_failure(run(command, path), str(path), "metadata is not valid JSON")


def encode_with_meta(meta_bytes: bytes, arrays: dict) -> bytes:
    """A pack whose metadata is ``meta_bytes`` as given (even JSON the writer would refuse)."""
    from game.assets import pack as p

    names = sorted(arrays)
    meta_offset = p.HEADER_SIZE + p.ENTRY_SIZE * len(names)
    cursor = p._align(meta_offset + len(meta_bytes))
    entries, blobs = [], []
    for name in names:
        array = np.ascontiguousarray(arrays[name])
        code = p._dtype_code(array, name)
        data = array.astype(p.DTYPES[code]).tobytes()
        shape = list(array.shape) + [0] * (p.MAX_DIMS - array.ndim)
        entries.append(p._ENTRY.pack(name.encode(), code, array.ndim, 0, p._hash(data), cursor, len(data), *shape))
        blobs.append((cursor, data))
        cursor = p._align(cursor + len(data))
    out = bytearray(cursor)
    table = b"".join(entries)
    out[p.HEADER_SIZE : meta_offset] = table
    out[meta_offset : meta_offset + len(meta_bytes)] = meta_bytes
    for offset, data in blobs:
        out[offset : offset + len(data)] = data
    header = p._HEADER.pack(
        p.MAGIC, p.FORMAT_VERSION, 0, cursor, len(names), p.HEADER_SIZE, meta_offset, len(meta_bytes),
        p._hash(meta_bytes), p._hash(table),
    )  # fmt: skip
    out[: p.HEADER_HASHED] = header
    out[p.HEADER_HASHED : p.HEADER_SIZE] = p._HEADER_HASH.pack(p._hash(header))
    return bytes(out)


def _level_src(tmp_path: Path, edit) -> Path:
    builder = quad_level()
    edit(builder)
    builder.write_gltf(tmp_path / "src" / "levels" / "quad" / "quad.gltf")
    return tmp_path / "src"


@pytest.mark.parametrize(
    "text_edit,needle",
    [
        (lambda t: t.replace('"name": "Quad"', '"name": "Quad", "extras": {"n": ' + "9" * 5000 + "}"), "5000 digits"),
        (lambda t: t.replace('"name": "Quad"', '"name": "Quad", "extras": ' + "[" * 5000 + "]" * 5000), "nested"),
        (lambda t: t.replace('"name": "Quad"', '"name": "Quad", "scale": [1e400, 1, 1]'), "out of range"),
    ],
    ids=["huge integer", "deep nesting", "infinity"],
)
def test_hostile_gltf_json_is_one_line_and_exit_1(tmp_path: Path, text_edit, needle: str) -> None:
    src = _level_src(tmp_path, lambda b: None)
    gltf = src / "levels" / "quad" / "quad.gltf"
    gltf.write_text(text_edit(gltf.read_text()))
    result = run("build", src, "-o", tmp_path / "out")
    assert result.returncode == 1
    errors = [line for line in result.stderr.splitlines() if str(gltf) in line]
    assert errors and needle in errors[0] and "internal error" not in result.stderr, result.stderr


@pytest.mark.parametrize(
    "toml,needle",
    [
        ("[model]\nscale = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
        ("[model]\nscale = " + "9" * 5000, "out of range"),
        ("[model]\nscale = inf", "not a number a source may hold"),
        ("[model]\nscale = 1e-300", "model.scale must be a number"),
    ],
    ids=["deep nesting", "huge integer", "infinity", "vanishing scale"],
)
def test_hostile_anim_toml_is_one_line(tmp_path: Path, toml: str, needle: str) -> None:
    from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH
    from tools.asset_compiler.model.bake import bake_folder

    folder = tmp_path / "models" / "m"
    folder.mkdir(parents=True)
    (folder / "m.md5mesh").write_text(MESH)
    (folder / "wave.md5anim").write_text(ANIM)
    (folder / "m.anim.toml").write_text(toml)
    with pytest.raises(SourceError, match=needle) as err:
        bake_folder(folder, BuildWarnings())
    assert str(err.value).startswith(str(folder / "m.anim.toml"))


@pytest.mark.parametrize(
    "toml,needle",
    [
        ("[crate]\nstrength = " + "{a = " * 3000 + "1" + "}" * 3000, "nested"),
        ("[crate]\nmax_size = " + "9" * 5000, "range"),
    ],
    ids=["deep nesting", "huge integer"],
)
def test_hostile_textures_toml_is_one_line(tmp_path: Path, toml: str, needle: str) -> None:
    from tools.asset_compiler.texture.settings import read_settings_file

    (tmp_path / "textures.toml").write_text(toml)
    with pytest.raises(SourceError, match=needle):
        read_settings_file(tmp_path / "textures.toml")


# ---------------------------------------------------------------- item 14: paths


@pytest.mark.parametrize("where", ["absolute", "climbs out", "link out"])
def test_a_sprite_path_outside_the_effects_folder_is_refused(tmp_path: Path, where: str) -> None:
    from tools.asset_compiler.particle.bake import bake_file

    secret = tmp_path / "secret.png"
    Image.new("RGBA", (4, 4), (255, 0, 0, 255)).save(secret)
    folder = tmp_path / "src" / "particles"
    (folder / "textures").mkdir(parents=True)
    name = {"absolute": str(secret), "climbs out": "../../secret.png", "link out": "textures/link.png"}[where]
    if where == "link out":
        os.symlink(secret, folder / "textures" / "link.png")
    effect = json.loads((REPO / "assets_src/particles/sparks.particle.json").read_text())
    effect["emitters"][0].setdefault("render", {})["texture"] = name
    (folder / "fx.particle.json").write_text(json.dumps(effect))
    with pytest.raises(SourceError, match="render.texture: texture .* it must be a file below the effect's folder"):
        bake_file(folder / "fx.particle.json")


@pytest.mark.parametrize("uri", ["../../../outside.bin", "%2e%2e/%2e%2e/%2e%2e/outside.bin", "link.bin"])
def test_a_gltf_buffer_outside_the_source_root_is_refused(tmp_path: Path, uri: str) -> None:
    from tools.asset_compiler.level.bake import bake_file

    path = quad_level().write_gltf(tmp_path / "src" / "levels" / "q" / "q.gltf")
    (tmp_path / "outside.bin").write_bytes(path.with_suffix(".bin").read_bytes())
    if uri == "link.bin":
        os.symlink(tmp_path / "outside.bin", path.parent / "link.bin")
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] = uri
    path.write_text(json.dumps(doc))
    with pytest.raises(SourceError, match="buffer 0: uri .* resolves outside"):
        bake_file(path, BuildWarnings())


def test_a_source_file_linked_from_outside_is_never_read(tmp_path: Path) -> None:
    """A mod's tree may hold a link to any file on the machine: the build refuses to read it."""
    from tests.tools.asset_compiler.model.md5_samples import MESH

    (tmp_path / "elsewhere.md5mesh").write_text(MESH)
    folder = tmp_path / "src" / "models" / "m"
    folder.mkdir(parents=True)
    os.symlink(tmp_path / "elsewhere.md5mesh", folder / "m.md5mesh")
    one_line_failure(run("build", tmp_path / "src", "-o", tmp_path / "out"), "resolves outside the source folder")
    assert not (tmp_path / "out" / "models").exists()


def test_a_source_folder_linked_from_outside_is_never_read(tmp_path: Path) -> None:
    """A linked folder (not only a linked file), a path climbing through a link with ``..``,
    a FIFO: each refused; files inside, and links that stay inside, are read."""
    from tools.asset_compiler.sources import SourceFolder

    src, elsewhere = tmp_path / "src", tmp_path / "elsewhere"
    (src / "models" / "ok").mkdir(parents=True)
    elsewhere.mkdir()
    (elsewhere / "m.md5mesh").write_text("x")
    (src / "models" / "ok" / "m.md5mesh").write_text("x")
    os.symlink(elsewhere, src / "models" / "linked")
    os.symlink(src / "models" / "ok", src / "models" / "alias")
    os.symlink(elsewhere / "sub", src / "models" / "up")
    (elsewhere / "sub").mkdir()
    os.mkfifo(src / "models" / "ok" / "pipe.md5mesh")
    folder = SourceFolder(src)
    assert folder.problem(src / "models" / "ok" / "m.md5mesh") is None
    assert folder.problem(src / "models" / "alias" / "m.md5mesh") is None
    assert "resolves outside" in (folder.problem(src / "models" / "linked" / "m.md5mesh") or "")
    assert "resolves outside" in (folder.problem(f"{src}/models/up/../m.md5mesh") or "")
    assert "not a regular file" in (folder.problem(src / "models" / "ok" / "pipe.md5mesh") or "")
    assert "resolves outside" in (folder.problem(tmp_path / "elsewhere" / "m.md5mesh") or "")


def test_a_bake_the_game_would_refuse_fails_and_keeps_the_old_pack(tmp_path: Path, monkeypatch) -> None:
    """The build checks each bake with the game's reader before writing (jobs.bake_job)."""
    from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH
    from tools.asset_compiler import build as build_module
    from tools.asset_compiler.model import bake as model_bake

    folder = tmp_path / "src" / "models" / "m"
    folder.mkdir(parents=True)
    (folder / "m.md5mesh").write_text(MESH)
    (folder / "wave.md5anim").write_text(ANIM)
    assert build_module.build(tmp_path / "src", tmp_path / "out").ok
    good = (tmp_path / "out" / "models" / "m.swpak").read_bytes()
    real = model_bake.bake

    def cyclic(job, warnings):  # an importer bug (or a source it misreads): a cycle in the skeleton
        meta, arrays = real(job, warnings)
        arrays[model_format.SKELETON_PARENTS] = np.roll(np.arange(len(meta["joints"]), dtype=np.int32), 1)
        return meta, arrays

    monkeypatch.setattr(model_bake, "bake", cyclic)
    (folder / "wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 12"))
    report = build_module.build(tmp_path / "src", tmp_path / "out")
    (result,) = report.results
    assert result.status == "failed" and "the baked pack would be refused by the game" in result.error
    assert "skeleton parents out of order" in result.error and "internal error" not in result.error
    assert (tmp_path / "out" / "models" / "m.swpak").read_bytes() == good
