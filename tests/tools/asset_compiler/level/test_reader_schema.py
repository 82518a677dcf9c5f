"""The level pack reader's entity table (game/assets/level.py) is the level schema's
(tools/asset_compiler/level/schema.py): what the compiler lets into a pack, the reader
lets the game use, and nothing else."""

from __future__ import annotations

import pytest

from game.assets.level import ENTITY_PROPERTIES, PropertyRule
from tools.asset_compiler.level import schema


def test_every_entity_type_and_property_is_the_schemas() -> None:
    assert tuple(ENTITY_PROPERTIES) == schema.ENTITY_TYPES
    for spec in schema.ENTITY_LIST:
        expected = {f.name: PropertyRule(f.kind, tuple(f.choices), f.maximum, f.required) for f in spec.fields}
        assert ENTITY_PROPERTIES[spec.name] == expected, spec.name


@pytest.mark.parametrize(
    "value", [0, 1, 2.5, -1, 0.0, 1000, 10**6, "x", "", "left", "rifle", None, True, [1], {"a": 1}, 1e300]
)
def test_the_reader_accepts_exactly_what_the_schema_accepts(value) -> None:
    for spec in schema.ENTITY_LIST:
        for field in spec.fields:
            rule = ENTITY_PROPERTIES[spec.name][field.name]
            assert (rule.problem(value) is None) == (field.check(value) is None), (spec.name, field.name, value)


def test_the_schemas_property_bound_is_the_limits_table() -> None:
    """schema.py imports nothing outside the standard library (the add-on carries it), so it
    keeps the number itself: it must be game/assets/limits.py's."""
    from game.assets.limits import MAX_PROPERTY

    assert schema.PROPERTY_MAX == MAX_PROPERTY
    numbers = [f for spec in schema.ENTITY_LIST for f in spec.fields if f.kind in ("distance", "positive")]
    assert numbers and all(f.maximum == MAX_PROPERTY for f in numbers)
