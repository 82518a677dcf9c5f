"""The entity vocabulary as the compiler applies it: node extras -> entity, or one error.

The rules themselves live in :mod:`tools.asset_compiler.level.schema` (shared with the
Blender add-on and docs/levels.md); this module turns their messages into the one-line
:class:`SourceError` that names the file and the node.
"""

from __future__ import annotations

from typing import Any

from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.level import schema

FACINGS = schema.FACINGS
ITEMS = schema.ITEMS
KEYS = schema.KEYS
ENTITY_TYPES = schema.ENTITY_TYPES
GEOMETRY_FLAGS = schema.FLAG_NAMES
# type -> property -> (kind, default or None when required): the schema, flattened
SCHEMAS: dict[str, dict[str, tuple[str, Any]]] = {
    spec.name: {f.name: (f.kind, f.default) for f in spec.fields} for spec in schema.ENTITY_LIST
}


def entity_from_extras(path: str, node_name: str, extras: Any) -> dict[str, Any] | None:
    """The entity type and full properties for a node, None if it is not an entity."""
    entity, problems = schema.entity_from_extras(extras)
    if problems:
        raise SourceError(path, None, f"node {node_name}: {problems[0]}")
    return entity


def check_level(path: str, entities: list[dict[str, Any]], crosses_plane: bool) -> None:
    """The level-wide rules (one player start, keys that exist, ...): the first broken one."""
    problems = schema.level_problems(
        [(e["name"], e["type"], e["properties"], tuple(e["position"])) for e in entities], crosses_plane
    )
    if problems:
        raise SourceError(path, None, schema.problem_line(*problems[0]))
