"""A small source tree with every kind of asset, for the distributed-build and cache tests.

Copied from the repository's own assets_src (a level whose glTF names textures in
``../../textures``, the textures, an effect with its sprites, two sounds) plus two small
MD5 models: about twenty jobs that bake in a few seconds.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH

REPO = Path(__file__).resolve().parents[3]
ASSETS = REPO / "assets_src"


def make_sources(root: Path) -> Path:
    """Write the tree under ``root`` and return it."""
    shutil.copytree(ASSETS / "levels" / "cellblock", root / "levels" / "cellblock")
    (root / "textures").mkdir(parents=True)
    for path in sorted((ASSETS / "textures").iterdir()):
        if path.suffix in (".png", ".toml"):
            shutil.copy2(path, root / "textures" / path.name)
    (root / "particles" / "textures").mkdir(parents=True)
    shutil.copy2(ASSETS / "particles" / "fire.particle.json", root / "particles")
    for name in ("flame_sheet.png", "glow.png"):
        shutil.copy2(ASSETS / "particles" / "textures" / name, root / "particles" / "textures")
    (root / "sounds").mkdir()
    for name in ("dry_fire.wav", "jump.wav"):
        shutil.copy2(ASSETS / "sounds" / name, root / "sounds")
    return md5_models(root)


def md5_models(root: Path, names: tuple[str, ...] = ("alpha", "beta")) -> Path:
    """Small MD5 models (one mesh, one animation each) under ``root/models``; returns ``root``."""
    for name in names:
        folder = root / "models" / name
        folder.mkdir(parents=True)
        (folder / f"{name}.md5mesh").write_text(MESH)
        (folder / "wave.md5anim").write_text(ANIM)
    return root


def tree(out: Path) -> dict[str, bytes]:
    """Every file a build wrote, by relative path, without the build's own state file."""
    return {
        p.relative_to(out).as_posix(): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.name != ".sweetwater-cache.json"
    }
