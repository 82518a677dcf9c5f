"""The light half of game.assets: the pack file suffix, atomic writes and the pack error.

Kept free of numpy so that light tools (and the compiler's discovery) start fast.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path
from typing import BinaryIO

from game.errors import PackError

__all__ = ["PACK_SUFFIX", "PackError", "atomic_write_bytes", "fsync_path", "temporary_target"]

PACK_SUFFIX = ".swpak"  # every pack, of every kind: ``<asset root>/<kind folder>/<name>.swpak``

# atomic_write_bytes' temporaries: ".<target name>.<8 random characters of mkstemp>.tmp", beside the target
_TEMPORARY = re.compile(r"\.(?P<target>.+)\.[a-z0-9_]{8}\.tmp")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, durable: bool = True) -> None:
    """Write a file so readers see the old bytes or the new, never a partial file.

    Never rewrite a mapped pack in place: truncating a mapped file kills readers (SIGBUS).
    ``durable=False`` skips the fsync: for a caller that syncs many files at once
    (:func:`fsync_path`) before it records them, as the build does, instead of waiting
    on the disk once per file. A failed write (a full disk) removes its temporary and
    leaves the old file as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            if durable:
                os.fsync(handle.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_at_most(handle: BinaryIO, size: int, limit: int) -> bytes:
    """The bytes of an open file its stat said were ``size`` long, but never more than
    ``limit + 1`` (one over says it grew past the limit). ``read(limit + 1)`` would
    allocate the whole limit first, 256 MiB for an MD5 file, on every read."""
    data = handle.read(min(size, limit) + 1)
    if len(data) > size and len(data) <= limit:  # it grew since the stat: read on, to the limit
        data += handle.read(limit + 1 - len(data))
    return data


def fsync_path(path: str | os.PathLike[str]) -> None:
    """Flush a written file (or a folder's entries) to the disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def temporary_target(name: str) -> str | None:
    """The file name whose :func:`atomic_write_bytes` temporary ``name`` is, or None.

    A writer killed between creating its temporary and renaming it leaves the temporary
    behind; this lets a later run recognize its own leftovers and nothing else.
    """
    match = _TEMPORARY.fullmatch(name)
    return match["target"] if match else None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
