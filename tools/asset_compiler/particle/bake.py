"""Particle bake: ``particles/<name>.particle.json`` -> ``particles/<name>.swpak``.

The effect is validated by the runtime's own loader (game.particles.effect), its
curves and gradients are sampled into the lookup tables the simulation reads, and
the sprite textures it names are decoded to RGBA8 arrays, so the game needs no
JSON or PNG reading and plays exactly what was baked. Layout: game/particles/pack_io.py
and docs/particles.md.
"""

from __future__ import annotations

from pathlib import Path

from game.particles.effect import load_effect
from game.particles.errors import EffectError
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob

SUFFIX = ".particle.json"


def _texture_inputs(path: Path) -> list[Path]:
    """Texture files the effect names (none when the JSON is bad: bake reports that)."""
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
                kind="particle",
                name=name,
                output=f"particles/{name}.swpak",
                inputs=(path, *_texture_inputs(path)),
                settings={"source": str(path)},
            )
        )
    return jobs


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    return bake_file(Path(job.settings["source"]), warnings)


def bake_file(path: Path, warnings: BuildWarnings | None = None) -> BakeResult:
    """(meta, arrays) of one effect file; bad input raises SourceError ``path: field: message``."""
    from game.particles.pack_io import pack_contents
    from game.particles.textures import load_effect_textures

    warnings = warnings or BuildWarnings()
    try:
        effect = load_effect(path)
        textures = load_effect_textures(effect, path.parent, str(path))
    except EffectError as exc:
        raise SourceError(path, None, f"{exc.field}: {exc.message}" if exc.field else exc.message) from None
    for where, emitter in effect.walk():
        if emitter.render.texture is None and emitter.flipbook.frames > 1:
            warnings.warn(path, None, f"{where}.flipbook: a flipbook without a texture shows nothing of it")
        if not emitter.emission.looping and not emitter.emission.bursts and emitter.emission.rate.is_constant(0.0):
            warnings.warn(path, None, f"{where}.emission: emits no particles")
    meta, arrays = pack_contents(effect, textures)
    meta["source"] = path.name
    return meta, arrays
