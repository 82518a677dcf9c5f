"""``<model>.anim.toml``: per-animation priority, loop, prioritized joints and fade.

Format (docs/anim-toml.md)::

    [model]
    scale = 0.0254            # source units to metres; default 0.0254 (inches)
    hidden = ["weapon"]       # meshes baked with visible = false; default none

    [animations.fire]         # the .md5anim file's stem
    priority = 3              # 0..4; default 0
    loop = false              # default true
    prioritized = ["spine", "r_arm/**"]   # "name/**": that joint and all below it
    fade = 0.15               # cross-fade seconds; default 0

Every mistake is a SourceError with the line it is on.

The file is named after the model's ``.md5mesh`` (``soldier.md5mesh`` ->
``soldier.anim.toml``), so a copied or renamed folder keeps working; a file named
after the folder is read too (:func:`anim_toml_path`).
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tools.asset_compiler.errors import SourceError

DEFAULT_SCALE = 0.0254
ANIM_KEYS = {"priority", "loop", "prioritized", "fade"}
MODEL_KEYS = {"scale", "hidden"}


@dataclass
class AnimSettings:
    priority: int = 0
    loop: bool = True
    prioritized: list[str] | None = None  # None: the joints the anim's flags animate
    fade: float = 0.0
    line: int | None = None  # where the [animations.X] table starts


@dataclass
class ModelSettings:
    path: str | None = None
    scale: float = DEFAULT_SCALE
    hidden: list[str] = field(default_factory=list)
    animations: dict[str, AnimSettings] = field(default_factory=dict)
    text: str = ""

    def line_of(self, table: str, key: str | None = None) -> int | None:
        return find_line(self.text, table, key)


def anim_toml_path(folder: str | Path, mesh: str | Path) -> Path:
    """The model folder's anim.toml (it may not exist yet: then where a new one goes).

    It is named after the .md5mesh, or after the folder; the pack is named after the
    folder either way. Any other ``*.anim.toml`` is a SourceError that says exactly
    what to rename, since a wrongly named file would otherwise be silently ignored.
    """
    folder, mesh = Path(folder), Path(mesh)
    by_mesh = folder / f"{mesh.stem}.anim.toml"
    by_folder = folder / f"{folder.name}.anim.toml"
    found = sorted(folder.glob("*.anim.toml"))
    named = [p for p in found if p.name in (by_mesh.name, by_folder.name)]
    others = [p for p in found if p not in named]
    if len(named) > 1:
        raise SourceError(
            named[0], None, f"two anim.toml files for {mesh.name}: keep one of {named[0].name} and {named[1].name}"
        )
    if others and named:
        raise SourceError(
            others[0], None, f"not read: this model's settings are in {named[0].name}; remove {others[0].name}"
        )
    if others:
        target = by_mesh.name
        extra = f" (and remove {', '.join(p.name for p in others[1:])})" if len(others) > 1 else ""
        raise SourceError(others[0], None, f"not read: rename {others[0].name} to {target}, after {mesh.name}{extra}")
    return named[0] if named else by_mesh


def find_line(text: str, table: str, key: str | None = None) -> int | None:
    """Line of ``[table]`` (or of ``key = ...`` inside it) in TOML text, 1-based.

    Tables may be written ``[animations.fire]`` or ``[animations."fire"]``; a key may
    also be dotted from the parent (``fire.priority = 3`` under ``[animations]``).
    """
    parts = table.split(".")
    header = re.compile(
        r"^\s*\[\s*"
        + r"\s*\.\s*".join("(?:\"{0}\"|'{0}'|{0})".format(re.escape(p)) for p in parts)
        + r"\s*\]\s*(#.*)?$"
    )
    lines = text.splitlines()
    start = None
    for number, line in enumerate(lines, 1):
        if header.match(line):
            start = number
            break
    if start is None:
        return None
    if key is None:
        return start
    key_re = re.compile(r"^\s*(?:\"{0}\"|{0})\s*=".format(re.escape(key)))
    for number in range(start + 1, len(lines) + 1):
        line = lines[number - 1]
        if re.match(r"^\s*\[", line):
            break
        if key_re.match(line):
            return number
    return start


def parse_anim_toml(path: str | Path) -> ModelSettings:
    """Read and check an anim.toml (structure only; joint and animation names are
    checked against the model by the bake, which knows them)."""
    path = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SourceError(path, None, f"cannot read: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        match = re.search(r"\(at line (\d+), column \d+\)", message)
        line = int(match.group(1)) if match else None
        message = re.sub(r"\s*\(at line \d+, column \d+\)", "", message)
        raise SourceError(path, line, f"TOML syntax: {message}") from None
    settings = ModelSettings(path=path, text=text)
    for top in data:
        if top not in ("model", "animations"):
            raise SourceError(
                path,
                find_line(text, top) or _key_line(text, top),
                f"unknown table '{top}' (expected [model] or [animations.NAME])",
            )
    model = data.get("model", {})
    _check_table(path, text, "model", model)
    for key, value in model.items():
        line = find_line(text, "model", key)
        if key not in MODEL_KEYS:
            raise SourceError(path, line, f"unknown key 'model.{key}' (known: {', '.join(sorted(MODEL_KEYS))})")
        if key == "scale":
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise SourceError(path, line, f"model.scale must be a positive number, not {value!r}")
            settings.scale = float(value)
        elif key == "hidden":
            settings.hidden = _string_list(path, line, "model.hidden", value)
    animations = data.get("animations", {})
    _check_table(path, text, "animations", animations)
    for name, table in animations.items():
        where = f"animations.{name}"
        _check_table(path, text, where, table)
        anim = AnimSettings(line=find_line(text, where))
        for key, value in table.items():
            line = find_line(text, where, key)
            if key not in ANIM_KEYS:
                raise SourceError(path, line, f"unknown key '{where}.{key}' (known: {', '.join(sorted(ANIM_KEYS))})")
            if key == "priority":
                if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 4:
                    raise SourceError(path, line, f"{where}.priority must be an integer 0..4, not {value!r}")
                anim.priority = value
            elif key == "loop":
                if not isinstance(value, bool):
                    raise SourceError(path, line, f"{where}.loop must be true or false, not {value!r}")
                anim.loop = value
            elif key == "fade":
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 10:
                    raise SourceError(path, line, f"{where}.fade must be seconds in 0..10, not {value!r}")
                anim.fade = float(value)
            elif key == "prioritized":
                anim.prioritized = _string_list(path, line, f"{where}.prioritized", value)
        settings.animations[name] = anim
    return settings


def _key_line(text: str, key: str) -> int | None:
    for number, line in enumerate(text.splitlines(), 1):
        if re.match(r"^\s*" + re.escape(key) + r"\s*[=.]", line):
            return number
    return None


def _check_table(path: str, text: str, where: str, value: Any) -> None:
    if not isinstance(value, dict):
        raise SourceError(path, _key_line(text, where.split(".")[-1]), f"'{where}' must be a table")


def _string_list(path: str, line: int | None, where: str, value: Any) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise SourceError(path, line, f"{where} must be a list of strings")
    return list(value)


def resolve_joints(
    patterns: list[str], names: list[str], parents: list[int] | Any, path: str, line: int | None
) -> list[int]:
    """Joint indices named by patterns: ``name`` or ``name/**`` (name and all below)."""
    selected = [False] * len(names)
    for pattern in patterns:
        subtree = pattern.endswith("/**")
        name = pattern[:-3] if subtree else pattern
        if name not in names:
            raise SourceError(path, line, f"unknown joint '{name}' in prioritized")
        root = names.index(name)
        selected[root] = True
        if subtree:
            below = [False] * len(names)
            below[root] = True
            for j in range(root + 1, len(names)):
                p = int(parents[j])
                if p >= 0 and below[p]:
                    below[j] = True
                    selected[j] = True
    return [j for j, s in enumerate(selected) if s]
