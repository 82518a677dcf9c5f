"""The level vocabulary, in one place: entity types, their properties, geometry flags and
the level-wide rules.

Everything that knows what a level may contain comes from here: the compiler's checks
(:mod:`tools.asset_compiler.level.entities`, :mod:`tools.asset_compiler.level.bake`), the
Blender add-on's typed fields and its Validate button (``tools/blender_addon``), and the
property tables in docs/levels.md (:func:`markdown_tables`, a test keeps the doc equal).

This module is pure Python with no imports outside the standard library: the add-on's
zip carries a byte-for-byte copy of it (a test checks the copy), so Blender's own
Python can use it without the project installed. Messages are the exact text the
command line prints after ``path: `` (and ``node NAME: `` for one object).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

# how far (metres) an entity may stand off the play plane z = 0 and still be on it
PLANE_TOLERANCE = 0.01


@dataclass(frozen=True)
class Field:
    """One entity property: its value type, default (None: required) and range."""

    name: str
    kind: str  # "distance" (>= 0), "positive" (> 0), "count" (whole > 0), "choice", "text"
    default: Any
    help: str
    choices: tuple[str, ...] = ()
    unit: str = ""
    maximum: float | None = None  # hard upper bound (checked), None: unbounded
    soft_max: float | None = None  # where the add-on's slider ends (a hint, not a check)

    @property
    def required(self) -> bool:
        return self.default is None

    def expected(self) -> str:
        """What a valid value is, as the error message says it."""
        unit = f"{self.unit} " if self.unit else ""
        if self.kind == "distance":
            text = f"a number of {unit}>= 0" if unit else "a number >= 0"
        elif self.kind == "positive":
            text = f"a number of {unit}> 0" if unit else "a number > 0"
        elif self.kind == "count":
            text = "a whole number > 0"
        elif self.kind == "choice":
            return f"one of {', '.join(self.choices)}"
        else:
            return "a string"
        if self.maximum is not None:
            text += f" and <= {self.maximum:g}"
        return text

    def check(self, value: Any) -> str | None:
        """None when ``value`` is valid, else what was expected."""
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if self.kind == "distance":
            ok = number and value >= 0
        elif self.kind == "positive":
            ok = number and value > 0
        elif self.kind == "count":
            ok = isinstance(value, int) and not isinstance(value, bool) and value > 0
        elif self.kind == "choice":
            ok = isinstance(value, str) and value in self.choices
        elif self.kind == "text":
            ok = isinstance(value, str)
        else:
            raise AssertionError(self.kind)
        if ok and number and self.maximum is not None:
            ok = value <= self.maximum
        return None if ok else self.expected()

    def normalize(self, value: Any) -> Any:
        """The value as the pack stores it (numbers of metres etc. as floats)."""
        return float(value) if self.kind in ("distance", "positive") else value

    @property
    def minimum(self) -> float | None:
        """The smallest valid number (for the add-on's field), None for non-numbers."""
        return {"distance": 0.0, "positive": 0.01, "count": 1}.get(self.kind)


@dataclass(frozen=True)
class EntityType:
    name: str
    help: str  # what it is, for the docs and the add-on's tooltips
    fields: tuple[Field, ...] = ()
    label: str = ""  # the add-on's button text

    def field(self, name: str) -> Field | None:
        return next((f for f in self.fields if f.name == name), None)

    def defaults(self) -> dict[str, Any]:
        """Every property with a default, as a new entity of this type gets them."""
        return {f.name: f.default for f in self.fields if f.default is not None}


@dataclass(frozen=True)
class Flag:
    """A geometry or light property (an extras key that is never an entity property)."""

    name: str
    applies_to: str  # "object" (meshes and their children) or "light"
    default: bool | None  # None: depends (see help)
    help: str


FACINGS = ("left", "right")
WEAPONS = ("rifle", "shotgun")
ITEMS = ("ammo", "health", "rifle", "shotgun", "keycard_red", "keycard_blue", "keycard_yellow")
KEYS = ("none", "red", "blue", "yellow")
# the pickup that opens each door key
KEY_ITEMS = {key: f"keycard_{key}" for key in KEYS if key != "none"}

ENTITY_LIST: tuple[EntityType, ...] = (
    EntityType(
        "player_start",
        "where the player appears; exactly one per level",
        (Field("facing", "choice", "right", "which way the player looks at the start", FACINGS),),
        "Player Start",
    ),
    EntityType(
        "guard",
        "walks `patrol` metres each way from its start",
        (
            Field("patrol", "distance", 4.0, "metres walked each way from the start", unit="metres", soft_max=30.0),
            Field("facing", "choice", "left", "which way the guard looks at the start", FACINGS),
            Field("weapon", "choice", "rifle", "what the guard shoots with", WEAPONS),
        ),
        "Guard",
    ),
    EntityType(
        "pickup",
        "an item lying in the level",
        (
            Field("item", "choice", None, "what the player picks up", ITEMS),
            Field("amount", "count", 1, "how many (rounds of ammo, points of health)", maximum=999, soft_max=100),
        ),
        "Pickup",
    ),
    EntityType(
        "door",
        "opens for the keycard of `key`",
        (
            Field("key", "choice", "none", "the keycard that opens it (none: opens for anyone)", KEYS),
            Field("open_height", "distance", 2.5, "how far the panel slides up", unit="metres", soft_max=10.0),
        ),
        "Door",
    ),
    EntityType(
        "elevator",
        "rises `travel` metres from where it is placed",
        (
            Field("travel", "distance", None, "metres it rises from where it is placed", unit="metres", soft_max=30.0),
            Field("speed", "positive", 2.0, "metres per second", soft_max=10.0),
            Field("wait", "distance", 1.5, "seconds it waits at each end", soft_max=10.0),
        ),
        "Elevator",
    ),
    EntityType(
        "exit",
        "reaching it ends the level",
        (Field("next", "text", "", "the level that follows (empty: the game ends)"),),
        "Exit",
    ),
    EntityType("checkpoint", "respawn point", (), "Checkpoint"),
    EntityType(
        "crate",
        "a movable box",
        (Field("mass", "positive", 20.0, "kilograms", soft_max=200.0),),
        "Crate",
    ),
)
ENTITIES: dict[str, EntityType] = {e.name: e for e in ENTITY_LIST}
ENTITY_TYPES: tuple[str, ...] = tuple(ENTITIES)

FLAGS: tuple[Flag, ...] = (
    Flag("collision", "object", True, "no collision (decoration); inherited by children"),
    Flag("visible", "object", True, "collision only, not drawn; inherited"),
    Flag("shadow", "light", None, "on a light: casts shadows (default: directional lights do)"),
)
FLAG_NAMES: tuple[str, ...] = tuple(f.name for f in FLAGS)


# the game's follow camera (game/gameplay/view.py; a test keeps them equal): the add-on's
# Gameplay Camera shows a level the way the game frames it
GAMEPLAY_CAMERA = {"distance": 13.0, "height": 1.2, "aim": 1.9, "fov_y": 42.0, "near": 0.3, "far": 80.0}


# ---------------------------------------------------------------- one object


def entity_from_extras(extras: Any) -> tuple[dict[str, Any] | None, list[str]]:
    """(entity, problems) for one object's extras: entity is None when the object is not
    one (no ``entity`` key) or when it has problems; each problem is one message."""
    if not isinstance(extras, dict) or "entity" not in extras:
        return None, []
    kind = extras["entity"]
    if not isinstance(kind, str):
        return None, [f"extras 'entity' must be a string, got {kind!r}"]
    spec = ENTITIES.get(kind)
    if spec is None:
        return None, [f"unknown entity type {kind!r}; known: {', '.join(ENTITY_TYPES)}"]
    problems: list[str] = []
    properties: dict[str, Any] = {}
    for key, value in extras.items():
        if key == "entity" or key in FLAG_NAMES:
            continue
        spec_field = spec.field(key)
        if spec_field is None:
            allowed = ", ".join(f.name for f in spec.fields) or "none"
            problems.append(f"{kind} has no property {key!r} (allowed: {allowed})")
            continue
        problem = spec_field.check(value)
        if problem:
            problems.append(f"{kind} {key} = {value!r}: expected {problem}")
            continue
        properties[key] = spec_field.normalize(value)
    for spec_field in spec.fields:
        if spec_field.name not in properties and not any(p.startswith(f"{kind} {spec_field.name} ") for p in problems):
            if spec_field.required:
                problems.append(f"{kind} needs {spec_field.name!r}")
            else:
                properties[spec_field.name] = spec_field.default
    if problems:
        return None, problems
    ordered = {f.name: properties[f.name] for f in spec.fields}
    return {"type": kind, "properties": ordered}, []


# ---------------------------------------------------------------- the whole level

LEVEL_RULES = (
    "exactly one `player_start`",
    "every door's `key` (other than `none`) has a pickup of its keycard in the level",
    f"every entity stands on the play plane: |z| <= {PLANE_TOLERANCE:g} m (Blender's Y)",
    "some collision geometry crosses the play plane z = 0",
)


def level_problems(
    entities: list[tuple[str, str, dict[str, Any], tuple[float, float, float]]], crosses_plane: bool
) -> list[tuple[str | None, str]]:
    """The level-wide rules: (object name or None, message) for each broken one.

    ``entities``: (name, type, properties, position in the game's frame) of every valid
    entity; ``crosses_plane``: whether any collision geometry cuts the play plane z = 0.
    """
    problems: list[tuple[str | None, str]] = []
    starts = [name for name, kind, _, _ in entities if kind == "player_start"]
    if not starts:
        problems.append((None, "no player_start: a level needs exactly one (Sweet Water panel: Player Start)"))
    for extra in starts[1:]:
        problems.append((extra, f"a second player_start (the first is {starts[0]}); a level needs exactly one"))
    items = {props.get("item") for _, kind, props, _ in entities if kind == "pickup"}
    for name, kind, props, _ in entities:
        key = props.get("key", "none")
        if kind == "door" and key in KEY_ITEMS and KEY_ITEMS[key] not in items:
            problems.append((name, f"door key {key!r}: no pickup gives {KEY_ITEMS[key]}, so it never opens"))
    for name, _, _, position in entities:
        off = float(position[2])
        if abs(off) > PLANE_TOLERANCE:
            problems.append(
                (name, f"off the play plane by {off:+.3g} m (entities stand at the game's z = 0, Blender's Y = 0)")
            )
    if not crosses_plane:
        problems.append(
            (None, "no collision geometry crosses the play plane z = 0 (Blender's Y = 0): nothing to stand on")
        )
    return problems


def problem_line(name: str | None, message: str) -> str:
    """One problem as the command line prints it after the file's path."""
    return f"node {name}: {message}" if name else message


# ---------------------------------------------------------------- docs


def _default_text(f: Field) -> str:
    if f.required:
        return "required"
    if isinstance(f.default, str):
        return f'"{f.default}"'
    return f"{f.default:g}" if isinstance(f.default, float) else str(f.default)


def markdown_tables() -> dict[str, str]:
    """The tables of docs/levels.md, by marker name (``<!-- schema:NAME -->``)."""
    flags = ["| property | value | effect |", "|---|---|---|"]
    for flag in FLAGS:
        value = "`true`/`false`" if flag.default is None else f"`{str(not flag.default).lower()}`"
        flags.append(f"| `{flag.name}` | {value} | {flag.help} |")
    entities = ["| entity | property | value (default) | meaning |", "|---|---|---|---|"]
    for spec in ENTITY_LIST:
        entities.append(f"| `{spec.name}` | {'' if spec.fields else 'none'} | | {spec.help} |")
        for f in spec.fields:
            value = ", ".join(f"`{c}`" for c in f.choices) if f.kind == "choice" else f.expected()
            entities.append(f"| | `{f.name}` | {value} ({_default_text(f)}) | {f.help} |")
    rules = [f"- {rule}" for rule in LEVEL_RULES]
    return {name: "\n".join(rows) + "\n" for name, rows in (("flags", flags), ("entities", entities), ("rules", rules))}


def update_doc(text: str) -> str:
    """``text`` with every ``<!-- schema:NAME -->`` ... ``<!-- /schema:NAME -->`` block regenerated."""
    for name, table in markdown_tables().items():
        begin, end = f"<!-- schema:{name} -->\n", f"<!-- /schema:{name} -->"
        head, found, rest = text.partition(begin)
        if not found or end not in rest:
            raise ValueError(f"no {begin.strip()} ... {end} block")
        text = head + begin + table + end + rest.split(end, 1)[1]
    return text


def main(argv: list[str] | None = None) -> int:
    """``python -m tools.asset_compiler.level.schema docs/levels.md``: rewrite the tables."""
    import sys
    from pathlib import Path

    args = sys.argv[1:] if argv is None else argv
    for name in args or ["docs/levels.md"]:
        path = Path(name)
        text = path.read_text(encoding="utf-8")
        new = update_doc(text)
        if new != text:
            path.write_text(new, encoding="utf-8")
            print(f"{path}: tables updated")
    return 0


__all__ = [
    "ENTITIES",
    "ENTITY_LIST",
    "ENTITY_TYPES",
    "FACINGS",
    "FLAGS",
    "FLAG_NAMES",
    "GAMEPLAY_CAMERA",
    "ITEMS",
    "KEYS",
    "KEY_ITEMS",
    "LEVEL_RULES",
    "PLANE_TOLERANCE",
    "WEAPONS",
    "EntityType",
    "Field",
    "Flag",
    "entity_from_extras",
    "level_problems",
    "markdown_tables",
    "problem_line",
    "update_doc",
]

if __name__ == "__main__":
    raise SystemExit(main())
