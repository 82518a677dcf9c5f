"""The simulation: emission counts, closed-form forces, lifetimes, curves, collisions,
sub-emitters, determinism and seeking."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.particles.compiled import compile_effect, load_compiled
from game.particles.curves import Curve, Gradient
from game.particles.effect import Collision, Flipbook, OverLifetime, Render, SubEmitter, Turbulence, effect_from_dict
from game.particles.forces import curl_noise
from game.particles.player import EffectPlayer
from game.particles.simulation import DEFAULT_DT, ParticleSystem
from tests.game.particles.helpers import Burst, Effect, Forces, Range, Shape, emitter, run

DT = DEFAULT_DT
PRESETS = Path(__file__).resolve().parents[3] / "assets_src" / "particles"


def emitted(system: ParticleSystem) -> int:
    return int(system.instances["serial"].sum())


# ------------------------------------------------------------------ emission
def test_constant_rate_counts() -> None:
    system = run([emitter(rate=30.0)], 60)
    assert emitted(system) == 30 and system.count == 30
    system.step(60)
    assert emitted(system) == 60


def test_rate_curve_integral() -> None:
    ramp = emitter(looping=False)
    ramp.emission.rate = Curve([(0.0, 0.0), (1.0, 100.0)])  # 50 particles over the second
    system = run([ramp], 30)
    assert emitted(system) == 12  # integral to 0.5 s = 12.5
    system.step(90)
    assert emitted(system) == 50


def test_bursts_with_repeats_per_loop() -> None:
    system = run([emitter(bursts=[Burst(0.25, 5, 3, 0.1)])], 18)  # 0.3 s
    assert emitted(system) == 5
    system.step(12)  # 0.5 s
    assert emitted(system) == 15
    system.step(90)  # 2 s: two loops
    assert emitted(system) == 30


def test_burst_repeats_stop_at_the_loop_end() -> None:
    system = run([emitter(bursts=[Burst(0.8, 4, 5, 0.1)])], 60)  # fires at 0.8, 0.9 only
    assert emitted(system) == 8


def test_burst_at_time_zero_fires_on_the_first_step() -> None:
    system = run([emitter(bursts=[Burst(0.0, 7, 1, 0.1)], looping=False)], 1)
    assert system.count == 7


def test_max_particles_caps_live_count() -> None:
    system = run([emitter(rate=1000.0, max_particles=50)], 60)
    assert system.count == 50


def test_start_delay() -> None:
    e = emitter(rate=60.0)
    e.emission.start_delay = 0.5
    system = run([e], 30)
    assert emitted(system) == 0
    system.step(30)
    assert emitted(system) == 30


def test_non_looping_stops_and_retires() -> None:
    system = run([emitter(rate=60.0, duration=0.5, looping=False, lifetime=0.2)], 60)
    assert emitted(system) == 30
    system.step(30)
    assert system.count == 0 and system.active_instances == 0


def test_stop_ends_emission() -> None:
    system = ParticleSystem()
    handle = system.play(compile_effect(Effect("t", [emitter(rate=60.0, lifetime=0.25)])))
    system.step(30)
    system.stop(handle)
    before = emitted(system)
    system.step(30)
    assert emitted(system) == before and system.count == 0 and system.active_instances == 0


def test_prewarm_starts_full() -> None:
    e = emitter(rate=60.0, lifetime=0.5)
    e.emission.prewarm = True
    system = run([e], 0)
    assert 28 <= system.count <= 31
    ages = system.particles["age"]
    assert ages.max() <= 0.5 and ages.min() < 0.05


# ------------------------------------------------------------------ forces and motion
def test_gravity_gives_a_parabola() -> None:
    e = emitter(bursts=[Burst(0.0, 1, 1, 0.1)], speed=3.0, forces=Forces(gravity=(0.0, -9.81, 0.0)))
    e.start.direction = (1.0, 1.0, 0.0)
    system = run([e], 45)
    t = 45 * DT
    v0 = 3.0 / np.sqrt(2.0)
    expected = np.array([v0 * t, v0 * t - 0.5 * 9.81 * t * t, 0.0])
    np.testing.assert_allclose(system.particles["pos"][0], expected, atol=2e-5)
    np.testing.assert_allclose(system.particles["vel"][0], [v0, v0 - 9.81 * t, 0.0], atol=2e-5)


def test_drag_decays_exponentially() -> None:
    k = 2.0
    e = emitter(bursts=[Burst(0.0, 1, 1, 0.1)], speed=5.0, forces=Forces(drag=k))
    system = run([e], 60)
    t = 1.0
    np.testing.assert_allclose(system.particles["vel"][0, 1], 5.0 * np.exp(-k * t), rtol=1e-5)
    np.testing.assert_allclose(system.particles["pos"][0, 1], 5.0 * (1 - np.exp(-k * t)) / k, rtol=1e-5)


def test_drag_relaxes_to_the_wind_and_terminal_velocity() -> None:
    e = emitter(
        bursts=[Burst(0.0, 1, 1, 0.1)], forces=Forces(gravity=(0.0, -9.81, 0.0), drag=3.0, wind=(2.0, 0.0, 0.0))
    )
    system = run([e], 300)
    np.testing.assert_allclose(system.particles["vel"][0], [2.0, -9.81 / 3.0, 0.0], atol=1e-4)


def test_rotation_integrates_angular_velocity() -> None:
    e = emitter(bursts=[Burst(0.0, 1, 1, 0.1)])
    e.start.rotation, e.start.angular_velocity = Range.of(10.0), Range.of(90.0)
    system = run([e], 60)
    np.testing.assert_allclose(system.particles["rot"][0], np.radians(100.0), rtol=1e-5)


def test_speed_curve_scales_motion() -> None:
    e = emitter(bursts=[Burst(0.0, 1, 1, 0.1)], speed=1.0, lifetime=100.0)
    e.over_lifetime = OverLifetime(speed=Curve.constant(0.5))
    system = run([e], 60)
    np.testing.assert_allclose(system.particles["pos"][0, 1], 0.5, rtol=1e-5)


def test_curl_noise_is_divergence_free() -> None:
    rng = np.random.default_rng(1)
    p = rng.uniform(-3, 3, (200, 3)).astype(np.float64)
    f = np.full(200, 1.3)
    phase = rng.uniform(0, 6, (200, 6))
    h = 1e-4
    div = sum(
        (curl_noise(p + h * np.eye(3)[a], f, phase)[:, a] - curl_noise(p - h * np.eye(3)[a], f, phase)[:, a]) / (2 * h)
        for a in range(3)
    )
    assert np.abs(div).max() < 1e-5
    assert np.abs(curl_noise(p, f, phase)).mean() > 0.2


def test_turbulence_vortex_attractor_move_particles() -> None:
    base = dict(bursts=[Burst(0.0, 50, 1, 0.1)], shape=Shape("sphere", radius=1.0))
    still = run([emitter(**base)], 30).particles["pos"].copy()
    turb = emitter(**base, forces=Forces(turbulence=Turbulence(2.0, 1.0, 0.5)))
    assert np.abs(run([turb], 30).particles["pos"] - still).max() > 0.01
    from game.particles.effect import Attractor, Vortex

    attract = emitter(**base, forces=Forces(attractors=[Attractor((0, 0, 0), 5.0, 0.0)]))
    moved = run([attract], 30).particles["pos"]
    assert (np.linalg.norm(moved, axis=1) < np.linalg.norm(still, axis=1)).all()
    spin = emitter(**base, forces=Forces(vortex=Vortex((0, 1, 0), (0, 0, 0), 3.0)))
    p = run([spin], 30).particles
    tangential = np.cross([0, 1, 0], still)
    assert (np.einsum("ij,ij->i", p["vel"], tangential) > 0).mean() > 0.95


# ------------------------------------------------------------------ lifetimes, curves, output
def test_particles_die_at_their_lifetime() -> None:
    system = run([emitter(bursts=[Burst(0.0, 10, 1, 0.1)], lifetime=0.5, looping=False)], 29)
    assert system.count == 10
    system.step(2)
    assert system.count == 0


def test_lifetime_ranges_are_respected() -> None:
    e = emitter(bursts=[Burst(0.0, 500, 1, 0.1)])
    e.start.lifetime = Range(0.5, 2.0)
    life = run([e], 1).particles["life"]
    assert life.min() >= 0.5 and life.max() <= 2.0 and life.std() > 0.3


def test_gradient_and_size_curve_in_the_output() -> None:
    e = emitter(bursts=[Burst(0.0, 3, 1, 0.1)], lifetime=1.0)
    e.start.size = Range.of(2.0)
    e.start.color.min = e.start.color.max = (1.0, 1.0, 1.0, 0.5)
    e.over_lifetime = OverLifetime(
        color=Gradient([(0.0, (1, 0, 0, 1)), (1.0, (0, 0, 1, 1))]), size=Curve([(0.0, 1.0), (1.0, 0.0)])
    )
    system = run([e], 30)
    out = system.render_arrays()
    np.testing.assert_allclose(out["colors"], [[0.5, 0.0, 0.5, 0.5]] * 3, atol=0.005)
    np.testing.assert_allclose(out["sizes"], [1.0] * 3, atol=0.01)


def test_curve_and_gradient_evaluation() -> None:
    c = Curve([(0.0, 1.0), (0.5, 3.0), (1.0, 2.0)])
    np.testing.assert_allclose(c.evaluate([0.0, 0.25, 0.5, 0.75, 1.0, 2.0]), [1, 2, 3, 2.5, 2, 2])
    lut = c.lut()
    assert lut.dtype == np.float32 and lut.shape == (256,) and lut[0] == 1.0 and lut[-1] == 2.0
    g = Gradient([(0.2, (1, 0, 0, 1)), (0.6, (0, 1, 0, 0))])
    np.testing.assert_allclose(g.evaluate([0.0, 0.4, 1.0]), [[1, 0, 0, 1], [0.5, 0.5, 0, 0.5], [0, 1, 0, 0]])
    assert g.lut().shape == (256, 4)


def test_flipbook_frames() -> None:
    by_life = emitter(bursts=[Burst(0.0, 1, 1, 0.1)], lifetime=1.0, flipbook=Flipbook(2, 2, "lifetime"))
    assert run([by_life], 18).render_arrays()["frames"][0] == 1  # 0.3 s of 1 s, 4 frames
    by_fps = emitter(bursts=[Burst(0.0, 1, 1, 0.1)], lifetime=10.0, flipbook=Flipbook(2, 2, "fps", 10.0))
    assert run([by_fps], 33).render_arrays()["frames"][0] == 1  # 0.55 s at 10 fps -> 5 % 4


def test_render_batches_sorting_and_fields() -> None:
    e = emitter(
        bursts=[Burst(0.0, 40, 1, 0.1)],
        speed=2.0,
        shape=Shape("sphere", 1.0),
        render=Render(texture="t.png", blend="alpha", sort="distance"),
    )
    e.start.spread = 180.0
    system = run([e, emitter(name="other", bursts=[Burst(0.0, 5, 1, 0.1)])], 20)
    batches = system.render_batches(camera_position=(0.0, 0.0, 10.0))
    assert [b.emitter for b in batches] == ["e", "other"]
    b = batches[0]
    assert b.blend == "alpha" and b.texture == "t.png" and b.positions.dtype == np.float32
    d = np.linalg.norm(b.positions - [0, 0, 10], axis=1)
    assert (np.diff(d) <= 1e-6).all()  # far to near
    for name in ("sizes", "rotations", "frames"):
        assert getattr(b, name).shape == (40,) and getattr(b, name).dtype == np.float32
    assert b.colors.shape == (40, 4)


# ------------------------------------------------------------------ shapes
def _spawn(shape: Shape, direction=(0.0, 1.0, 0.0), n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    e = emitter(bursts=[Burst(0.0, n, 1, 0.1)], speed=1.0, shape=shape)
    e.start.direction = direction
    system = run([e], 1)
    vel = system.particles["vel"].copy()
    return system.particles["pos"] - vel * DT, vel


@pytest.mark.parametrize("surface", [False, True])
def test_sphere_and_hemisphere(surface: bool) -> None:
    emit_from = "surface" if surface else "volume"
    pos, vel = _spawn(Shape("sphere", radius=2.0, emit_from=emit_from))
    r = np.linalg.norm(pos, axis=1)
    assert r.max() <= 2.0 + 1e-4
    if surface:
        np.testing.assert_allclose(r, 2.0, atol=1e-4)
    else:
        assert r.min() < 1.5
    np.testing.assert_allclose(np.einsum("ij,ij->i", vel, pos) / r, 1.0, atol=1e-4)  # outward
    pos, _ = _spawn(Shape("hemisphere", radius=1.0, emit_from=emit_from))
    assert pos[:, 1].min() >= -1e-6


def test_box_cone_circle_edge() -> None:
    pos, _ = _spawn(Shape("box", size=(2.0, 1.0, 4.0)))
    assert (np.abs(pos) <= np.array([1.0, 0.5, 2.0]) + 1e-5).all()
    pos, _ = _spawn(Shape("box", size=(2.0, 1.0, 4.0), emit_from="surface"))
    on_face = np.isclose(np.abs(pos), [1.0, 0.5, 2.0], atol=1e-5).any(axis=1)
    assert on_face.all()
    _, vel = _spawn(Shape("cone", radius=0.5, angle=30.0))
    angle = np.degrees(np.arccos(np.clip(vel[:, 1], -1, 1)))
    assert angle.max() <= 30.0 + 1e-3 and angle.max() > 20.0
    pos, vel = _spawn(Shape("circle", radius=1.0, emit_from="surface"), direction=(0.0, 0.0, 1.0))
    np.testing.assert_allclose(np.linalg.norm(pos[:, :2], axis=1), 1.0, atol=1e-5)  # a ring in the XY plane
    assert np.abs(pos[:, 2]).max() < 1e-5
    pos, _ = _spawn(Shape("edge", length=3.0))
    assert np.abs(pos[:, 0]).max() <= 1.5 and np.abs(pos[:, 1:]).max() < 1e-6


def test_direction_and_spread() -> None:
    e = emitter(bursts=[Burst(0.0, 500, 1, 0.1)], speed=1.0)
    e.start.direction, e.start.spread = (1.0, 0.0, 0.0), 20.0
    vel = run([e], 1).particles["vel"]
    angle = np.degrees(np.arccos(np.clip(vel[:, 0], -1, 1)))
    assert angle.max() <= 20.0 + 1e-3 and angle.max() > 15.0


# ------------------------------------------------------------------ collisions and sub-emitters
def test_floor_bounce_keeps_particles_above_the_floor() -> None:
    e = emitter(
        bursts=[Burst(0.0, 20, 1, 0.1)],
        speed=3.0,
        shape=Shape("sphere", 0.2),
        looping=False,
        forces=Forces(gravity=(0.0, -9.81, 0.0)),
        collision=Collision(True, False, 0.0, True, 0.0, 0.5),
    )
    e.start.spread = 60.0
    system = ParticleSystem()
    system.play(compile_effect(Effect("t", [e])), (0.0, 1.0, 0.0))
    low = []
    for _ in range(120):
        system.step()
        low.append(system.particles["pos"][:, 1].min())
    assert min(low) >= -1e-5
    assert system.count == 20


def test_play_plane_and_kill() -> None:
    e = emitter(bursts=[Burst(0.0, 10, 1, 0.1)], speed=2.0, collision=Collision(True, True, 0.0, False))
    e.start.direction = (0.0, 0.0, -1.0)
    system = ParticleSystem()
    system.play(compile_effect(Effect("t", [e])), (0.0, 1.0, 0.5))
    system.step(60)
    assert system.particles["pos"][:, 2].min() >= 0.0 and (system.particles["vel"][:, 2] > 0).all()
    e.collision.kill = True
    system = ParticleSystem()
    system.play(compile_effect(Effect("t", [e])), (0.0, 1.0, 0.5))
    system.step(30)
    assert system.count == 0


def test_sub_emitters_fire_on_death_birth_and_collision() -> None:
    child = emitter(name="child", bursts=[Burst(0.0, 3, 1, 0.1)], looping=False, duration=0.1)
    parent = emitter(
        name="parent",
        bursts=[Burst(0.0, 5, 1, 0.1)],
        lifetime=0.5,
        looping=False,
        children=[SubEmitter("death", child)],
    )
    system = run([parent], 60)
    tm = system.particles["tmpl"]
    assert (tm == 1).sum() == 15 and (tm == 0).sum() == 0
    born = emitter(name="trail", bursts=[Burst(0.0, 1, 1, 0.1)], looping=False, duration=0.1)
    parent = emitter(name="parent", bursts=[Burst(0.0, 4, 1, 0.1)], looping=False, children=[SubEmitter("birth", born)])
    assert (run([parent], 3).particles["tmpl"] == 1).sum() == 4
    hit = emitter(name="hit", bursts=[Burst(0.0, 2, 1, 0.1)], looping=False, duration=0.1)
    faller = emitter(
        name="faller",
        bursts=[Burst(0.0, 3, 1, 0.1)],
        looping=False,
        forces=Forces(gravity=(0.0, -9.81, 0.0)),
        collision=Collision(True, False, 0.0, True, 0.0, kill=True),
        children=[SubEmitter("collision", hit)],
    )
    system = ParticleSystem()
    system.play(compile_effect(Effect("t", [faller])), (0.0, 0.5, 0.0))
    system.step(60)
    tm = system.particles["tmpl"]
    assert (tm == 0).sum() == 0 and (tm == 1).sum() == 6
    assert np.abs(system.particles["pos"][:, 1]).max() < 0.2  # children start where parents hit


def test_local_space_follows_the_effect() -> None:
    e = emitter(bursts=[Burst(0.0, 5, 1, 0.1)], render=Render(space="local"))
    system = ParticleSystem()
    handle = system.play(compile_effect(Effect("t", [e])), (1.0, 0.0, 0.0))
    system.step(2)
    np.testing.assert_allclose(system.render_arrays()["positions"], [[1.0, 0.0, 0.0]] * 5)
    system.move(handle, (4.0, 2.0, 0.0))
    system.step()
    np.testing.assert_allclose(system.render_arrays()["positions"], [[4.0, 2.0, 0.0]] * 5)


# ------------------------------------------------------------------ determinism and seeking
def _state(system: ParticleSystem) -> dict[str, np.ndarray]:
    return system.particles.snapshot()


def _assert_same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for name in a:
        assert a[name].tobytes() == b[name].tobytes(), name


@pytest.mark.parametrize("name", ["explosion", "fire", "sparks"])
def test_same_effect_and_seed_give_identical_particles(name: str) -> None:
    compiled = load_compiled(PRESETS / f"{name}.particle.json")
    runs = []
    for _ in range(2):
        system = ParticleSystem()
        system.play(compiled, (0.0, 1.0, 0.0), seed=42)
        system.step(50)
        runs.append(_state(system))
    _assert_same(*runs)
    other = ParticleSystem()
    other.play(compiled, (0.0, 1.0, 0.0), seed=43)
    other.step(50)
    assert _state(other)["pos"].tobytes() != runs[0]["pos"].tobytes()


def test_an_emitter_is_unaffected_by_what_else_plays() -> None:
    a = emitter(name="a", rate=50.0, shape=Shape("sphere", 1.0), speed=1.0, forces=Forces(gravity=(0, -1, 0)))
    a.seed = 9
    alone = run([a], 40)
    b = emitter(name="b", rate=80.0, shape=Shape("box"))
    system = ParticleSystem()
    system.play(compile_effect(Effect("other", [b])), seed=5)
    system.play(compile_effect(Effect("t", [a])))
    system.step(40)
    p = system.particles
    mine = p["tmpl"] == 1
    order = np.argsort(p["serial"][mine])
    np.testing.assert_array_equal(p["pos"][mine][order], alone.particles["pos"][np.argsort(alone.particles["serial"])])


@pytest.mark.parametrize("name", ["explosion", "fire", "steam"])
def test_seek_equals_stepping(name: str) -> None:
    compiled = load_compiled(PRESETS / f"{name}.particle.json")
    player = EffectPlayer(compiled, seed=3, position=(0.0, 1.0, 0.0), snapshot_every=20)
    for t in (1.3, 0.4, 2.0, 0.0, 0.9, 0.95):
        player.seek(t)
        fresh = ParticleSystem()
        fresh.play(compiled, (0.0, 1.0, 0.0), 3)
        fresh.step(int(round(t / DT)))
        _assert_same(_state(player.system), _state(fresh))
        assert player.step_index == fresh.step_index


def test_effects_from_dict_compile_and_play_everything() -> None:
    doc = {
        "version": 1,
        "emitters": [{"name": "x", "emission": {"rate": 100}, "shape": {"type": "cone"}, "start": {"spread": 30}}],
    }
    system = ParticleSystem()
    system.play(compile_effect(effect_from_dict(doc)))
    system.step(10)
    assert system.count > 0 and np.isfinite(system.particles["pos"]).all()
