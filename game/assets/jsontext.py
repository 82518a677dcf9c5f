"""JSON read as untrusted input: one place that turns every way it can fail into one line.

``json.loads`` alone raises ``RecursionError`` on deep nesting, ``ValueError`` on
5000-digit integers and accepts ``NaN``/``Infinity``; sources, packs' metadata and state
files are read through :func:`parse_json` instead, which refuses all of those with a
:class:`JsonProblem` carrying the line, so each caller can name its file.
"""

from __future__ import annotations

import json
import re
from typing import Any

MAX_DEPTH = 64  # arrays and objects nested deeper than this are refused
MAX_INT_DIGITS = 18  # fits an int64: anything longer is not a count, an index or a size


class JsonProblem(ValueError):
    """Why a JSON text was refused; ``line`` is 1-based, or None when unknown."""

    def __init__(self, message: str, line: int | None = None) -> None:
        self.message = message
        self.line = line
        super().__init__(f"line {line}: {message}" if line is not None else message)


def _refuse_constant(name: str) -> Any:
    raise JsonProblem(f"{name} is not a number JSON allows")


def _parse_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise JsonProblem(f"integer with {len(text.lstrip('-'))} digits is out of range")
    return int(text)


_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')


def _depth_line(text: str, limit: int) -> int | None:
    """The line where nesting first passes ``limit``, or None; strings don't count.

    A vectorized scan (strings blanked, then a running sum of brackets), so checking a
    multi-megabyte file costs milliseconds. JSON strings hold no raw newline, so
    blanking them keeps every line number.
    """
    import numpy as np

    blanked = _STRING.sub('""', text).encode("utf-8", "replace")
    b = np.frombuffer(blanked, dtype=np.uint8)
    step = ((b == ord("[")) | (b == ord("{"))).astype(np.int32) - ((b == ord("]")) | (b == ord("}")))
    depth = np.cumsum(step)
    deep = np.flatnonzero(depth > limit)
    if not deep.size:
        return None
    return blanked.count(b"\n", 0, int(deep[0])) + 1


def parse_json(text: str) -> Any:
    """The value of ``text``; :class:`JsonProblem` for bad JSON, deep nesting, huge or non-finite numbers."""
    try:
        value = json.loads(text, parse_constant=_refuse_constant, parse_int=_parse_int)
    except json.JSONDecodeError as exc:
        raise JsonProblem(exc.msg, exc.lineno) from None
    except RecursionError:  # the decoder's own guard, far below the C stack's limit
        raise JsonProblem("nested too deeply", _depth_line(text, MAX_DEPTH)) from None
    except JsonProblem:
        raise
    except ValueError as exc:
        raise JsonProblem(str(exc)) from None
    _check_depth(value, text)
    return value


def _check_depth(value: Any, text: str) -> None:
    """Refuse nesting past MAX_DEPTH, so code walking the value never recurses without bound."""
    level: list[Any] = [value]
    for _ in range(MAX_DEPTH):
        level = [
            child
            for item in level
            if isinstance(item, (list, dict))
            for child in (item.values() if isinstance(item, dict) else item)
            if isinstance(child, (list, dict))
        ]
        if not level:
            return
    raise JsonProblem(f"nested more than {MAX_DEPTH} levels deep", _depth_line(text, MAX_DEPTH))
