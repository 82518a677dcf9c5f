"""Remembered dependency scans: what a source names, kept by the source's stat between builds.

Discovery must know a level's buffers and images and an effect's sprites, which means
parsing the glTF or the effect (numpy, Pillow, the particle runtime). Like Ninja's deps
log, the build keeps each scan's result in its state file under the scanned file's
(size, mtime, inode, ctime), so a no-op build neither re-reads those sources nor imports
what parses them. The result is a hint for discovery only: every input it names is still
hashed by content, and a changed source is scanned again.

A discoverer calls :func:`remembered`; outside a build (tests, tools) it just computes.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from tools.asset_compiler.state import stat_key

Scan = Any  # a JSON value: lists, strings, numbers


class ScanMemo:
    """Scan results by (kind of scan, file), valid while the file's stat is unchanged."""

    def __init__(self, known: dict[str, list] | None = None, trusted_before_ns: int = 0) -> None:
        self.known = known or {}
        self.trusted_before_ns = trusted_before_ns
        self.seen: dict[str, list] = {}

    def get(self, tag: str, path: Path, compute: Callable[[], Scan]) -> Scan:
        key = f"{tag}:{os.path.abspath(path)}"
        try:
            st = os.stat(path)
        except OSError:
            return compute()  # the scan reports the missing file its own way
        now = stat_key(st)
        entry = self.known.get(key)
        if entry and entry[0] == now and max(st.st_mtime_ns, st.st_ctime_ns) < self.trusted_before_ns:
            self.seen[key] = entry
            return entry[1]
        value = compute()
        try:  # only what the state file can hold and read back (no NaN, no datetime)
            json.dumps(value, allow_nan=False)
        except (TypeError, ValueError):
            return value
        self.seen[key] = [now, value]
        return value


_active: ScanMemo | None = None


def remembered(tag: str, path: Path, compute: Callable[[], Scan]) -> Scan:
    """``compute()`` (a JSON value depending only on the contents of ``path``), or its remembered result."""
    if _active is None:
        return compute()
    return _active.get(tag, path, compute)


@contextlib.contextmanager
def remembering(memo: ScanMemo) -> Iterator[ScanMemo]:
    """Make ``memo`` the one that :func:`remembered` uses, for one discovery."""
    global _active
    previous, _active = _active, memo
    try:
        yield memo
    finally:
        _active = previous


def relative_names(paths: list[Path], folder: Path) -> list[str]:
    """Paths as names relative to ``folder`` (the scanned file's), so a remembered scan
    still holds when the build runs from another working folder."""
    return [os.path.relpath(p, folder) for p in paths]


def from_names(names: list[str], folder: Path) -> list[Path]:
    """The paths of :func:`relative_names` back under ``folder``."""
    return [folder / name for name in names]
