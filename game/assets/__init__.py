"""Asset packs: the one format (writer and reader) and the runtime resources over it.

Names are imported lazily so that tools needing only ``fileio`` do not pay for numpy.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "PackError": "game.assets.fileio",
    "atomic_write_bytes": "game.assets.fileio",
    "Pack": "game.assets.pack",
    "open_pack": "game.assets.pack",
    "write_pack": "game.assets.pack",
    "encode_pack": "game.assets.pack",
    "load_pack_bytes": "game.assets.pack",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(name)
    return getattr(importlib.import_module(module), name)
