"""The light half of game.assets: the pack file suffix, atomic writes and the pack error.

Kept free of numpy so that light tools (and the compiler's discovery) start fast.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from game.errors import PackError

__all__ = ["PACK_SUFFIX", "PackError", "atomic_write_bytes"]

PACK_SUFFIX = ".swpak"  # every pack, of every kind: ``<asset root>/<kind folder>/<name>.swpak``


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write a file so readers see the old bytes or the new, never a partial file.

    Never rewrite a mapped pack in place: truncating a mapped file kills readers (SIGBUS).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
