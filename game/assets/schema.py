"""Checked reading of a pack's metadata and sections: the one place each kind's reader asks
"is this what the runtime relies on?".

A pack's metadata is JSON anyone can write. Every value a runtime follows (an index, a
count, a name, a colour) is read through :class:`Fields`, which checks its type and
range and raises ``PackError("<pack>: <field>: <what is wrong>")`` otherwise, so that a
pack that validates cannot make the game raise ``KeyError``, ``TypeError`` or an
overflow later. Sections are checked the same way: dtype, shape and, where asked,
finite values. Numpy and the standard library only (the format layer).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np

from game.assets.limits import MAX_COUNT
from game.assets.limits import MAX_META_NAME as MAX_NAME  # the one table of limits (docs/limits.md)
from game.errors import PackError

if TYPE_CHECKING:
    from game.assets.pack import Pack

_MISSING = object()


class Fields:
    """Type and range checks that name the pack and the field: ``meshes[2].vertices``."""

    def __init__(self, path: object) -> None:
        self.path = path

    def fail(self, where: str, message: str) -> PackError:
        return PackError(f"{self.path}: {where}: {message}")

    def get(self, obj: dict[str, Any], key: str, where: str, default: Any = _MISSING) -> Any:
        """``obj[key]``; missing is an error unless a ``default`` is given."""
        if key in obj:
            return obj[key]
        if default is _MISSING:
            raise self.fail(_join(where, key), "missing")
        return default

    def obj(self, value: Any, where: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"must be an object, not {_show(value)}")
        return value

    def items(self, value: Any, where: str, max_len: int = MAX_COUNT) -> list[Any]:
        """A JSON list of at most ``max_len`` entries."""
        if not isinstance(value, list):
            raise self.fail(where, f"must be a list, not {_show(value)}")
        if len(value) > max_len:
            raise self.fail(where, f"has {len(value)} entries, at most {max_len}")
        return value

    def integer(self, value: Any, where: str, lo: int | None = None, hi: int | None = None) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.fail(where, f"must be an integer, not {_show(value)}")
        lo = -MAX_COUNT if lo is None else lo
        hi = MAX_COUNT if hi is None else hi
        if not lo <= value <= hi:
            raise self.fail(where, f"{value} is out of range {lo}..{hi}")
        return value

    def number(
        self, value: Any, where: str, lo: float | None = None, hi: float | None = None, above: float | None = None
    ) -> float:
        """A finite number (int or float, not bool) within the bounds given."""
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise self.fail(where, f"must be a number, not {_show(value)}")
        try:
            number = float(value)
        except OverflowError:
            raise self.fail(where, "is too large") from None
        if not math.isfinite(number):
            raise self.fail(where, f"must be finite, not {number}")
        if lo is not None and number < lo:
            raise self.fail(where, f"{number:g} is below {lo:g}")
        if hi is not None and number > hi:
            raise self.fail(where, f"{number:g} is above {hi:g}")
        if above is not None and not number > above:
            raise self.fail(where, f"must be above {above:g}, not {number:g}")
        return number

    def boolean(self, value: Any, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"must be true or false, not {_show(value)}")
        return value

    def string(self, value: Any, where: str, max_len: int = MAX_NAME) -> str:
        if not isinstance(value, str):
            raise self.fail(where, f"must be a string, not {_show(value)}")
        if len(value) > max_len:
            raise self.fail(where, f"is {len(value)} characters long, at most {max_len}")
        return value

    def choice(self, value: Any, where: str, options: Sequence[str]) -> str:
        if not isinstance(value, str) or value not in options:
            raise self.fail(where, f"must be one of {', '.join(options)}, not {_show(value)}")
        return value

    @overload
    def vector(self, value: Any, where: str, n: Literal[2]) -> tuple[float, float]: ...
    @overload
    def vector(self, value: Any, where: str, n: Literal[3]) -> tuple[float, float, float]: ...
    @overload
    def vector(self, value: Any, where: str, n: Literal[4]) -> tuple[float, float, float, float]: ...
    @overload
    def vector(self, value: Any, where: str, n: int) -> tuple[float, ...]: ...
    def vector(self, value: Any, where: str, n: int) -> tuple[float, ...]:
        """``n`` finite numbers."""
        if not isinstance(value, list) or len(value) != n:
            raise self.fail(where, f"must be a list of {n} numbers, not {_show(value)}")
        return tuple(self.number(v, f"{where}[{i}]") for i, v in enumerate(value))

    def optional(self, value: Any, check: Any, *args: Any, **kwargs: Any) -> Any:
        """None, or ``check(value, *args)``."""
        return None if value is None else check(value, *args, **kwargs)

    def section(
        self, pack: Pack, name: str, dtype: Any, shape: Sequence[int | None], finite: bool = False
    ) -> np.ndarray:
        """The section ``name``: its dtype exactly ``dtype``, its shape ``shape`` (None: any
        length on that axis), and with ``finite`` no NaN or infinity anywhere."""
        if name not in pack.sections:
            raise PackError(f"{self.path}: section {name!r} is missing")
        array = pack[name]
        want = np.dtype(dtype)
        if array.dtype != want:
            raise PackError(f"{self.path}: section {name!r} is {array.dtype}, must be {want}")
        if len(array.shape) != len(shape) or any(
            w is not None and w != s for w, s in zip(shape, array.shape, strict=True)
        ):
            pattern = "(" + ", ".join("n" if w is None else str(w) for w in shape) + ")"
            raise PackError(f"{self.path}: section {name!r} has shape {tuple(array.shape)}, must be {pattern}")
        if finite and array.size and not np.isfinite(array).all():
            raise PackError(f"{self.path}: section {name!r} holds NaN or infinite values")
        return array


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _show(value: Any) -> str:
    """A short rendering of a bad value for an error line."""
    if isinstance(value, (dict, list)):
        return f"a JSON {'object' if isinstance(value, dict) else 'list'}"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
