"""Particle discovery: ``particles/<name>.particle.json`` -> one job, for ``particles/<name>.swpak``.

A job's inputs are the JSON and every texture it names, so editing a sprite rebakes the
effects that use it. Import-light at the top; finding the textures reads the effect
with the runtime's own loader (game.particles, numpy) only when there are effects.
The bake is :mod:`tools.asset_compiler.particle.bake`.
"""

from __future__ import annotations

from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from tools.asset_compiler.jobs import BuildJob

KIND = "particle"
SUFFIX = ".particle.json"


def _texture_inputs(path: Path) -> list[Path]:
    """Texture files the effect names (none when the JSON is bad: bake reports that)."""
    from game.particles.effect import load_effect
    from game.particles.errors import EffectError
    from game.particles.textures import texture_paths

    try:
        effect = load_effect(path)
    except EffectError:
        return []
    return sorted({p for _, p in texture_paths(effect, path.parent).values() if p.is_file()})


def discover(src_root: Path) -> list[BuildJob]:
    """One job per ``src_root/particles/*.particle.json`` (sub-folders hold textures only)."""
    folder = Path(src_root) / "particles"
    if not folder.is_dir():
        return []
    jobs = []
    for path in sorted(folder.glob("*" + SUFFIX)):
        name = path.name[: -len(SUFFIX)]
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
