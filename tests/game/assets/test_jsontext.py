"""Untrusted JSON (sources, pack metadata) is refused in one line, never with a Python error."""

from __future__ import annotations

import numpy as np
import pytest

from game.assets.jsontext import MAX_DEPTH, JsonProblem, parse_json
from game.assets.pack import encode_pack, load_pack_bytes
from game.errors import PackError
from game.particles.effect import load_effect
from game.particles.errors import EffectError

HOSTILE = {
    "deep nesting": "[" * 100_000 + "]" * 100_000,
    "nesting past the limit": "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1),
    "5000-digit integer": '{"rate": ' + "9" * 5000 + "}",
    "20-digit integer": '{"rate": 12345678901234567890}',
    "NaN": '{"rate": NaN}',
    "Infinity": '{"rate": -Infinity}',
    "truncated": '{"rate": [1, 2',
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_parse_json_refuses_with_a_reason(name):
    with pytest.raises(JsonProblem):
        parse_json(HOSTILE[name])


def test_depth_error_names_the_line():
    text = '{\n  "a":\n' + "[" * (MAX_DEPTH + 5) + "]" * (MAX_DEPTH + 5) + "\n}"
    with pytest.raises(JsonProblem) as info:
        parse_json(text)
    assert info.value.line == 3


def test_brackets_inside_strings_do_not_count():
    text = '["' + "[" * 500 + '", {"b": "}}}}"}]'
    assert parse_json(text)[0] == "[" * 500


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_particle_json_is_one_line(tmp_path, name):
    path = tmp_path / "fire.particle.json"
    path.write_text(HOSTILE[name])
    with pytest.raises(EffectError) as info:
        load_effect(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_pack_with_hostile_metadata_is_refused():
    import json as stdlib_json

    good = encode_pack({"kind": "model", "x": 1}, {"a": np.zeros(4, np.float32)})
    deep: dict = {"kind": "model"}
    node = deep
    for _ in range(MAX_DEPTH + 2):
        node["n"] = {}
        node = node["n"]
    bad = encode_pack(deep, {"a": np.zeros(4, np.float32)})
    assert load_pack_bytes(good).meta["x"] == 1
    with pytest.raises(PackError, match="metadata is not valid JSON"):
        load_pack_bytes(bad)
    assert stdlib_json.loads(stdlib_json.dumps(deep))  # plain json would have taken it
