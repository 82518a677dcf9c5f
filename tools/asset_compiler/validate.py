"""``validate``: a pack checked by the reader the game itself uses for its kind.

The container's checks (every checksum, every bound: game.assets.pack) come first, then
the kind's reader: model (game.assets.model.read_model: the skeleton a forest in
topological order, every index, the metadata's schema), level (read_level), texture
(read_texture), particle (game.particles.compiled.effect_from_pack: the layout and the
effect document) and sound (read_sound). A pack that passes is one the game can use
without raising; anything else is one line naming the pack.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from game.errors import PackError


def _model(pack: Any) -> None:
    from game.anim.model import load_model

    load_model(pack)


def _level(pack: Any) -> None:
    from game.assets.level import read_level

    read_level(pack)


def _texture(pack: Any) -> None:
    from game.assets.texture import read_texture

    read_texture(pack)


def _particle(pack: Any) -> None:
    from game.particles.compiled import effect_from_pack

    effect_from_pack(pack)


def _sound(pack: Any) -> None:
    from game.assets.sound import read_sound

    read_sound(pack)


# pack kind (meta["kind"]) -> the check the game's own reader makes
CHECKS: dict[str, Callable[[Any], None]] = {
    "level": _level,
    "model": _model,
    "particle": _particle,
    "sound": _sound,
    "texture": _texture,
}


def check_pack(pack: Any) -> str:
    """Check an open pack with its kind's reader; returns the kind (PackError/SweetwaterError if bad)."""
    kind = pack.meta.get("kind")
    check = CHECKS.get(kind) if isinstance(kind, str) else None
    if check is None:
        raise PackError(f"{pack.path}: unknown pack kind {kind!r} (known: {', '.join(sorted(CHECKS))})")
    check(pack)
    return kind


def validate_file(path: str | os.PathLike[str]) -> str:
    """Open, verify and check one pack file; returns its kind."""
    from game.assets.pack import open_pack

    with open_pack(Path(path), verify=True) as pack:
        return check_pack(pack)


def baked_pack(meta: dict[str, Any], arrays: dict[str, Any], name: str = "<baked>") -> Any:
    """A bake's result as the Pack its file would read back as, without writing or copying it:
    the metadata through JSON (as the writer stores it), each array in its stored dtype.
    Raises ValueError or TypeError for what the writer could not store."""
    import json

    import numpy as np

    from game.assets.jsontext import parse_json
    from game.assets.pack import DTYPES, SectionInfo, _dtype_code

    stored = {}
    for key, array in arrays.items():
        array = np.asarray(array)
        stored[key] = np.ascontiguousarray(array, dtype=DTYPES[_dtype_code(array, key)])
        stored[key].flags.writeable = False
    sections = {
        key: SectionInfo(key, array.dtype, tuple(array.shape), 0, array.nbytes, 0)
        for key, array in sorted(stored.items())
    }
    text = json.dumps(meta, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return _memory_pack_class()(Path(name), stored, parse_json(text), sections)


@functools.cache
def _memory_pack_class() -> type:
    """The Pack over arrays in memory, made once per process: a class made per call is a
    reference cycle (a class refers to itself through its MRO) that held every array of
    the job's pack, textures included, until the next full collection; in a build worker
    that came every few dozen jobs, and its memory grew by a pack per job until then."""
    from game.assets.pack import Pack

    class MemoryPack(Pack):
        def __init__(self, path: Path, stored: dict[str, Any], meta: dict[str, Any], sections: dict) -> None:
            super().__init__(path, None, meta, sections, None)
            self._stored = stored

        def __getitem__(self, section: str) -> Any:
            return self._stored[section]

    return MemoryPack


def check_baked(source: str | os.PathLike[str], meta: dict[str, Any], arrays: dict[str, Any]) -> None:
    """Refuse (SourceError naming ``source``) a bake whose pack the game would refuse: the
    build never writes a pack that ``validate`` rejects, so it never replaces a good one."""
    from game.assets.jsontext import JsonProblem
    from game.errors import SourceError, SweetwaterError

    try:
        pack = baked_pack(meta, arrays, str(source))
        check_pack(pack)
    except JsonProblem as exc:
        raise SourceError(source, None, f"the bake made metadata the pack reader refuses: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise SourceError(source, None, f"the bake made a pack that cannot be written: {exc}") from None
    except SweetwaterError as exc:
        message = str(exc).removeprefix(f"{source}: ")
        raise SourceError(source, None, f"the baked pack would be refused by the game: {message}") from None
