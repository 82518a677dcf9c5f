"""Particle bake: every preset bakes, the pack plays the same particles as the JSON,
and bad sources fail with one ``path: field: message`` line."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from game.assets.pack import PackError, encode_pack, load_pack_bytes, write_pack
from game.particles.compiled import effect_from_pack, load_compiled, load_effect_pack
from game.particles.curves import LUT_SIZE
from game.particles.errors import EffectError
from game.particles.simulation import ParticleSystem
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.particle.bake import bake, bake_file
from tools.asset_compiler.particle.discover import discover

SRC = Path(__file__).resolve().parents[4] / "assets_src"
PRESETS = ["bullet_impact", "explosion", "fire", "muzzle_flash", "smoke", "sparks", "steam"]


def test_discover_lists_every_effect_with_its_textures() -> None:
    jobs = discover(SRC)
    assert [j.name for j in jobs] == PRESETS
    by_name = {j.name: j for j in jobs}
    assert by_name["fire"].output == "particles/fire.swpak" and by_name["fire"].kind == "particle"
    names = [p.name for p in by_name["fire"].inputs]
    assert names == ["fire.particle.json", "flame_sheet.png", "glow.png"]
    assert discover(SRC / "nothing-here") == []


def _play(compiled, steps: int = 40) -> dict[str, np.ndarray]:
    system = ParticleSystem()
    system.play(compiled, (0.0, 1.0, 0.0), seed=5)
    system.step(steps)
    return system.particles.snapshot()


@pytest.mark.parametrize("job", discover(SRC), ids=lambda j: j.name)
def test_bake_round_trip_plays_the_same_particles(job, tmp_path: Path) -> None:
    warnings = BuildWarnings()
    meta, arrays = bake(job, warnings)
    assert warnings.lines == []
    assert meta["kind"] == "particle" and meta["lut_size"] == LUT_SIZE
    assert arrays["e0.color"].shape == (LUT_SIZE, 4) and arrays["e0.rate"].dtype == np.float32
    out = tmp_path / "fx.swpak"
    write_pack(out, meta, arrays)
    baked = load_effect_pack(out)
    source = load_compiled(job.inputs[0])
    assert baked.effect == source.effect
    assert sorted(baked.textures) == sorted(source.textures)
    for name, image in source.textures.items():
        assert baked.textures[name].dtype == np.uint8 and np.array_equal(baked.textures[name], image)
    a, b = _play(baked), _play(source)
    for name in a:
        assert a[name].tobytes() == b[name].tobytes(), name
    assert encode_pack(meta, arrays) == encode_pack(*bake(job, BuildWarnings()))  # deterministic


def _copy_fire(tmp_path: Path) -> Path:
    folder = tmp_path / "particles"
    shutil.copytree(SRC / "particles" / "textures", folder / "textures")
    shutil.copy(SRC / "particles" / "fire.particle.json", folder)
    return folder / "fire.particle.json"


def test_bad_sources_raise_one_line_source_errors(tmp_path: Path) -> None:
    path = _copy_fire(tmp_path)
    doc = json.loads(path.read_text())
    doc["emitters"][0]["shape"]["radius"] = -1
    path.write_text(json.dumps(doc))
    with pytest.raises(SourceError) as info:
        bake_file(path)
    assert str(info.value) == f"{path}: emitters[0].shape.radius: must be >= 0"
    # discover still lists a broken file (the bake reports it) with just the JSON as input
    assert [j.inputs for j in discover(tmp_path)] == [(path,)]
    doc["emitters"][0]["shape"]["radius"] = 0.2
    doc["emitters"][0]["render"]["texture"] = "textures/missing.png"
    path.write_text(json.dumps(doc))
    with pytest.raises(SourceError, match=r"emitters\[0\]\.render\.texture: texture not found"):
        bake_file(path)
    (path.parent / "textures" / "broken.png").write_bytes(b"not a png")
    doc["emitters"][0]["render"]["texture"] = "textures/broken.png"
    path.write_text(json.dumps(doc))
    with pytest.raises(SourceError, match="cannot read texture"):
        bake_file(path)
    path.write_text("{")
    with pytest.raises(SourceError, match="invalid JSON"):
        bake_file(path)


def test_bake_warnings(tmp_path: Path) -> None:
    path = tmp_path / "quiet.particle.json"
    path.write_text(
        json.dumps(
            {
                "version": 1,
                "emitters": [
                    {"name": "a", "emission": {"rate": 0, "looping": False}, "flipbook": {"rows": 2, "cols": 2}}
                ],
            }
        )
    )
    warnings = BuildWarnings()
    bake_file(path, warnings)
    assert any("emits no particles" in w for w in warnings.lines)
    assert any("flipbook without a texture" in w for w in warnings.lines)


def test_bad_packs_are_refused(tmp_path: Path) -> None:
    meta, arrays = bake_file(SRC / "particles" / "sparks.particle.json")
    wrong_kind = load_pack_bytes(encode_pack({**meta, "kind": "model"}, arrays))
    with pytest.raises(PackError, match="kind: not a particle pack"):
        effect_from_pack(wrong_kind)
    missing = dict(arrays)
    del missing["e0.size"]
    with pytest.raises(PackError, match="e0.size: missing section"):
        effect_from_pack(load_pack_bytes(encode_pack(meta, missing)))
    bad_shape = {**arrays, "e0.size": np.zeros(3, np.float32)}
    with pytest.raises(PackError, match="e0.size: must be float32"):
        effect_from_pack(load_pack_bytes(encode_pack(meta, bad_shape)))
    bad_effect = {**meta, "effect": {**meta["effect"], "version": 9}}
    with pytest.raises(EffectError, match="version: unsupported version 9"):
        effect_from_pack(load_pack_bytes(encode_pack(bad_effect, arrays)))
