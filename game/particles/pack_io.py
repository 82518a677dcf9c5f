"""Effects in packs: the section layout shared by the compiler's bake and the game.

A particle pack holds the validated effect document in its metadata and, per
emitter (numbered in tree order, parents first), its lookup tables as arrays
``e<i>.<table>``; textures are ``tex.<i>`` RGBA8 arrays named in the metadata.
Loading uses the baked tables, so the game plays what the compiler baked.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from game.assets.pack import Pack, PackError, open_pack
from game.particles.compiled import LUT_NAMES, CompiledEffect, compile_effect, emitter_luts
from game.particles.curves import LUT_SIZE
from game.particles.effect import Effect, effect_from_dict, effect_to_dict
from game.particles.errors import EffectError

PACK_KIND = "particle"
PACK_VERSION = 1


def pack_contents(effect: Effect, textures: dict[str, np.ndarray]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Metadata and arrays for an effect and its decoded textures (name -> (H, W, 4) u1)."""
    arrays: dict[str, np.ndarray] = {}
    emitters = []
    for i, (path, emitter) in enumerate(effect.walk()):
        for name, table in emitter_luts(emitter).items():
            arrays[f"e{i}.{name}"] = table
        emitters.append({"path": path, "name": emitter.name})
    names = sorted(textures)
    for i, name in enumerate(names):
        arrays[f"tex.{i}"] = np.ascontiguousarray(textures[name], np.uint8)
    meta = {
        "kind": PACK_KIND,
        "particle_version": PACK_VERSION,
        "lut_size": LUT_SIZE,
        "effect": effect_to_dict(effect),
        "emitters": emitters,
        "textures": {name: f"tex.{i}" for i, name in enumerate(names)},
    }
    return meta, arrays


def effect_from_pack(pack: Pack) -> CompiledEffect:
    """The compiled effect (baked tables and textures) of an open particle pack."""
    where = str(pack.path)
    meta = pack.meta
    if meta.get("kind") != PACK_KIND:
        raise EffectError(where, "kind", f"not a particle pack (kind {meta.get('kind')!r})")
    if meta.get("particle_version") != PACK_VERSION:
        raise EffectError(where, "particle_version", f"unsupported version {meta.get('particle_version')!r}")
    if meta.get("lut_size") != LUT_SIZE:
        raise EffectError(where, "lut_size", f"must be {LUT_SIZE}")
    effect = effect_from_dict(meta.get("effect"), where)
    luts: dict[str, dict[str, np.ndarray]] = {}
    for i, (path, emitter) in enumerate(effect.walk()):
        table = {}
        for name in LUT_NAMES:
            key = f"e{i}.{name}"
            if key not in pack:
                raise EffectError(where, key, "missing section")
            want = (LUT_SIZE, 4) if name == "color" else (LUT_SIZE,)
            if pack[key].shape != want or pack[key].dtype != np.float32:
                raise EffectError(where, key, f"must be float32 of shape {want}")
            table[name] = pack[key]
        luts[path] = table
    textures = {}
    for name, section in dict(meta.get("textures") or {}).items():
        if section not in pack or pack[section].ndim != 3 or pack[section].shape[2] != 4:
            raise EffectError(where, f"textures.{name}", "missing or not an (H, W, 4) image")
        textures[name] = pack[section]
    return compile_effect(effect, luts, textures)


def load_effect_pack(path: str | os.PathLike[str]) -> CompiledEffect:
    """Open a baked ``particles/<name>.swpak`` (raises PackError or EffectError)."""
    pack = open_pack(path)
    return effect_from_pack(pack)


__all__ = ["pack_contents", "effect_from_pack", "load_effect_pack", "PackError"]
