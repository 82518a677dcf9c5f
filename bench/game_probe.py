"""Measurements of the game run in a fresh process, so that bench_game can run the same
code against today's tree and a baseline tree (``PYTHONPATH=<tree>``) in one run.

    python -m bench.game_probe coldstart ASSETS     -> prints "first_frame <seconds>" ..., "first_frame_cpu <s>"
    python -m bench.game_probe frame ASSETS GUARDS PARTICLES -> prints one JSON line

Uses only APIs that the baseline (bench_game.BASELINE_REF) already had.
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from pathlib import Path


def coldstart(assets: Path) -> None:
    """The game's start to its first rendered level frame (what ``sweetwater --level``
    does): imports, GL context, session, level, one step, one frame, finished."""
    t0 = time.perf_counter()
    c0 = time.process_time()
    from game.app.session import Session
    from game.engine.events import PlayerInput
    from game.render.context import RenderTarget, create_headless_context

    t1 = time.perf_counter()
    ctx = create_headless_context()
    session = Session(ctx, assets, 1, "title")
    session.flow.start_level("cellblock")
    t2 = time.perf_counter()
    session.step(PlayerInput())
    target = RenderTarget(ctx, (1280, 720))
    session.render(target, 1.0)
    ctx.finish()
    t3 = time.perf_counter()
    cpu = time.process_time() - c0  # all of this process's threads (llvmpipe's too): immune to other processes
    print(f"first_frame {t3 - t0:.4f} imports {t1 - t0:.4f} load {t2 - t1:.4f} frame {t3 - t2:.4f}", flush=True)
    print(f"first_frame_cpu {cpu:.4f}", flush=True)
    try:  # today's tree: the game starts loading the kernels with its second frame
        from game.anim import jit

        session.render(target, 1.0)
        jit.wait_loaded(120)
        print(f"jit_ready {time.perf_counter() - t3:.4f} {jit.stats.get('outcome', '?')}", flush=True)
    except ImportError:
        pass
    os._exit(0)  # the teardown is not part of a start


def frame(assets: Path, guards: int, particles: int, frames: int = 8) -> None:
    """CPU milliseconds of the main thread per frame of level 1 with ``guards`` guards and
    about ``particles`` live particles: world + view update, then render submission
    (draw items, animation, the renderer's Python) less the time inside GL calls."""
    from game.anim.model import load_model
    from game.assets.level import load_level
    from game.engine.events import PlayerInput
    from game.gameplay.entities import Guard
    from game.gameplay.view import GameView
    from game.gameplay.world import GameWorld
    from game.render.context import RenderTarget, create_headless_context

    try:
        from game.anim import jit

        jit.kernels(wait=True)  # loaded before timing (the game loads it after its first frame)
    except ImportError:
        pass
    models = {n: load_model(assets / "models" / f"{n}.swpak") for n in ("soldier", "guard")}
    ctx = create_headless_context()
    world = GameWorld(load_level(assets / "levels" / "cellblock.swpak"), models, level_name="cellblock")
    world.player.body.teleport(12.0, 0.02)
    world.intro_done = True
    present = len(world.of_kind(Guard))
    for k in range(max(0, guards - present)):  # on the ground floor, 1.2 m apart, x 5..59
        world.add(Guard(world, f"Bench_Guard_{k}", 5.0 + 1.2 * (k % 46), 0.02, {"patrol": 0.8}))
    for guard in world.of_kind(Guard):
        guard.sees_player = lambda: False  # no shooting: keep the scene the same each frame
    view = GameView(ctx, world, assets)
    k = 0
    for _ in range(240):  # fire, smoke and steam until the particles live
        if view.particles.count < particles and k < 400:
            view.play_effect(("fire", "smoke", "steam")[k % 3], (4.0 + (k % 40) * 0.4, 0.2, -1.0))
            k += 1
        world.step(PlayerInput())
        view.step(1 / 60)
    target = RenderTarget(ctx, (1280, 720))
    view.render(target, 1.0)
    ctx.finish()
    update, submit, live = [], [], []
    for _ in range(frames):
        t0 = time.thread_time()
        world.step(PlayerInput())
        view.step(1 / 60)
        t1 = time.thread_time()
        stats = view.render(target, 1.0)
        t2 = time.thread_time()
        ctx.finish()
        update.append((t1 - t0) * 1e3)
        submit.append((t2 - t1) * 1e3 - stats.driver_ms)
        live.append(stats.particles)
    med = statistics.median
    result = {
        "guards": len(world.of_kind(Guard)),
        "particles": int(med(live)),
        "update_ms": med(update),
        "submit_ms": med(submit),
        "cpu_ms": med([u + s for u, s in zip(update, submit, strict=True)]),
    }
    print(json.dumps(result), flush=True)
    os._exit(0)


if __name__ == "__main__":
    mode, assets = sys.argv[1], Path(sys.argv[2])
    if mode == "coldstart":
        coldstart(assets)
    else:
        frame(assets, int(sys.argv[3]), int(sys.argv[4]))
