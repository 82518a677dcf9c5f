"""Particle effects: the effect model (file format) and the numpy simulation.

effect = load_effect("assets_src/particles/fire.particle.json")
compiled = compile_effect(effect)            # or load_effect_pack("build/.../fire.swpak")
system = ParticleSystem()                    # one pool for every playing effect
handle = system.play(compiled, position=(0, 1, 0), seed=7)
system.step()                                # fixed step, 1/60 s by default
for batch in system.render_batches(camera_position): ...
"""

from game.particles.compiled import CompiledEffect, compile_effect, effect_from_pack, load_compiled, load_effect_pack
from game.particles.curves import LUT_SIZE, Curve, Gradient
from game.particles.effect import (
    FORMAT_VERSION,
    Effect,
    Emitter,
    effect_from_dict,
    effect_to_dict,
    effect_to_json,
    load_effect,
    save_effect,
)
from game.particles.errors import EffectError
from game.particles.player import EffectPlayer
from game.particles.simulation import DEFAULT_DT, ParticleSystem, RenderBatch

__all__ = [
    "CompiledEffect",
    "compile_effect",
    "load_compiled",
    "LUT_SIZE",
    "Curve",
    "Gradient",
    "FORMAT_VERSION",
    "Effect",
    "Emitter",
    "effect_from_dict",
    "effect_to_dict",
    "effect_to_json",
    "load_effect",
    "save_effect",
    "EffectError",
    "effect_from_pack",
    "load_effect_pack",
    "EffectPlayer",
    "DEFAULT_DT",
    "ParticleSystem",
    "RenderBatch",
]
