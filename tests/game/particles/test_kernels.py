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
from game.particles.effect import Collision, Flipbook, OverLifetime, Range, SubEmitter, Turbulence, Vortex, load_effect
from game.particles.simulation import PARTICLE_COLUMNS, ParticleSystem
from tests.game.particles.helpers import Burst, Curve, Effect, Forces, Shape, Start, emitter

EFFECTS = sorted((Path(__file__).parents[3] / "assets_src" / "particles").glob("*.particle.json"))


@pytest.fixture(scope="module")
def kernels():
    pytest.importorskip("numba")
    k = jit.kernels(wait=True)
    if k is None and "SWEETWATER_JIT" in str(jit.stats.get("outcome")):
        pytest.skip("the kernels are switched off (SWEETWATER_JIT=0)")
    assert k is not None, f"numba is installed but the particle kernels did not load: {jit.stats.get('outcome')}"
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
        e.emission.start_delay = 0.05 * i
        e.emission.looping = i != 6
        e.emission.duration = 1.0 if i != 6 else 2.5
        emitters.append(e)
    for parent, trigger in ((0, "birth"), (1, "death"), (3, "collision")):
        child = emitter(name=f"{trigger}_child", bursts=[Burst(0.0, 2, 1, 0.1)], lifetime=0.3, speed=1.0, looping=False)
        child.shape = Shape(type="sphere", radius=0.1)
        emitters[parent].children = [SubEmitter(trigger, child)]
    return Effect("everything", emitters)


def _compare(compiled, kernels, steps: int) -> None:
    a, b = ParticleSystem(kernels=None), ParticleSystem(kernels=kernels)
    for system in (a, b):
        system.play(compiled, (1.0, 0.5, -0.5), seed=7)
        system.play(compiled, (-2.0, 0.0, 0.0), seed=11)
    for step in range(steps):
        if step == steps // 3:  # a stopped instance: emission ends, its particles live on
            a.stop(2)
            b.stop(2)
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
        e.flipbook = Flipbook(rows=2, cols=3, mode=("lifetime", "fps")[i % 2], fps=7.0, random_start=i % 3 == 0)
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


def test_the_radix_sorts_are_numpys_stable_argsort(kernels) -> None:
    generator = np.random.default_rng(1)
    for scale in (1.0, 0.5, 1e-3):
        key = generator.integers(-5, 5, 1000).astype(np.float32) * np.float32(scale)  # many ties
        key[::7] = -0.0
        np.testing.assert_array_equal(kernels._float_order(key), np.argsort(key, kind="stable"))
    for div in (1, 300):
        keys = (generator.integers(0, 65536, 1000) // div).astype(np.uint16)
        np.testing.assert_array_equal(kernels._radix_order(keys, 2), np.argsort(keys, kind="stable"))


@pytest.mark.parametrize("blend", ["additive", "alpha"])
def test_pack_sprites_is_pack_instances_and_point_sprite_rows(kernels, blend) -> None:
    """The batch packer the adapter hands the renderer gives its rows, order and flags."""
    from game.particles.render_adapter import _pack
    from game.render import particles as rp
    from game.render.camera import Camera

    generator = np.random.default_rng(5)
    n = 3000
    batch = rp.ParticleBatch(
        generator.uniform(-6, 6, (n, 3)).astype(np.float32),
        generator.uniform(0.01, 2.0, n).astype(np.float32),
        generator.uniform(0, 1, (n, 4)).astype(np.float32),
        np.where(generator.uniform(size=n) < 0.5, 0.0, generator.uniform(-3, 3, n)).astype(np.float32),
        np.floor(generator.uniform(0, 4, n)).astype(np.float32),
        blend=blend,
    )
    camera = Camera(position=(0.5, 1.5, 9.0), target=(0.0, 0.5, 0.0), aspect=16 / 9)
    view, projection = camera.view(), camera.projection()
    view_proj = projection @ view
    rows = rp.pack_instances(batch, view)
    points = rp.point_sprite_rows(rows, view_proj, projection, 540)
    got_rows, got_points = _pack(batch, view, view_proj, projection, 540)
    np.testing.assert_array_equal(got_rows, rows)
    np.testing.assert_array_equal(got_points, points)
    assert 0 < points.sum() < n  # both kinds, and sprites outside the view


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
