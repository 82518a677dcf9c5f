"""Asset packs: the container (pack.py) and one module per pack kind (model, level, texture,
particle, sound), each holding that kind's sections, metadata, writer and reader.

The bottom layer: imports the standard library, numpy and game.errors only. Names are
imported lazily so that tools needing only ``fileio`` do not pay for numpy.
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
