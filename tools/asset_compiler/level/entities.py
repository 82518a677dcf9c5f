"""The entity vocabulary: which node extras make an entity, and what each may carry.

A node is an entity when its extras (Blender: custom properties) have an ``entity``
key. Every other extras key is checked against the type's schema below, so a typo
("patroll") is an error, not a silently ignored property. docs/levels.md lists it all.
"""

from __future__ import annotations

from typing import Any

from tools.asset_compiler.errors import SourceError

FACINGS = ("left", "right")
ITEMS = ("ammo", "health", "rifle", "shotgun", "keycard_red", "keycard_blue", "keycard_yellow")
KEYS = ("none", "red", "blue", "yellow")

# property -> (type check name, default or None when required)
SCHEMAS: dict[str, dict[str, tuple[str, Any]]] = {
    "player_start": {"facing": ("facing", "right")},
    "guard": {"patrol": ("distance", 4.0), "facing": ("facing", "left"), "weapon": ("word", "rifle")},
    "pickup": {"item": ("item", None), "amount": ("count", 1)},
    "door": {"key": ("key", "none"), "open_height": ("distance", 2.5)},
    "elevator": {"travel": ("distance", None), "speed": ("speed", 2.0), "wait": ("distance", 1.5)},
    "exit": {"next": ("word", "")},
    "checkpoint": {},
    "crate": {"mass": ("speed", 20.0)},
}
ENTITY_TYPES = tuple(SCHEMAS)
# extras keys that tell the level bake about geometry, never entity properties
GEOMETRY_FLAGS = ("collision", "shadow", "visible")


def _check(kind: str, value: Any) -> str | None:
    """None when ``value`` fits ``kind``, else what was expected."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind == "distance":
        return None if number and value >= 0 else "a number of metres >= 0"
    if kind == "speed":
        return None if number and value > 0 else "a number > 0"
    if kind == "count":
        return None if isinstance(value, int) and not isinstance(value, bool) and value > 0 else "a whole number > 0"
    if kind == "facing":
        return None if value in FACINGS else f"one of {', '.join(FACINGS)}"
    if kind == "item":
        return None if value in ITEMS else f"one of {', '.join(ITEMS)}"
    if kind == "key":
        return None if value in KEYS else f"one of {', '.join(KEYS)}"
    if kind == "word":
        return None if isinstance(value, str) else "a string"
    raise AssertionError(kind)


def entity_from_extras(path: str, node_name: str, extras: Any) -> dict[str, Any] | None:
    """The entity type and full properties for a node, None if it is not an entity."""
    if not isinstance(extras, dict) or "entity" not in extras:
        return None
    kind = extras["entity"]
    if not isinstance(kind, str):
        raise SourceError(path, None, f"node {node_name}: extras 'entity' must be a string, got {kind!r}")
    schema = SCHEMAS.get(kind)
    if schema is None:
        raise SourceError(
            path, None, f"node {node_name}: unknown entity type {kind!r}; known: {', '.join(ENTITY_TYPES)}"
        )
    properties: dict[str, Any] = {}
    for key, value in extras.items():
        if key == "entity" or key in GEOMETRY_FLAGS:
            continue
        if key not in schema:
            allowed = ", ".join(schema) or "none"
            raise SourceError(path, None, f"node {node_name}: {kind} has no property {key!r} (allowed: {allowed})")
        problem = _check(schema[key][0], value)
        if problem:
            raise SourceError(path, None, f"node {node_name}: {kind} {key} = {value!r}: expected {problem}")
        properties[key] = float(value) if schema[key][0] in ("distance", "speed") else value
    for key, (_, default) in schema.items():
        if key not in properties:
            if default is None:
                raise SourceError(path, None, f"node {node_name}: {kind} needs {key!r}")
            properties[key] = default
    return {"type": kind, "properties": properties}
