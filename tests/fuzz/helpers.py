"""The fuzz suite's shared parts: example counts, the 10 s guard, hostile values and mutations.

Example counts: each test says how many examples it runs in ``make test`` (a minute for
the whole suite); ``make fuzz`` sets SWEETWATER_FUZZ=long, which loads the "fuzz"
hypothesis profile (tests/conftest.py) and lets it decide instead. Both are derandomized,
so a run is reproducible from its command line.
"""

from __future__ import annotations

import copy
import math
import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from game.errors import SweetwaterError

LONG = bool(os.environ.get("SWEETWATER_FUZZ"))
TIME_LIMIT = 10.0  # seconds: no single case may run longer
# what a fuzz case may end in besides success: the project's own one-line errors
EXPECTED = (SweetwaterError,)


def examples(quick: int) -> settings:
    """``quick`` examples in ``make test``; the loaded profile's count under ``make fuzz``."""
    return settings(
        max_examples=settings.default.max_examples if LONG else quick,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
        deadline=None,
    )


class TookTooLong(BaseException):  # noqa: N818 - a BaseException so no `except Exception` in the code swallows it
    """A case ran past TIME_LIMIT."""


WALL_LIMIT = 120.0  # seconds of wall time: a case blocked (not computing) is stopped too


@contextmanager
def within(seconds: float = TIME_LIMIT) -> Iterator[None]:
    """Fail the case (TookTooLong) if the block uses more than ``seconds`` of CPU time.

    CPU time, not wall time: the verdict must not depend on how loaded the machine is
    (a case that failed once must fail again when hypothesis replays it). A case that
    blocks without computing (a FIFO read) is caught by the wall-clock backstop.
    """

    def expire(signum: int, frame: Any) -> None:
        what = "CPU" if signum == signal.SIGPROF else "wall-clock"
        raise TookTooLong(f"ran over {seconds if signum == signal.SIGPROF else WALL_LIMIT:g} s of {what} time")

    previous = {sig: signal.signal(sig, expire) for sig in (signal.SIGPROF, signal.SIGALRM)}
    signal.setitimer(signal.ITIMER_PROF, seconds)
    signal.setitimer(signal.ITIMER_REAL, WALL_LIMIT)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.setitimer(signal.ITIMER_REAL, 0)
        for sig, handler in previous.items():
            signal.signal(sig, handler)


# ---------------------------------------------------------------- hostile values

SPECIAL_NUMBERS = [0, -1, 1, 2, 3, 255, 256, 65535, 65536, 2**31 - 1, 2**31, -(2**31), 2**32, 2**53, 2**63 - 1]
SPECIAL_NUMBERS += [-(2**63), 10**17, 0.5, -0.5, 1e-300, 1e300, -1e300, 1e38, 3.5e38]
SPECIAL_STRINGS = ["", "x", "../../etc/passwd", "/etc/passwd", "textures/../../x.swpak", "C:\\x", "a\x00b"]
SPECIAL_STRINGS += ["model", "level", "texture", "particle", "sound", "bc1", "rgba8", "color", "normal", "door"]
SPECIAL_STRINGS += ["player_start", "pickup", "textures/missing.swpak", "x" * 5000, "\u202e\ufeff", "nan"]


def _deep(depth: int) -> Any:
    value: Any = 0
    for _ in range(depth):
        value = [value]
    return value


json_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.sampled_from(SPECIAL_NUMBERS),
    st.integers(min_value=-(2**64), max_value=2**64),
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from(SPECIAL_STRINGS),
    st.text(max_size=12),
)
json_values = st.one_of(
    json_scalars,
    st.lists(json_scalars, max_size=5),
    st.dictionaries(st.text(max_size=8), json_scalars, max_size=4),
    st.sampled_from([_deep(10), _deep(60), [[]] * 3, {"": {}}]),
)


def _fresh(data: st.DataObject, label: str) -> Any:
    """A hostile value of its own (sampled lists and dicts are shared objects: never edit those)."""
    return copy.deepcopy(data.draw(json_values, label=label))


def nodes(tree: Any, limit: int = 4000) -> list[tuple[Any, ...]]:
    """Paths (keys and indices) to the nodes of a JSON tree, breadth first, at most ``limit``."""
    out: list[tuple[Any, ...]] = [()]
    queue: list[tuple[tuple[Any, ...], Any]] = [((), tree)]
    while queue and len(out) < limit:
        path, value = queue.pop(0)
        children = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
        for key, child in children:
            out.append(path + (key,))
            queue.append((path + (key,), child))
            if len(out) >= limit:
                break
    return out


def _parent(tree: Any, path: tuple[Any, ...]) -> Any:
    for key in path[:-1]:
        tree = tree[key]
    return tree


def mutate_tree(data: st.DataObject, tree: Any, count: int = 3) -> Any:
    """``tree`` (a JSON value, changed in place and returned) with up to ``count`` edits:
    a value replaced by a hostile one, a key or item removed, an item added, a number
    nudged just past a boundary."""
    for _ in range(data.draw(st.integers(1, count), label="edits")):
        paths = nodes(tree)
        path = data.draw(st.sampled_from(paths), label="at")
        op = data.draw(st.sampled_from(["replace", "replace", "nudge", "delete", "add"]), label="op")
        if not path:
            if op == "replace":
                tree = _fresh(data, "root")
            continue
        parent = _parent(tree, path)
        key = path[-1]
        if op == "replace":
            parent[key] = _fresh(data, "value")
        elif op == "nudge":
            value = parent[key]
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                step = data.draw(st.sampled_from([-1, 1, -(2**16), 2**16, 2**31, -(2**31)]), label="step")
                nudged = value + step if isinstance(value, int) else value * data.draw(st.sampled_from([-1, 0, 2, 1e6]))
                if isinstance(nudged, float) and not math.isfinite(nudged):
                    nudged = 1e300
                parent[key] = nudged
        elif op == "delete":
            del parent[key]
        elif op == "add":
            target = parent[key]
            if isinstance(target, list):
                target.append(_fresh(data, "item"))
            elif isinstance(target, dict):
                target[data.draw(st.sampled_from(["extra", "", "name", "type", "kind"]), label="key")] = _fresh(
                    data, "item"
                )
    return tree


# ---------------------------------------------------------------- text

HOSTILE_TOKENS = ["nan", "inf", "-inf", "1e999", "-1e999", "99999999999999999999", "-2", "0x10", "1.5", '"', "{"]
HOSTILE_TOKENS += ["}", "(", ")", "//", "\x00", "\xff", "é", "-0", "1e-999", "garbage", "[" * 200, "9" * 5000]


def mutate_text(data: st.DataObject, text: str, count: int = 3) -> str:
    """``text`` with up to ``count`` line or token edits: a token replaced by a hostile one,
    a line removed, duplicated or swapped, the file cut short, raw bytes inserted."""
    lines = text.split("\n")
    for _ in range(data.draw(st.integers(1, count), label="edits")):
        if not lines:
            lines = [""]
        op = data.draw(st.sampled_from(["token", "token", "token", "delete", "dup", "swap", "cut", "insert"]))
        i = data.draw(st.integers(0, len(lines) - 1), label="line")
        if op == "token":
            words = lines[i].split(" ")
            j = data.draw(st.integers(0, len(words) - 1), label="word")
            words[j] = data.draw(st.one_of(st.sampled_from(HOSTILE_TOKENS), st.text(max_size=6)), label="token")
            lines[i] = " ".join(words)
        elif op == "delete":
            del lines[i]
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "swap":
            k = data.draw(st.integers(0, len(lines) - 1), label="other")
            lines[i], lines[k] = lines[k], lines[i]
        elif op == "cut":
            lines = lines[:i] + [lines[i][: len(lines[i]) // 2]]
        elif op == "insert":
            lines.insert(i, data.draw(st.one_of(st.sampled_from(HOSTILE_TOKENS), st.text(max_size=30))))
    return "\n".join(lines)


def snapshot(root: Path) -> dict[str, tuple[int, int]]:
    """(size, mtime_ns) of every file under ``root``: compare two to see what was written."""
    out = {}
    for path in root.rglob("*"):
        if path.is_file() or path.is_symlink():
            st_ = path.lstat()
            out[str(path.relative_to(root))] = (st_.st_size, st_.st_mtime_ns)
    return out
