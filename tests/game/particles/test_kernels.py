"""The numba particle kernels against the numpy step: every shipped effect (and one
with every shape, force and curve) gives the same particles for hundreds of steps:
the same counts, serials, ages and templates exactly, positions and velocities to
1e-5 (float32 rounding of libm's sin and cos against numpy's)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.particles import jit, rng
from game.particles.compiled import compile_effect
from game.particles.effect import Collision, OverLifetime, Range, Turbulence, Vortex, load_effect
from game.particles.simulation import PARTICLE_COLUMNS, ParticleSystem
from tests.game.particles.helpers import Burst, Curve, Effect, Forces, Shape, Start, emitter

EFFECTS = sorted((Path(__file__).parents[3] / "assets_src" / "particles").glob("*.particle.json"))


@pytest.fixture(scope="module")
def kernels():
    k = jit.kernels(wait=True)
    if k is None:
        pytest.skip(f"numba kernels unavailable: {jit.stats.get('outcome')}")
    return k


def _everything() -> Effect:
    """Every shape type, spread, turbulence, vortex, speed and spin curves, bursts,
    local space and collisions, so each kernel branch runs."""
    emitters = []
    for i, kind in enumerate(("point", "sphere", "hemisphere", "cone", "box", "circle", "edge")):
        e = emitter(
            name=f"e{i}",
            rate=40.0,
            bursts=[Burst(0.1, 15, 2, 0.3)],
            lifetime=1.5,
            speed=2.0,
            shape=Shape(
                type=kind, radius=0.4, angle=30.0, size=(0.5, 1.0, 2.0), emit_from=("volume", "surface")[i % 2]
            ),
            forces=Forces(
                gravity=(0.0, -3.0, 0.0),
                drag=0.5,
                wind=(0.3, 0.0, 0.1),
                turbulence=Turbulence(strength=2.0 * (i % 3), frequency=1.3),
                vortex=Vortex(axis=(0.2, 1.0, 0.0), center=(0.1, 0.0, 0.0), strength=1.5 * (i % 2)),
            ),
            over_lifetime=OverLifetime(
                speed=Curve([(0.0, 1.0), (1.0, 0.4)]), rotation_speed=Curve([(0.0, 1.0), (1.0, 0.0)])
            ),
            collision=Collision(enabled=i == 3, floor_height=-0.3, bounce=0.5, friction=0.2),
        )
        e.start = Start(
            lifetime=Range(1.0, 2.0), speed=Range(1.0, 3.0), direction=(0.3, 1.0, 0.2), spread=25.0 * (i % 2),
            size=Range(0.1, 0.3), rotation=Range(0.0, 90.0), angular_velocity=Range(-30.0, 30.0),
        )  # fmt: skip
        e.render.space = "local" if i == 5 else "world"
        emitters.append(e)
    return Effect("everything", emitters)


def _compare(compiled, kernels, steps: int) -> None:
    a, b = ParticleSystem(kernels=None), ParticleSystem(kernels=kernels)
    for system in (a, b):
        system.play(compiled, (1.0, 0.5, -0.5), seed=7)
        system.play(compiled, (-2.0, 0.0, 0.0), seed=11)
    for step in range(steps):
        a.step()
        b.step()
        assert a.count == b.count, f"step {step}"
        for name in PARTICLE_COLUMNS:
            x, y = a.particles[name], b.particles[name]
            if x.dtype.kind in "iu":
                np.testing.assert_array_equal(x, y, err_msg=f"{name} at step {step}")
            else:
                np.testing.assert_allclose(y, x, rtol=1e-5, atol=1e-5, err_msg=f"{name} at step {step}")
    for name in ("serial", "live", "active", "stop"):
        np.testing.assert_array_equal(a.instances[name], b.instances[name])


@pytest.mark.parametrize("path", EFFECTS, ids=lambda p: p.name.split(".")[0])
def test_shipped_effects_match_numpy(path: Path, kernels) -> None:
    _compare(compile_effect(load_effect(path)), kernels, 300)


def test_every_branch_matches_numpy(kernels) -> None:
    _compare(compile_effect(_everything()), kernels, 240)


@pytest.mark.parametrize("camera", [(0.5, 1.5, 6.0), None])
def test_render_batches_order_matches_numpy(kernels, camera) -> None:
    """The kernel's grouping and per-emitter sorts give numpy's batches element for element."""
    effect = _everything()
    for i, e in enumerate(effect.emitters):
        e.render.sort = ("none", "distance", "oldest_first", "youngest_first")[i % 4]
        e.emission.bursts = [Burst(0.0, 40, 3, 0.25)]  # ties: particles born together
    compiled = compile_effect(effect)
    system = ParticleSystem(kernels=None)
    system.play(compiled, (1.0, 0.5, -0.5), seed=7)
    system.step(90)
    expected = system.render_batches(camera)
    system.kernels = kernels
    got = system.render_batches(camera)
    assert [b.template for b in got] == [b.template for b in expected]
    for a, b in zip(expected, got, strict=True):
        for name in ("positions", "sizes", "rotations", "colors", "frames"):
            np.testing.assert_array_equal(getattr(b, name), getattr(a, name), err_msg=f"{a.emitter} {name}")


def test_uniforms_are_the_counter_hash(kernels) -> None:
    seed = np.array([0, 1, 0xFFFFFFFF, 12345], np.uint32)
    serial = np.array([0, 7, 0xFFFFFFFF, 99], np.uint32)
    np.testing.assert_array_equal(kernels.uniforms(seed, serial, 13), rng.uniforms(seed, serial, 13))


def test_without_numba_the_step_is_numpy(monkeypatch) -> None:
    """kernels="auto" follows the loader: no kernels, the numpy path (same particles)."""
    monkeypatch.setattr(jit, "kernels", lambda wait=None: None)
    compiled = compile_effect(load_effect(EFFECTS[0]))
    a, b = ParticleSystem(), ParticleSystem(kernels=None)
    for system in (a, b):
        system.play(compiled, seed=3)
        system.step(60)
    for name in PARTICLE_COLUMNS:
        np.testing.assert_array_equal(a.particles[name], b.particles[name])
