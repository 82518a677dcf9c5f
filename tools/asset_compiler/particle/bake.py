"""The particle bake: an effect's JSON -> (meta, arrays) of its pack (layout: game.assets.particle).

The effect is validated by the runtime's own loader (game.particles.effect), its
curves and gradients are sampled into the lookup tables the simulation reads, and
the sprite textures it names are decoded to RGBA8 arrays, so the game needs no
JSON or PNG reading and plays exactly what was baked (docs/particles.md).
"""

from __future__ import annotations

from pathlib import Path

from game.assets.particle import EmitterTables, ParticlePack, particle_pack
from game.particles.compiled import emitter_luts
from game.particles.curves import LUT_SIZE
from game.particles.effect import effect_to_dict, load_effect
from game.particles.errors import EffectError
from game.particles.textures import load_effect_textures
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    """The registry's entry point: the job's effect file."""
    return bake_file(Path(job.settings["source"]), warnings)


def bake_file(path: Path, warnings: BuildWarnings | None = None) -> BakeResult:
    """(meta, arrays) of one effect file; bad input raises SourceError ``path: field: message``."""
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
    emitters = [EmitterTables(where, emitter.name, emitter_luts(emitter)) for where, emitter in effect.walk()]
    return particle_pack(ParticlePack(effect_to_dict(effect), emitters, LUT_SIZE, textures, source=path.name))
