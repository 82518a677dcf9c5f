"""The frame's cheaper particle paths give the previous paths' results bit for bit:
render_batches' one sort per emitter is the order of the lexsort it replaced (template,
then the sort mode's key, then pool index), ties and all; turbulence computed per
template moves particles exactly as it did per particle."""

from __future__ import annotations

import numpy as np
import pytest

from game.particles.effect import Render
from game.particles.simulation import ParticleSystem
from tests.game.particles.helpers import Burst, Shape, emitter, run


def _lexsort_order(system: ParticleSystem, camera_position) -> list[np.ndarray]:
    """The previous render_batches' ordering, kept here as the reference."""
    arrays = system.render_arrays()
    tmpl = arrays["templates"]
    sort = system.table.sort[tmpl]
    key = np.zeros(len(tmpl), np.float32)
    if camera_position is not None and (sort == 1).any():
        d = arrays["positions"] - np.asarray(camera_position, np.float32)
        key = np.where(sort == 1, -(d * d).sum(axis=1), key)
    key = np.where(sort == 2, -arrays["ages"], key)
    key = np.where(sort == 3, arrays["ages"], key)
    order = np.lexsort((np.arange(len(tmpl)), key, tmpl))
    cuts = np.flatnonzero(np.diff(tmpl[order])) + 1
    return np.split(order, cuts)


def _system() -> ParticleSystem:
    """All four sort modes, interleaved in the pool (steady rates, deaths reorder it),
    with ties: bursts born together (equal ages) and still particles (equal distances)."""
    emitters = []
    for i, mode in enumerate(("none", "distance", "oldest_first", "youngest_first", "distance")):
        e = emitter(
            name=f"e{i}",
            rate=60.0 + 7 * i,
            bursts=[Burst(0.0, 30, 3, 0.2)],
            lifetime=0.6 + 0.1 * i,
            speed=0.0 if i == 4 else 1.5,
            shape=Shape("sphere", 1.0),
            render=Render(blend="alpha" if i % 2 else "additive", sort=mode),
        )
        e.start.spread = 180.0
        emitters.append(e)
    return run(emitters, 50, seed=3)


@pytest.mark.parametrize("camera", [(0.0, 1.0, 10.0), None])
def test_render_batches_match_the_lexsort_order(camera) -> None:
    system = _system()
    arrays = {k: v.copy() for k, v in system.render_arrays().items()}
    expected = _lexsort_order(system, camera)
    batches = system.render_batches(camera)
    assert len(batches) == len(expected) == 5
    ages = [arrays["ages"][chunk] for chunk in expected]
    assert any(len(np.unique(a)) < len(a) for a in ages)  # ties in age to break by index
    for batch, chunk in zip(batches, expected, strict=True):
        assert batch.template == int(arrays["templates"][chunk[0]])
        np.testing.assert_array_equal(batch.positions, arrays["positions"][chunk])
        np.testing.assert_array_equal(batch.sizes, arrays["sizes"][chunk])
        np.testing.assert_array_equal(batch.rotations, arrays["rotations"][chunk])
        np.testing.assert_array_equal(batch.colors, arrays["colors"][chunk])
        np.testing.assert_array_equal(batch.frames, arrays["frames"][chunk])


class _PerParticleTurbulence(ParticleSystem):
    """The previous turbulence step: phases and scales gathered per particle first."""

    def _extra_forces(self, pos, vel, tmpl, inst) -> None:
        from game.particles import forces

        t, dt = self.table, np.float32(self.dt)
        sel = np.flatnonzero(t.turb_strength[tmpl] > 0)
        if len(sel):
            ts = tmpl[sel]
            ratios = np.array([1.0, 0.7, 1.3, 0.9, 1.1, 0.8], np.float32)
            phase = (np.float32(self.time) * t.turb_scroll[ts])[:, None] * ratios
            phase += (ts.astype(np.float32) * np.float32(2.17))[:, None]
            acc = forces.curl_noise(pos[sel], t.turb_frequency[ts], phase)
            vel[sel] += acc * (t.turb_strength[ts] * dt)[:, None]


def test_turbulence_per_template_is_the_per_particle_step() -> None:
    from game.particles.compiled import compile_effect
    from game.particles.effect import Turbulence
    from tests.game.particles.helpers import Effect, Forces

    emitters = [emitter(name=f"t{i}", rate=90.0, speed=1.0, shape=Shape("sphere", 0.5), lifetime=1.5) for i in range(4)]
    for i, e in enumerate(emitters[:3]):  # the fourth has none
        e.forces = Forces(turbulence=Turbulence(1.0 + i, 0.7 + 0.4 * i, 0.3 * i))
    effect = compile_effect(Effect("t", emitters))
    systems = [ParticleSystem(), _PerParticleTurbulence()]
    for system in systems:
        system.play(effect, (0.5, 1.0, -0.5), 5)
        system.step(90)
    new, old = (s.particles for s in systems)
    assert new.n == old.n > 200
    for column in ("pos", "vel", "age"):
        np.testing.assert_array_equal(new[column], old[column])
