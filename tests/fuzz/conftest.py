"""Fixtures of the fuzz suite: good packs of every kind, baked once per session."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.assets.pack import open_pack

# a few packs of each kind the build makes from assets_src, and two real third-party models
SHIPPED = [
    "levels/cellblock.swpak",
    "models/guard.swpak",
    "textures/crate.swpak",
    "textures/crate_h.swpak",
    "particles/explosion.swpak",
    "particles/sparks.swpak",
    "sounds/jump.swpak",
    "sounds/music_loop.swpak",
]


class Samples(dict):
    """name -> (metadata, arrays); a short repr, for hypothesis' reports of failing cases."""

    def __repr__(self) -> str:
        return f"<{len(self)} good packs: {', '.join(sorted(self))}>"


@pytest.fixture(scope="session")
def good_packs(built_assets: Path, real_packs: dict[str, Path]) -> Samples:
    """name -> (metadata, arrays) of good packs, copied out of their files."""
    paths = {name: built_assets / name for name in SHIPPED}
    paths.update({f"real/{name}": real_packs[name] for name in ("simplecube", "bob")})
    out = Samples()
    for name, path in paths.items():
        with open_pack(path) as pack:
            out[name] = (pack.meta, {key: np.array(pack[key]) for key in pack})
    return out
