"""Effects turned into what the simulation reads: lookup tables and per-emitter numbers.

``compile_effect`` flattens the emitter tree (parents before children) into
:class:`EmitterSpec` records. Their curves and gradients are sampled into tables
of ``LUT_SIZE`` entries here, once; the compiler bakes exactly these tables into
packs (laid out by game.assets.particle), and an effect loaded from a pack
(:func:`load_effect_pack`) uses the baked tables, so a pack plays the same
particles as its JSON source.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from game.assets.pack import Pack, PackError, open_pack
from game.assets.particle import TABLES, read_particle_pack
from game.particles.curves import LUT_SIZE
from game.particles.effect import Effect, Emitter, effect_from_dict

LUT_NAMES = tuple(TABLES)  # the tables a pack bakes per emitter


def emitter_luts(emitter: Emitter, size: int = LUT_SIZE) -> dict[str, np.ndarray]:
    """The emitter's curves sampled: rate over [0, duration] seconds, the rest over life."""
    ol = emitter.over_lifetime
    return {
        "rate": emitter.emission.rate.lut(0.0, emitter.emission.duration, size),
        "color": ol.color.lut(size),
        "size": ol.size.lut(0.0, 1.0, size),
        "speed": ol.speed.lut(0.0, 1.0, size),
        "rotation_speed": ol.rotation_speed.lut(0.0, 1.0, size),
    }


@dataclass
class EmitterSpec:
    emitter: Emitter
    path: str  # field path in the effect, e.g. emitters[0]
    luts: dict[str, np.ndarray]
    children: list[tuple[str, int]] = field(default_factory=list)  # (trigger, spec index)
    is_root: bool = True


@dataclass
class CompiledEffect:
    effect: Effect
    specs: list[EmitterSpec]
    textures: dict[str, np.ndarray] = field(default_factory=dict)  # texture name -> RGBA8

    @property
    def roots(self) -> list[int]:
        return [i for i, s in enumerate(self.specs) if s.is_root]


def compile_effect(
    effect: Effect, luts: dict[str, dict[str, np.ndarray]] | None = None, textures: dict[str, np.ndarray] | None = None
) -> CompiledEffect:
    """Flatten the tree; ``luts`` (by emitter path) replaces sampling (baked packs)."""
    specs: list[EmitterSpec] = []

    def visit(path: str, emitter: Emitter, is_root: bool) -> int:
        table = luts[path] if luts is not None else emitter_luts(emitter)
        index = len(specs)
        specs.append(EmitterSpec(emitter, path, {k: np.asarray(table[k]) for k in LUT_NAMES}, is_root=is_root))
        for i, child in enumerate(emitter.children):
            child_index = visit(f"{path}.children[{i}].emitter", child.emitter, False)
            specs[index].children.append((child.trigger, child_index))
        return index

    for i, emitter in enumerate(effect.emitters):
        visit(f"emitters[{i}]", emitter, True)
    return CompiledEffect(effect, specs, dict(textures or {}))


def load_compiled(path: str | os.PathLike[str]) -> CompiledEffect:
    """Read a ``.particle.json`` with its textures (relative to its folder) and compile it."""
    from game.particles.effect import load_effect
    from game.particles.textures import load_effect_textures

    effect = load_effect(path)
    return compile_effect(effect, textures=load_effect_textures(effect, Path(path).parent, str(path)))


def effect_from_pack(pack: Pack) -> CompiledEffect:
    """The compiled effect (baked tables and textures) of an open particle pack.

    The layout is checked by game.assets.particle (PackError); the document by the
    effect reader (EffectError); the tables must be this runtime's size and belong to
    the document's emitters, in its tree order.
    """
    where = str(pack.path)
    baked = read_particle_pack(pack)
    if baked.lut_size != LUT_SIZE:
        raise PackError(f"{where}: lut_size: must be {LUT_SIZE}")
    effect = effect_from_dict(baked.effect, where)
    paths = [path for path, _ in effect.walk()]
    if [e.path for e in baked.emitters] != paths:
        raise PackError(f"{where}: emitters: do not match the effect's emitters {paths}")
    luts = {e.path: e.tables for e in baked.emitters}
    return compile_effect(effect, luts, baked.textures)


def load_effect_pack(path: str | os.PathLike[str]) -> CompiledEffect:
    """Open a baked ``particles/<name>.swpak`` (raises PackError or EffectError)."""
    return effect_from_pack(open_pack(path))
