"""Particle simulation benchmarks, each against a baseline run in the same process.

1. 100k particles: one emitter kept at 100k live particles (gravity, drag, a colour
   gradient, a size curve); ms per step (the update) and per step plus render output
   (colours, sizes, frames). Baseline: a plain numpy update of the same work written
   the obvious way (euler integration, respawn by mask, np.interp per channel).
2. The same 100k with collision on (floor and play plane, bouncing): the cost of the
   collision test, which touches every particle each step.
3. 1000 emitters x 10 particles: ms per step of the shared pool.

    .venv/bin/python -m bench.bench_particles
"""

from __future__ import annotations

import time

import numpy as np

from game.particles.compiled import compile_effect
from game.particles.curves import Curve, Gradient
from game.particles.effect import Collision, Effect, Emission, Emitter, Forces, OverLifetime, Range, Shape, Start
from game.particles.simulation import ParticleSystem

DT = 1.0 / 60.0
GRADIENT = Gradient([(0.0, (1.0, 0.9, 0.5, 0.0)), (0.2, (1.0, 0.6, 0.2, 1.0)), (1.0, (0.3, 0.1, 0.0, 0.0))])
SIZE = Curve([(0.0, 0.5), (0.3, 1.0), (1.0, 0.2)])


def _best(fn, repeats: int, inner: int) -> float:
    """Best-of-``repeats`` mean seconds per call over ``inner`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        best = min(best, (time.perf_counter() - t0) / inner)
    return best


def plain_numpy_update(n: int) -> float:
    """Seconds per step of the straightforward numpy update of ``n`` particles."""
    rng = np.random.default_rng(0)
    pos = np.zeros((n, 3), np.float32)
    vel = rng.normal(0, 1, (n, 3)).astype(np.float32)
    age = rng.uniform(0, 2, n).astype(np.float32)
    life = np.full(n, 2.0, np.float32)
    g = np.array([0, -9.81, 0], np.float32)
    ts = np.array([s[0] for s in GRADIENT.stops])
    cs = np.array([s[1] for s in GRADIENT.stops])
    sk = np.array([k[0] for k in SIZE.keys])
    sv = np.array([k[1] for k in SIZE.keys])

    def step() -> None:
        nonlocal pos, vel, age
        vel += g * DT
        vel *= 1.0 - 0.5 * DT
        pos += vel * DT
        age += DT
        dead = age >= life
        k = int(dead.sum())
        if k:
            pos[dead] = 0.0
            vel[dead] = rng.normal(0, 1, (k, 3)).astype(np.float32)
            age[dead] = 0.0
        t = age / life
        colour = np.stack([np.interp(t, ts, cs[:, c]) for c in range(4)], axis=1)
        size = np.interp(t, sk, sv) * 0.2
        assert colour.shape == (n, 4) and size.shape == (n,)

    return _best(step, 5, 20)


def _emitter(
    name: str, rate: float, lifetime: float, max_particles: int, seed: int, collision: bool = False
) -> Emitter:
    return Emitter(
        name=name,
        seed=seed,
        collision=Collision(enabled=collision, floor_height=-0.5, bounce=0.4, friction=0.2),
        emission=Emission(rate=Curve.constant(rate), duration=1.0, looping=True, max_particles=max_particles),
        shape=Shape(type="sphere", radius=0.5),
        start=Start(lifetime=Range.of(lifetime), speed=Range(1.0, 2.0), spread=30.0, size=Range.of(0.2)),
        forces=Forces(gravity=(0.0, -9.81, 0.0), drag=0.5),
        over_lifetime=OverLifetime(color=GRADIENT, size=SIZE),
    )


def pool_100k(collision: bool = False) -> dict[str, float]:
    effect = Effect("bench", [_emitter("big", 60_000.0, 2.0, 101_000, 1, collision)])
    system = ParticleSystem(DT, capacity=110_000)
    system.play(compile_effect(effect))
    for _ in range(130):  # fill to the steady state
        system.step()
    count = system.count
    update = _best(system.step, 5, 20)
    full = _best(lambda: (system.step(), system.render_arrays()), 5, 20)
    return {"particles": count, "update_ms": update * 1e3, "update_output_ms": full * 1e3}


def many_emitters(n_emitters: int = 1000, per: int = 10) -> dict[str, float]:
    # capped at per + 1, one dies each step: per live particles after a step
    effect = Effect("small", [_emitter("small", per + 1.0, 1.0, per + 1, 2)])
    compiled = compile_effect(effect)
    system = ParticleSystem(DT, capacity=n_emitters * per + 64)
    for i in range(n_emitters):
        system.play(compiled, position=(i % 40, 0.0, i // 40), seed=i)
    for _ in range(90):
        system.step()
    count = system.count
    step = _best(system.step, 5, 20)
    full = _best(lambda: (system.step(), system.render_arrays()), 5, 20)
    return {
        "emitters": system.active_instances,
        "particles": count,
        "step_ms": step * 1e3,
        "step_output_ms": full * 1e3,
    }


def run() -> dict:
    """All figures as a dict (the CI and the notes read these)."""
    big = pool_100k()
    colliding = pool_100k(collision=True)
    n = int(big["particles"])
    plain = plain_numpy_update(n)
    small = many_emitters()
    return {
        "pool_100k": big,
        "plain_numpy": {"particles": n, "update_ms": plain * 1e3, "updates_per_s": n / plain},
        "pool_updates_per_s": n / (big["update_output_ms"] / 1e3),
        "speedup_vs_plain": plain * 1e3 / big["update_output_ms"],
        "emitters_1000x10": small,
        "pool_100k_collision": colliding,
    }


def main() -> None:
    r = run()
    big, plain, small = r["pool_100k"], r["plain_numpy"], r["emitters_1000x10"]
    rows = [
        (
            "plain numpy update (baseline)",
            f"{plain['particles']:,}",
            f"{plain['update_ms']:.2f} ms",
            f"{plain['updates_per_s'] / 1e6:.1f} M/s",
        ),
        (
            "pool step",
            f"{big['particles']:,}",
            f"{big['update_ms']:.2f} ms",
            f"{big['particles'] / big['update_ms'] / 1e3:.1f} M/s",
        ),
        (
            "pool step + render output",
            f"{big['particles']:,}",
            f"{big['update_output_ms']:.2f} ms",
            f"{r['pool_updates_per_s'] / 1e6:.1f} M/s  ({r['speedup_vs_plain']:.2f}x baseline; target <= 5 ms)",
        ),
        (
            "pool step, collision on",
            f"{r['pool_100k_collision']['particles']:,}",
            f"{r['pool_100k_collision']['update_ms']:.2f} ms",
            "",
        ),
        ("1000 emitters x 10: step", f"{small['particles']:,}", f"{small['step_ms']:.2f} ms", "target <= 2 ms"),
        ("1000 emitters x 10: step + output", f"{small['particles']:,}", f"{small['step_output_ms']:.2f} ms", ""),
    ]
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    for row in rows:
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=False)))


if __name__ == "__main__":
    main()
