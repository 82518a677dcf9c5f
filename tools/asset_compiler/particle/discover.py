"""Particle discovery: ``particles/<name>.particle.json`` -> one job, for ``particles/<name>.swpak``.

A job's inputs are the JSON and every texture it names, so editing a sprite rebakes the
effects that use it. Import-light at the top; finding the textures reads the effect
with the runtime's own loader (game.particles, numpy) only when there are effects.
The bake is :mod:`tools.asset_compiler.particle.bake`.
"""

from __future__ import annotations

import os
from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.scans import from_names, relative_names, remembered

KIND = "particle"
SUFFIX = ".particle.json"
SCAN = "particle-textures/1"


def _texture_inputs(path: Path) -> list[Path]:
    """Texture files the effect names (none when the JSON is bad: bake reports that).

    Reading the effect needs the particle runtime (numpy, Pillow): the names are
    remembered by the file's stat between builds, so a no-op build reads no effect.
    """

    def scan() -> list[str]:
        from game.particles.effect import load_effect
        from game.particles.errors import EffectError
        from game.particles.textures import texture_paths

        try:
            effect = load_effect(path)
            named = texture_paths(effect, path.parent)
        except EffectError:
            return []  # a bad effect, or a texture outside the source root: bake() reports it
        return relative_names([p for _, p in named.values()], path.parent)

    return sorted({p for p in from_names(remembered(SCAN, path, scan), path.parent) if p.is_file()})


def discover(src_root: Path) -> list[BuildJob]:
    """One job per ``src_root/particles/*.particle.json`` (sub-folders hold textures only)."""
    folder = Path(src_root) / "particles"
    if not folder.is_dir():
        return []
    jobs = []
    with os.scandir(folder) as listing:
        files = sorted(entry.name for entry in listing if entry.name.endswith(SUFFIX) and entry.is_file())
    for file in files:
        path = folder / file
        name = file[: -len(SUFFIX)]
        jobs.append(
            BuildJob(
                kind=KIND,
                name=name,
                output=f"particles/{name}{PACK_SUFFIX}",
                inputs=(path, *_texture_inputs(path)),
                settings={"source": str(path)},
            )
        )
    return jobs
