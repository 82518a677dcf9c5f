"""Effects from packs by name, and hot reload of a rebuilt pack."""

from __future__ import annotations

import os
from pathlib import Path

from game.assets.pack import atomic_write_bytes, write_pack
from game.particles.library import EffectLibrary
from tools.asset_compiler.particle.bake import bake_file

SRC = Path(__file__).resolve().parents[3] / "assets_src" / "particles"


def test_library_loads_and_hot_reloads(tmp_path: Path) -> None:
    out = tmp_path / "particles" / "sparks.swpak"
    write_pack(out, *bake_file(SRC / "sparks.particle.json"))
    library = EffectLibrary(tmp_path)
    first = library.get("sparks")
    assert library.get("sparks") is first and library.reload_changed() == []
    write_pack(out, *bake_file(SRC / "steam.particle.json"))  # "rebuilt" with new contents
    os.utime(out, ns=(1, 1))
    assert library.reload_changed() == ["sparks"]
    assert library.get("sparks").effect.name == "steam"
    atomic_write_bytes(out, b"garbage")
    assert library.reload_changed() == [] and "sparks" in library.errors
    assert library.get("sparks").effect.name == "steam"  # the last good version stays
