"""The .particle.json format: presets load, round trips are exact, every error is one clear line."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from game.particles.effect import Effect, effect_from_dict, effect_to_dict, effect_to_json, load_effect, save_effect
from game.particles.errors import EffectError

PRESETS = Path(__file__).resolve().parents[3] / "assets_src" / "particles"
PRESET_NAMES = ["fire", "smoke", "sparks", "muzzle_flash", "explosion", "bullet_impact", "steam"]

MINIMAL = {"version": 1, "name": "m", "emitters": [{"name": "a"}]}


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_presets_load_and_round_trip(name: str, tmp_path: Path) -> None:
    effect = load_effect(PRESETS / f"{name}.particle.json")
    assert effect.name == name and effect.emitters
    again = effect_from_dict(json.loads(effect_to_json(effect)))
    assert again == effect
    out = tmp_path / f"{name}.particle.json"
    save_effect(effect, out)
    assert load_effect(out) == effect
    assert out.read_text() == effect_to_json(effect)  # canonical: saving twice gives the same bytes
    assert not list(tmp_path.glob(".*.tmp"))  # atomic write leaves no temp file


def test_defaults_fill_a_minimal_effect() -> None:
    effect = effect_from_dict(MINIMAL)
    e = effect.emitters[0]
    assert e.emission.looping and e.emission.duration == 1.0 and e.shape.type == "point"
    assert e.render.blend == "additive" and e.start.lifetime.min == 1.0
    assert effect_from_dict(effect_to_dict(effect)) == effect


def test_tree_round_trip_and_walk_order() -> None:
    doc = copy.deepcopy(MINIMAL)
    doc["emitters"][0]["children"] = [
        {"trigger": "death", "emitter": {"name": "b", "children": [{"trigger": "birth", "emitter": {"name": "c"}}]}},
        {"trigger": "collision", "emitter": {"name": "d"}},
    ]
    effect = effect_from_dict(doc)
    paths = [p for p, _ in effect.walk()]
    assert paths == [
        "emitters[0]",
        "emitters[0].children[0].emitter",
        "emitters[0].children[0].emitter.children[0].emitter",
        "emitters[0].children[1].emitter",
    ]
    assert effect_from_dict(effect_to_dict(effect)) == effect


def _with(path: str, value) -> dict:
    """MINIMAL with one field set; ``path`` like 'emitters.0.shape.radius'."""
    doc = copy.deepcopy(MINIMAL)
    node = doc
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if key.isdigit() else node.setdefault(key, {})
    last = keys[-1]
    node[int(last) if last.isdigit() else last] = value
    return doc


ERRORS = [
    (_with("version", 2), "version: unsupported version 2 (this runtime reads version 1)"),
    ({"name": "x", "emitters": [{}]}, "version: required (this runtime reads version 1)"),
    (_with("emitters", []), "emitters: must be a non-empty list"),
    (_with("bogus", 1), "bogus: unknown field"),
    (_with("emitters.0.colour", 1), "emitters[0].colour: unknown field"),
    (_with("emitters.0.seed", -1), "emitters[0].seed: must be >= 0"),
    (_with("emitters.0.seed", 1.5), "emitters[0].seed: must be an integer"),
    (_with("emitters.0.shape.radius", -1), "emitters[0].shape.radius: must be >= 0"),
    (
        _with("emitters.0.shape.type", "torus"),
        "emitters[0].shape.type: must be one of point, sphere, hemisphere, cone, box, circle, edge",
    ),
    (_with("emitters.0.shape.angle", 120), "emitters[0].shape.angle: must be <= 90"),
    (_with("emitters.0.shape.size", [1, 2]), "emitters[0].shape.size: must be a list of 3 numbers"),
    (_with("emitters.0.shape.emit_from", "edge"), "emitters[0].shape.emit_from: must be one of volume, surface"),
    (_with("emitters.0.emission.duration", 0), "emitters[0].emission.duration: must be > 0"),
    (_with("emitters.0.emission.looping", "yes"), "emitters[0].emission.looping: must be true or false"),
    (_with("emitters.0.emission.max_particles", 0), "emitters[0].emission.max_particles: must be >= 1"),
    (_with("emitters.0.emission.rate", -5), "emitters[0].emission.rate: must be >= 0"),
    (_with("emitters.0.emission.rate", [[0, 1], [0.5]]), "emitters[0].emission.rate[1]: a key must be [t, value]"),
    (_with("emitters.0.emission.rate", [[1, 1], [0.5, 2]]), "emitters[0].emission.rate[1].t: keys must be sorted by t"),
    (
        _with("emitters.0.emission.rate", []),
        "emitters[0].emission.rate: must be a number or a non-empty list of [t, value] keys",
    ),
    (_with("emitters.0.emission.bursts", [{"count": -1}]), "emitters[0].emission.bursts[0].count: must be >= 0"),
    (_with("emitters.0.emission.bursts", [{"repeat": 0}]), "emitters[0].emission.bursts[0].repeat: must be >= 1"),
    (_with("emitters.0.emission.bursts", [{"interval": 0}]), "emitters[0].emission.bursts[0].interval: must be > 0"),
    (_with("emitters.0.emission.bursts", [{"when": 0}]), "emitters[0].emission.bursts[0].when: unknown field"),
    (_with("emitters.0.emission.bursts", {}), "emitters[0].emission.bursts: must be a list"),
    (_with("emitters.0.start.lifetime", 0), "emitters[0].start.lifetime: must be > 0"),
    (_with("emitters.0.start.lifetime", {"min": 2, "max": 1}), "emitters[0].start.lifetime.max: must be >= min"),
    (_with("emitters.0.start.lifetime", {"min": 2}), "emitters[0].start.lifetime: a range needs min and max"),
    (_with("emitters.0.start.speed", "fast"), "emitters[0].start.speed: must be a number or {min, max}"),
    (_with("emitters.0.start.size", -0.1), "emitters[0].start.size: must be >= 0"),
    (_with("emitters.0.start.spread", 200), "emitters[0].start.spread: must be <= 180"),
    (_with("emitters.0.start.direction", [0, 0, 0]), "emitters[0].start.direction: must not be zero"),
    (_with("emitters.0.start.color", [1, 1, 1]), "emitters[0].start.color: must be a list of 4 numbers"),
    (_with("emitters.0.start.color", [1, -1, 1, 1]), "emitters[0].start.color[1]: must be >= 0"),
    (_with("emitters.0.start.color", "red"), "emitters[0].start.color: must be [r, g, b, a] or {min, max}"),
    (_with("emitters.0.forces.drag", -1), "emitters[0].forces.drag: must be >= 0"),
    (_with("emitters.0.forces.gravity", [0, "down", 0]), "emitters[0].forces.gravity[1]: must be a number"),
    (_with("emitters.0.forces.turbulence", {"strength": -1}), "emitters[0].forces.turbulence.strength: must be >= 0"),
    (_with("emitters.0.forces.vortex", {"axis": [0, 0, 0]}), "emitters[0].forces.vortex.axis: must not be zero"),
    (_with("emitters.0.forces.attractors", [{"radius": -1}]), "emitters[0].forces.attractors[0].radius: must be >= 0"),
    (
        _with("emitters.0.over_lifetime.color", [{"t": 0.5}]),
        "emitters[0].over_lifetime.color[0]: a stop needs t and color",
    ),
    (
        _with("emitters.0.over_lifetime.color", [{"t": 1.5, "color": [1, 1, 1, 1]}]),
        "emitters[0].over_lifetime.color[0].t: must be <= 1",
    ),
    (
        _with("emitters.0.over_lifetime.color", [{"t": 0.5, "color": [1, 1, 1, 1]}, {"t": 0.2, "color": [1, 1, 1, 1]}]),
        "emitters[0].over_lifetime.color[1].t: stops must be sorted by t",
    ),
    (_with("emitters.0.over_lifetime.size", [[0, -1]]), "emitters[0].over_lifetime.size[0].value: must be >= 0"),
    (_with("emitters.0.over_lifetime.speed", [[2, 1]]), "emitters[0].over_lifetime.speed[0].t: must be <= 1"),
    (_with("emitters.0.flipbook.rows", 0), "emitters[0].flipbook.rows: must be >= 1"),
    (_with("emitters.0.flipbook.mode", "loop"), "emitters[0].flipbook.mode: must be one of fps, lifetime"),
    (_with("emitters.0.flipbook.fps", 0), "emitters[0].flipbook.fps: must be > 0"),
    (
        _with("emitters.0.render.blend", "multiply"),
        "emitters[0].render.blend: must be one of additive, alpha, premultiplied",
    ),
    (
        _with("emitters.0.render.sort", "random"),
        "emitters[0].render.sort: must be one of none, distance, oldest_first, youngest_first",
    ),
    (_with("emitters.0.render.space", "screen"), "emitters[0].render.space: must be one of world, local"),
    (_with("emitters.0.render.texture", ""), "emitters[0].render.texture: must be a non-empty string"),
    (_with("emitters.0.render.soft_fade", -1), "emitters[0].render.soft_fade: must be >= 0"),
    (_with("emitters.0.collision.bounce", 3), "emitters[0].collision.bounce: must be <= 2"),
    (_with("emitters.0.collision.friction", 1.5), "emitters[0].collision.friction: must be <= 1"),
    (_with("emitters.0.collision.enabled", 1), "emitters[0].collision.enabled: must be true or false"),
    (_with("emitters.0.shape", 5), "emitters[0].shape: must be an object"),
    (
        _with("emitters.0.children", [{"emitter": {}}]),
        "emitters[0].children[0].trigger: required (birth, death or collision)",
    ),
    (
        _with("emitters.0.children", [{"trigger": "hit", "emitter": {}}]),
        "emitters[0].children[0].trigger: must be one of birth, death, collision",
    ),
    (_with("emitters.0.children", [{"trigger": "death"}]), "emitters[0].children[0].emitter: required"),
    (
        _with("emitters.0.children", [{"trigger": "death", "emitter": {"name": "a"}}]),
        "emitters[0].children[0].emitter.name: duplicate emitter name 'a'",
    ),
    (_with("emitters.0.emission.duration", float("nan")), "emitters[0].emission.duration: must be finite"),
]


@pytest.mark.parametrize("doc,message", ERRORS, ids=[m.split(":")[0] + ":" + m.split(": ")[1][:18] for _, m in ERRORS])
def test_validation_errors(doc: dict, message: str) -> None:
    with pytest.raises(EffectError) as info:
        effect_from_dict(doc, "fx.particle.json")
    assert str(info.value) == f"fx.particle.json: {message}"
    assert "\n" not in str(info.value)


def test_file_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.particle.json"
    bad.write_text('{"version": 1, "emitters": [\n')
    with pytest.raises(EffectError, match=r"bad\.particle\.json: line 2: invalid JSON"):
        load_effect(bad)
    with pytest.raises(EffectError, match="No such file"):
        load_effect(tmp_path / "missing.particle.json")
    bad.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(EffectError, match="not UTF-8"):
        load_effect(bad)
    bad.write_text("[1, 2]")
    with pytest.raises(EffectError, match=r"\(top\): must be an object"):
        load_effect(bad)


def test_effect_error_fields() -> None:
    err = EffectError("a.json", "emitters[0].shape.radius", "must be >= 0")
    assert str(err) == "a.json: emitters[0].shape.radius: must be >= 0"
    assert (err.path, err.field, err.message) == ("a.json", "emitters[0].shape.radius", "must be >= 0")
    assert isinstance(Effect(), Effect)
