"""The particle kernels (:mod:`game.particles.kernels`), loaded once per process by the
shared loader (:mod:`game.engine.jit`: background loading, numpy fallback, disk cache).

:func:`kernels` gives the module, or None where numba is missing, broken, disabled
(``SWEETWATER_JIT=0``) or still loading; the simulation then runs its numpy code, which
gives the same particles (positions and velocities to float32 rounding). The game
starts loading after its first frame, like the animation kernels.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from game.engine import jit as _jit

KERNELS = Path(__file__).with_name("kernels.py")


def _warm(k: ModuleType) -> None:
    """Step a small system through every kernel with the argument types the game passes,
    so each one is read from the cache (or compiled) now rather than on a frame."""
    import numpy as np

    from game.particles.compiled import compile_effect
    from game.particles.curves import Curve
    from game.particles.effect import Effect, Emission, Emitter, Forces, OverLifetime, Turbulence, Vortex
    from game.particles.simulation import ParticleSystem

    emitter = Emitter(
        name="warm",
        emission=Emission(rate=Curve.constant(600.0)),
        forces=Forces(turbulence=Turbulence(strength=1.0), vortex=Vortex(strength=1.0)),
        over_lifetime=OverLifetime(speed=Curve([(0.0, 1.0), (1.0, 0.5)])),
    )
    system = ParticleSystem(kernels=k)
    system.play(compile_effect(Effect(name="warm", emitters=[emitter])))
    system.step(2)
    batches = system.render_batches((0.0, 0.0, 5.0))
    b = batches[0]
    f32 = np.float32
    for depth_sort in (False, True):
        k.pack_sprites(
            b.positions, b.sizes, b.rotations, b.colors, b.frames, depth_sort,
            np.zeros(3, f32), np.eye(4, dtype=f32), f32(100.0), f32(48.0),
        )  # fmt: skip
    k.uniforms(system.particles["seed"], system.particles["serial"], 13)


_loader = _jit.KernelLoader("game.particles.kernels", KERNELS, _warm, "sweetwater-particle-kernels.stamp")
stats = _loader.stats  # load timings and outcome, for the benchmarks
start_loading = _loader.start_loading
wait_loaded = _loader.wait_loaded
cache_is_warm = _loader.cache_is_warm


def kernels(wait: bool | None = None) -> ModuleType | None:
    """The kernels module, or None (use numpy); see :meth:`game.engine.jit.KernelLoader.kernels`."""
    return _loader.kernels(wait)
