"""JSON read as untrusted input: one place that turns every way it can fail into one line.

``json.loads`` alone raises ``RecursionError`` on deep nesting, ``ValueError`` on
5000-digit integers and accepts ``NaN``/``Infinity`` and ``1e400`` (read as infinity);
sources, packs' metadata and state files are read through :func:`parse_json` instead,
which refuses all of those with a :class:`JsonProblem` carrying the line, so each caller
can name its file.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

from game.assets.limits import MAX_INT_DIGITS  # fits an int64: anything longer is not a count, an index or a size
from game.assets.limits import MAX_JSON_DEPTH as MAX_DEPTH  # arrays and objects nested deeper are refused


class JsonProblem(ValueError):
    """Why a JSON text was refused; ``line`` is 1-based, or None when unknown."""

    def __init__(self, message: str, line: int | None = None) -> None:
        self.message = message
        self.line = line
        super().__init__(f"line {line}: {message}" if line is not None else message)


class _BadNumber(JsonProblem):
    """A number literal out of range; ``literal`` lets parse_json find its line."""

    def __init__(self, message: str, literal: str) -> None:
        super().__init__(message)
        self.literal = literal


def _refuse_constant(name: str) -> Any:
    raise _BadNumber(f"{name} is not a number JSON allows", name)


def _parse_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _BadNumber(f"integer with {len(text.lstrip('-'))} digits is out of range", text)
    return int(text)


def _parse_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):  # 1e400 reads as infinity
        raise _BadNumber(f"number {text[:40]} is out of range", text)
    return value


def _line_of(text: str, literal: str) -> int | None:
    """The line of the first ``literal`` outside a string (strings blanked keep their lines)."""
    blanked = _STRING.sub('""', text)
    match = re.search(r"(?<![\w.+-])" + re.escape(literal) + r"(?![\w.])", blanked)
    return blanked.count("\n", 0, match.start()) + 1 if match else None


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
        value = json.loads(text, parse_constant=_refuse_constant, parse_int=_parse_int, parse_float=_parse_float)
    except json.JSONDecodeError as exc:
        raise JsonProblem(exc.msg, exc.lineno) from None
    except RecursionError:  # the decoder's own guard, far below the C stack's limit
        raise JsonProblem("nested too deeply", _depth_line(text, MAX_DEPTH)) from None
    except _BadNumber as exc:
        raise JsonProblem(exc.message, _line_of(text, exc.literal)) from None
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
