"""TOML read as untrusted input: every way ``tomllib`` can fail, turned into one line.

``tomllib.loads`` raises ``RecursionError`` on deeply nested arrays or inline tables and
``ValueError`` (not ``TOMLDecodeError``) on an integer of more than 4300 digits, and it
accepts ``inf``, ``nan`` and ``1e400``. Sources (``anim.toml``, ``textures.toml``) are
read through :func:`parse_toml`, which refuses all of those with a :class:`TomlProblem`
carrying the line where it knows it.
"""

from __future__ import annotations

import math
import re
from typing import Any

from game.assets.limits import MAX_TOML_DEPTH as MAX_DEPTH  # the one table of limits (docs/limits.md)
from game.assets.limits import MAX_TOML_INT as MAX_INT


class TomlProblem(ValueError):
    """Why a TOML text was refused; ``line`` is 1-based, or None when unknown."""

    def __init__(self, message: str, line: int | None = None) -> None:
        self.message = message
        self.line = line
        super().__init__(f"line {line}: {message}" if line is not None else message)


_AT = re.compile(r"\s*\(at line (\d+), column \d+\)")
_AT_END = re.compile(r"\s*\(at end of document\)")


def parse_toml(text: str) -> dict[str, Any]:
    """The table of ``text``; TomlProblem for bad TOML, deep nesting, huge or non-finite numbers."""
    import tomllib  # here, not at the top: a no-op build imports this module and parses no TOML

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        match = _AT.search(message)
        line = int(match.group(1)) if match else None
        raise TomlProblem(_AT_END.sub("", _AT.sub("", message)), line) from None
    except RecursionError:
        raise TomlProblem("nested too deeply") from None
    except ValueError as exc:  # int() refusing thousands of digits
        raise TomlProblem(f"a number is out of range ({exc})") from None
    _check_values(data, text)
    return data


def _check_values(data: dict[str, Any], text: str) -> None:
    """Depth, integer range and finite floats, walked without recursion."""
    level: list[Any] = [data]
    for _ in range(MAX_DEPTH + 1):
        nested = []
        for item in level:
            for value in item.values() if isinstance(item, dict) else item:
                if isinstance(value, (dict, list)):
                    nested.append(value)
                elif isinstance(value, bool):
                    continue
                elif isinstance(value, int) and not -MAX_INT - 1 <= value <= MAX_INT:
                    raise TomlProblem(f"integer {str(value)[:20]}... is out of range", _line_of_number(text, value))
                elif isinstance(value, float) and not math.isfinite(value):
                    raise TomlProblem(f"{value} is not a number a source may hold", _line_of_float(text))
        if not nested:
            return
        level = nested
    raise TomlProblem(f"nested more than {MAX_DEPTH} levels deep")


def _line_of_float(text: str) -> int | None:
    """The first line holding inf, nan or an exponent too large for a float."""
    for number, line in enumerate(text.splitlines(), 1):
        value = line.split("#", 1)[0]
        if re.search(r"(?<![\w.])[+-]?(inf|nan)\b", value):
            return number
        for literal in re.findall(r"[-+]?\d[\d_]*(?:\.\d[\d_]*)?[eE][-+]?\d+", value):
            if not math.isfinite(float(literal.replace("_", ""))):
                return number
    return None


def _line_of_number(text: str, value: int) -> int | None:
    head = str(abs(value))[:12]
    for number, line in enumerate(text.splitlines(), 1):
        if head in line.replace("_", ""):
            return number
    return None
