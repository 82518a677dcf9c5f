"""The render arrays of a system with no live particle (found by the fuzz suite, issue 11 item 16):
an effect that has not emitted yet, or emits nothing, draws nothing rather than raising."""

from __future__ import annotations

from tests.game.particles.helpers import emitter, run


def test_no_particles_yet_gives_empty_render_arrays() -> None:
    system = run([emitter(rate=0.0)], steps=3)
    assert system.count == 0
    arrays = system.render_arrays()
    assert all(len(value) == 0 for value in arrays.values() if hasattr(value, "__len__"))


def test_render_arrays_after_the_last_particle_died() -> None:
    system = run([emitter(rate=200.0, lifetime=0.05, looping=False, duration=0.05)], steps=40)
    system.render_arrays()
