"""Small effect builders shared by the particle tests."""

from __future__ import annotations

from game.particles.compiled import compile_effect
from game.particles.curves import Curve
from game.particles.effect import Burst, Effect, Emission, Emitter, Forces, Range, Shape, Start
from game.particles.simulation import ParticleSystem


def emitter(
    name: str = "e",
    rate: float = 0.0,
    bursts=(),
    lifetime: float = 10.0,
    speed: float = 0.0,
    duration: float = 1.0,
    looping: bool = True,
    max_particles: int = 100_000,
    **parts,
) -> Emitter:
    e = Emitter(
        name=name,
        emission=Emission(
            rate=Curve.constant(rate),
            bursts=list(bursts),
            duration=duration,
            looping=looping,
            max_particles=max_particles,
        ),
        start=Start(lifetime=Range.of(lifetime), speed=Range.of(speed)),
    )
    for key, value in parts.items():
        setattr(e, key, value)
    return e


def run(effect_or_emitters, steps: int, seed: int = 0, position=(0.0, 0.0, 0.0)) -> ParticleSystem:
    effect = effect_or_emitters if isinstance(effect_or_emitters, Effect) else Effect("t", list(effect_or_emitters))
    system = ParticleSystem()
    system.play(compile_effect(effect), position, seed)
    system.step(steps)
    return system


__all__ = ["emitter", "run", "Burst", "Effect", "Emission", "Emitter", "Forces", "Range", "Shape", "Start", "Curve"]
