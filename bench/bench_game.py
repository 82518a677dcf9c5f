"""Game benchmarks (issue 7's targets), measured beside their baselines in one run.

- level load from packs: ``load_level`` + building the world (target <= 200 ms), beside
  the level pack open alone;
- a frame of level 1 with 10 guards and 5k live particles at 1280x720: CPU milliseconds
  for the update (world + particles + camera) plus render submission in Python (target
  <= 8 ms), beside the total frame time on this machine's rasterizer (llvmpipe here);
- the windowed game's frame rate at 960x540 (issue 17 item 16: >= 20 frames/s on a
  software renderer), the low quality tier beside full quality in the same run, each
  played the way the window plays: fixed 60 Hz steps for the time that passed, one
  drawn frame with the HUD and the stats line, presented to a window-sized framebuffer.

    .venv/bin/python -m bench game
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _assets() -> Path:
    built = REPO / "build" / "assets"
    if (built / "levels" / "cellblock.swpak").exists():
        return built
    from tools.asset_compiler.build import build

    out = Path(tempfile.mkdtemp()) / "assets"
    build(REPO / "assets_src", out, jobs=2)
    return out


def bench_load(figures: dict, assets: Path, models: dict) -> None:
    from game.assets.level import load_level
    from game.gameplay.world import GameWorld

    pack_times, world_times = [], []
    for _ in range(5):
        t0 = time.perf_counter()
        level = load_level(assets / "levels" / "cellblock.swpak")
        t1 = time.perf_counter()
        GameWorld(level, models, level_name="cellblock")
        t2 = time.perf_counter()
        pack_times.append(t1 - t0)
        world_times.append(t2 - t0)
    figures["level_pack_open_ms"] = min(pack_times) * 1e3
    figures["level_load_with_world_ms (target <= 200)"] = min(world_times) * 1e3


def bench_frame(figures: dict, assets: Path, models: dict) -> None:
    from game.assets.level import load_level
    from game.engine.events import PlayerInput
    from game.gameplay.entities import Guard
    from game.gameplay.hud import HudOverlay
    from game.gameplay.view import GameView
    from game.gameplay.world import GameWorld
    from game.render.context import RenderTarget, create_headless_context

    ctx = create_headless_context()
    world = GameWorld(load_level(assets / "levels" / "cellblock.swpak"), models, level_name="cellblock")
    world.player.body.teleport(12.0, 0.02)
    world.intro_done = True
    present = len(world.of_kind(Guard))
    for k in range(10 - present):  # ten guards, on the corridor floor around the player
        world.add(Guard(world, f"Bench_Guard_{k}", 6.5 + 1.6 * k, 0.02, {"patrol": 2.0}))
    for guard in world.of_kind(Guard):
        guard.sees_player = lambda: False  # no shooting: keep the scene the same each frame
    view = GameView(ctx, world, assets)
    k = 0
    for _ in range(240):  # fire, smoke and steam until 5k particles live
        if view.particles.count < 5000 and k < 400:
            view.play_effect(("fire", "smoke", "steam")[k % 3], (4.0 + (k % 40) * 0.4, 0.2, -1.0))
            k += 1
        world.step(PlayerInput())
        view.step(1 / 60)
    target = RenderTarget(ctx, (1280, 720))
    hud = HudOverlay(ctx)
    from game.gameplay.hud import HudState

    update_ms, python_ms, submit_ms, total_ms, particles, guards = [], [], [], [], [], []
    for frame in range(8):
        t0 = time.perf_counter()
        world.step(PlayerInput())
        view.step(1 / 60)
        t1 = time.perf_counter()
        stats = view.render(target, 1.0)
        hud.update(HudState(health=100, loaded=frame), target.size)
        hud.composite(target, view.renderer.library)
        t2 = time.perf_counter()
        ctx.finish()
        t3 = time.perf_counter()
        update_ms.append((t1 - t0) * 1e3)
        python_ms.append(stats.python_ms)
        submit_ms.append((t2 - t1) * 1e3)
        total_ms.append((t3 - t0) * 1e3)
        particles.append(stats.particles)
        guards.append(len(world.of_kind(Guard)))
    med = statistics.median
    figures["frame_guards"] = guards[-1]
    figures["frame_live_particles"] = int(med(particles))
    figures["frame_update_ms (world + particles + camera)"] = med(update_ms)
    figures["frame_render_submit_python_ms"] = med(python_ms)
    figures["frame_cpu_update_plus_submit_ms (target <= 8)"] = med(update_ms) + med(python_ms)
    figures["frame_render_call_wall_ms (incl. llvmpipe work on this thread)"] = med(submit_ms)
    figures["frame_total_ms_on_" + ctx.info.get("GL_RENDERER", "?").split(" ")[0]] = med(total_ms)


def bench_window_quality(figures: dict, assets: Path, seconds: float = 6.0) -> None:
    """Frames a second at 960x540, full quality and the low tier (game/render/quality.py)."""
    import os

    from game.app.session import Session
    from game.engine.events import PlayerInput
    from game.physics.world import STEP
    from game.render.context import RenderTarget, create_headless_context
    from game.render.present import ScaledOutput
    from game.render.quality import TIERS

    ctx = create_headless_context()
    size = (960, 540)
    window = ctx.framebuffer([ctx.texture(size, 4)])  # stands in for the window's framebuffer
    renderer = ctx.info.get("GL_RENDERER", "?").split(" ")[0]
    rates = {}
    for name in ("full", "low"):
        quality = TIERS[name]
        session = Session(ctx, assets, 1, "title", quality=quality)
        session.show_stats = True
        session.flow.start_level("cellblock")
        for _ in range(150):  # past the intro: the cell door blast, its fire and smoke
            session.step(PlayerInput())
        render_size = quality.render_size(size)
        target = RenderTarget(ctx, render_size)
        output = ScaledOutput(ctx, size) if render_size != size else None
        frames, accumulator, t_start, cpu_start = 0, 0.0, None, None
        last = time.perf_counter()
        while True:
            now = time.perf_counter()
            accumulator = min(accumulator + now - last, 5 * STEP)  # the window's loop (game/app/window.py)
            last = now
            while accumulator >= STEP:
                session.step(PlayerInput())
                accumulator -= STEP
            session.render(target, accumulator / STEP, output=output)
            (output or target).present(window)
            ctx.finish()
            frames += 1
            if t_start is None and frames == 3:  # warmed up: programs compiled, textures uploaded
                t_start, cpu_start, frames = time.perf_counter(), os.times(), 0
            elif t_start is not None and time.perf_counter() - t_start >= seconds and frames >= 3:
                break
        wall = time.perf_counter() - t_start
        cpu = os.times()
        cpu_s = (cpu.user + cpu.system) - (cpu_start.user + cpu_start.system)
        rates[name] = frames / wall
        figures[f"window_960x540_{name}_fps_on_{renderer}"] = frames / wall
        figures[f"window_960x540_{name}_cpu_ms_per_frame (all threads)"] = cpu_s / frames * 1e3
        figures[f"window_960x540_{name}_3d_pixels"] = f"{render_size[0]}x{render_size[1]}"
        target.release()
        if output is not None:
            output.release()
    figures["window_960x540_low_vs_full_speedup"] = rates["low"] / rates["full"]
    figures["window_960x540_low_fps (target >= 20)"] = rates["low"]
    figures["load_average_1min (2 cores here: above 2 the numbers are shared)"] = os.getloadavg()[0]


def run() -> dict:
    from game.anim.model import load_model

    assets = _assets()
    models = {n: load_model(assets / "models" / f"{n}.swpak") for n in ("soldier", "guard")}
    figures: dict = {}
    bench_load(figures, assets, models)
    try:
        bench_frame(figures, assets, models)
        bench_window_quality(figures, assets)
    except Exception as exc:  # no EGL here: the load figures still stand
        figures["frame"] = f"skipped: {exc}"
    return figures


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key:<64} {value:,.4g}" if isinstance(value, float) else f"{key:<64} {value}")
