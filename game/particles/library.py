"""Baked effects by name, reloaded when their pack is rebuilt (no restart needed).

``get(name)`` opens ``<root>/particles/<name>.swpak`` once; ``reload_changed()``
(call it now and then, e.g. once a second) re-opens packs whose size or mtime
changed. New plays use the new version; particles already flying finish with the
old one (the system keeps its templates). A rebuilt pack that is bad is reported
and the previous version stays in use.
"""

from __future__ import annotations

import os
from pathlib import Path

from game.assets.fileio import PACK_SUFFIX, PackError
from game.particles.compiled import CompiledEffect, load_effect_pack
from game.particles.errors import EffectError


class EffectLibrary:
    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)
        self._effects: dict[str, CompiledEffect] = {}
        self._stamps: dict[str, tuple[int, int]] = {}
        self.errors: dict[str, str] = {}

    def path(self, name: str) -> Path:
        return self.root / "particles" / f"{name}{PACK_SUFFIX}"

    def _stamp(self, name: str) -> tuple[int, int]:
        st = self.path(name).stat()
        return st.st_mtime_ns, st.st_size

    def get(self, name: str) -> CompiledEffect:
        """The effect (raises PackError or EffectError when it cannot be loaded at all)."""
        effect = self._effects.get(name)
        if effect is None:
            stamp = self._stamp(name) if self.path(name).exists() else (0, 0)
            effect = load_effect_pack(self.path(name))
            self._effects[name], self._stamps[name] = effect, stamp
        return effect

    def reload_changed(self) -> list[str]:
        """Names reloaded this call; failures go to ``errors`` (name -> one line)."""
        reloaded = []
        for name in sorted(self._effects):
            try:
                stamp = self._stamp(name)
            except OSError:
                continue  # being replaced right now: try again next call
            if stamp == self._stamps[name]:
                continue
            self._stamps[name] = stamp
            try:
                self._effects[name] = load_effect_pack(self.path(name))
            except (PackError, EffectError) as exc:
                self.errors[name] = str(exc)
                continue
            self.errors.pop(name, None)
            reloaded.append(name)
        return reloaded
