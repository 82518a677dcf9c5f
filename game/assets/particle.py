"""Particle packs (``kind: "particle"``): the section names, the metadata, the writer and the reader.

A particle pack holds the validated effect document in its metadata and, per emitter
(numbered in tree order, parents first, listed in ``emitters``), its lookup tables as
arrays ``e<i>.<table>`` of ``lut_size`` rows; sprite textures are ``tex.<j>`` RGBA8
arrays, named in ``textures``. The compiler's particle bake samples the tables with the
runtime's own code and lays them out with :func:`particle_pack`; :func:`read_particle_pack`
checks every table and texture and hands out views; ``game.particles.compiled``
turns them into the effect the simulation plays. Layout: docs/particles.md, "Packs".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from game.assets.pack import Pack, PackError

KIND = "particle"
VERSION = 1
# every emitter's tables: name -> the shape of one row (rate is over [0, duration] s, the rest over life)
TABLES: dict[str, tuple[int, ...]] = {
    "rate": (),
    "color": (4,),
    "size": (),
    "speed": (),
    "rotation_speed": (),
}


def table_section(emitter: int, table: str) -> str:
    """The section of emitter ``emitter``'s (tree order) ``table``."""
    return f"e{emitter}.{table}"


def texture_section(index: int) -> str:
    """The section of the ``index``-th texture (textures sorted by name)."""
    return f"tex.{index}"


@dataclass
class EmitterTables:
    """One emitter's baked lookup tables, by its path in the effect (``emitters[0]...``)."""

    path: str
    name: str
    tables: dict[str, np.ndarray]  # TABLES name -> (lut_size, *row) f4


@dataclass
class ParticlePack:
    """A particle pack's contents; read from a pack, the arrays are views into it."""

    effect: Any  # the effect document (validated by game.particles.effect)
    emitters: list[EmitterTables]  # tree order, parents first
    lut_size: int
    textures: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (H, W, 4) u1
    source: str = ""  # the .particle.json file's name


def particle_pack(contents: ParticlePack) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The pack's metadata and arrays."""
    arrays: dict[str, np.ndarray] = {}
    emitters = []
    for i, emitter in enumerate(contents.emitters):
        for name, table in emitter.tables.items():
            arrays[table_section(i, name)] = table
        emitters.append({"path": emitter.path, "name": emitter.name})
    names = sorted(contents.textures)
    for i, name in enumerate(names):
        arrays[texture_section(i)] = np.ascontiguousarray(contents.textures[name], np.uint8)
    meta = {
        "kind": KIND,
        "particle_version": VERSION,
        "lut_size": contents.lut_size,
        "effect": contents.effect,
        "emitters": emitters,
        "textures": {name: texture_section(i) for i, name in enumerate(names)},
    }
    if contents.source:
        meta["source"] = contents.source
    return meta, arrays


def read_particle_pack(pack: Pack) -> ParticlePack:
    """The effect document, every emitter's tables and the textures of an open particle pack.

    Anything that does not fit the layout raises ``PackError("<path>: <field>: <what>")``;
    the document itself is validated by its reader (game.particles.effect).
    """
    where = str(pack.path)
    meta = pack.meta

    def fail(what: str, message: str) -> PackError:
        return PackError(f"{where}: {what}: {message}")

    if meta.get("kind") != KIND:
        raise fail("kind", f"not a particle pack (kind {meta.get('kind')!r})")
    if meta.get("particle_version") != VERSION:
        raise fail("particle_version", f"unsupported version {meta.get('particle_version')!r}")
    lut_size = meta.get("lut_size")
    if not isinstance(lut_size, int) or isinstance(lut_size, bool) or lut_size < 1:
        raise fail("lut_size", f"must be a positive integer, not {lut_size!r}")
    listed = meta.get("emitters")
    if not isinstance(listed, list) or not all(isinstance(e, dict) and "path" in e for e in listed):
        raise fail("emitters", "must be a list of {path, name}")
    emitters = []
    for i, entry in enumerate(listed):
        tables = {}
        for name, row in TABLES.items():
            key = table_section(i, name)
            if key not in pack:
                raise fail(key, "missing section")
            want = (lut_size, *row)
            if pack[key].shape != want or pack[key].dtype != np.float32:
                raise fail(key, f"must be float32 of shape {want}")
            tables[name] = pack[key]
        emitters.append(EmitterTables(str(entry["path"]), str(entry.get("name", "")), tables))
    textures = {}
    for name, section in dict(meta.get("textures") or {}).items():
        if section not in pack or pack[section].ndim != 3 or pack[section].shape[2] != 4:
            raise fail(f"textures.{name}", "missing or not an (H, W, 4) image")
        textures[name] = pack[section]
    return ParticlePack(meta.get("effect"), emitters, lut_size, textures, str(meta.get("source", "")))
