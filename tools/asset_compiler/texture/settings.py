"""Per-texture settings: assets_src/textures/textures.toml, else rules from the file name.

    [defaults]                 # applies to every texture (optional)
    max_size = 1024
    [grating]                  # a texture by its name (path under textures/, no suffix)
    compression = "bc3"        # auto | rgba8 | bc1 | bc3 | bc5
    [rivets_h]
    kind = "height"            # color | normal | height
    strength = 4.0             # height -> normal slope scale

Names ending ``_n`` are normal maps and ``_h`` height maps unless the file says otherwise.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from game.assets.limits import (
    MAX_TEXTURE_SETTINGS_BYTES as MAX_SETTINGS_BYTES,  # the one table of limits (docs/limits.md)
)
from game.assets.tomltext import TomlProblem, parse_toml
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.sources import read_source_bytes

KINDS = ("color", "normal", "height", "linear")
COMPRESSIONS = ("auto", "rgba8", "bc1", "bc3", "bc5")
DEFAULTS: dict[str, Any] = {"compression": "auto", "max_size": 2048, "strength": 2.0}
KEYS = {"kind", "compression", "max_size", "srgb", "strength"}
SETTINGS_FILE = "textures.toml"


def kind_from_name(stem: str) -> str:
    """The naming convention: ``*_n`` normal map, ``*_h`` height map, else colour."""
    lower = stem.lower()
    if lower.endswith(("_n", "_nrm", "_normal")):
        return "normal"
    if lower.endswith(("_h", "_height")):
        return "height"
    return "color"


def read_settings_file(path: Path) -> dict[str, dict[str, Any]]:
    """The parsed textures.toml (empty when absent); any mistake is a SourceError."""
    if not path.is_file():
        return {}
    try:
        data = parse_toml(read_source_bytes(path, MAX_SETTINGS_BYTES, "textures.toml").decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SourceError(path, None, f"not valid TOML: {exc}") from None
    except TomlProblem as exc:
        raise SourceError(path, exc.line, f"not valid TOML: {exc.message}") from None
    for name, table in data.items():
        if not isinstance(table, dict):
            raise SourceError(path, None, f"{name}: expected a [table] of settings")
        validate(table, path, name)
    return data


def validate(table: dict[str, Any], path: Path, name: str) -> None:
    unknown = set(table) - KEYS
    if unknown:
        raise SourceError(
            path, None, f"[{name}] unknown setting {sorted(unknown)[0]!r}; known: {', '.join(sorted(KEYS))}"
        )
    if "kind" in table and table["kind"] not in KINDS:
        raise SourceError(path, None, f"[{name}] kind {table['kind']!r}: use one of {', '.join(KINDS)}")
    if "compression" in table and table["compression"] not in COMPRESSIONS:
        raise SourceError(
            path, None, f"[{name}] compression {table['compression']!r}: use one of {', '.join(COMPRESSIONS)}"
        )
    size = table.get("max_size", 1)
    if not isinstance(size, int) or isinstance(size, bool) or not 1 <= size <= 16384:
        raise SourceError(path, None, f"[{name}] max_size must be an integer 1..16384")
    strength = table.get("strength", 1.0)
    if not isinstance(strength, (int, float)) or isinstance(strength, bool) or not 0 < strength <= 1000:
        raise SourceError(path, None, f"[{name}] strength must be a positive number (at most 1000)")
    if "srgb" in table and not isinstance(table["srgb"], bool):
        raise SourceError(path, None, f"[{name}] srgb must be true or false")


def settings_for(name: str, file_settings: dict[str, dict[str, Any]], kind: str | None = None) -> dict[str, Any]:
    """Resolved settings for one texture: defaults < [defaults] < the name rule < [name]."""
    resolved = dict(DEFAULTS)
    resolved.update(file_settings.get("defaults", {}))
    resolved["kind"] = kind or kind_from_name(name.rsplit("/", 1)[-1])
    resolved.update(file_settings.get(name, {}))
    resolved.setdefault("srgb", resolved["kind"] == "color")
    if resolved["kind"] != "color":
        resolved["srgb"] = False
    return resolved
