"""Game benchmarks (issues 7 and 14), measured beside their baselines in one run.

- level load from packs: ``load_level`` + building the world (target <= 200 ms), beside
  the level pack open alone;
- cold start: process start to the first rendered level frame, today's ``game/`` and the
  baseline's (``game/`` of BASELINE_REF, from git) alternately (target: not slower);
- a frame of level 1 with 1, 10 and 50 guards and 5k live particles at 1280x720: the
  main thread's CPU milliseconds for the update (world + particles + camera) plus render
  submission (draw items, animation, the renderer's Python; GL calls left out), today vs
  the baseline (target <= 8 ms with 50 guards). Each in a fresh process
  (``bench/game_probe.py``).
- the windowed game's frame rate at 960x540 (issue 17 item 16: >= 20 frames/s on a
  software renderer), the low quality tier beside full quality in the same run, each
  played the way the window plays: fixed 60 Hz steps for the time that passed, one
  drawn frame with the HUD and the stats line, presented to a window-sized framebuffer.

    python -m bench game
    python -m bench.bench_game --guards 1 50 --particles 5000
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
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


# main just before issue 14's animation work was merged: the same layout and pack formats,
# the numpy animation code (869aa92, where the work began, reads packs of an older format)
BASELINE_REF = os.environ.get("SWEETWATER_BENCH_BASELINE", "d3bb7e9")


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


def baseline_tree() -> Path | None:
    """``game/`` and ``shaders/`` as of BASELINE_REF, unpacked into a temporary folder (None
    without git)."""
    out = Path(tempfile.mkdtemp(prefix="sweetwater-baseline-"))
    try:
        archive = subprocess.run(
            ["git", "-C", str(REPO), "archive", BASELINE_REF, "game", "shaders"], capture_output=True, check=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(out)], input=archive, check=True)
    except (OSError, subprocess.CalledProcessError):
        shutil.rmtree(out, ignore_errors=True)
        return None
    return out


def probe(tree: Path, *args: object, timeout: float = 600) -> str:
    """Run bench.game_probe with ``game`` imported from ``tree``; its stdout."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree), str(REPO)]), "SWEETWATER_AUDIO": "silent"}
    with tempfile.TemporaryDirectory() as cwd:  # not the repository: -m puts the cwd first on sys.path
        done = subprocess.run(
            [sys.executable, "-m", "bench.game_probe", *map(str, args)],
            env=env,
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    if done.returncode != 0:
        raise RuntimeError(f"game_probe {args} failed: {done.stderr[-800:]}")
    return done.stdout


def bench_frame(figures: dict, assets: Path, trees: dict[str, Path], guards: tuple[int, ...], particles: int) -> None:
    """Main-thread CPU per frame (update + render submission), today vs the baseline."""
    for count in guards:
        cpu = {}
        for name, tree in trees.items():
            result = json.loads(probe(tree, "frame", assets, count, particles).strip().splitlines()[-1])
            cpu[name] = result["cpu_ms"]
            tag = f"frame_{result['guards']}_guards_{result['particles']}_particles"
            target = " (target <= 8)" if count >= 50 and name == "today" else ""
            figures[f"{tag}: {name} cpu ms{target}"] = result["cpu_ms"]
            figures[f"{tag}: {name} update / submit ms"] = f"{result['update_ms']:.2f} / {result['submit_ms']:.2f}"
        if "baseline" in cpu:
            figures[f"{tag}: baseline / today"] = cpu["baseline"] / cpu["today"]


def bench_cold_start(figures: dict, assets: Path, trees: dict[str, Path], repeats: int = 5) -> None:
    """From the game's first import to its first level frame finished (the interpreter's own
    start is the same for both trees), best of ``repeats``, the trees alternating: wall
    time, and the process's CPU time (the steadier figure on a shared machine)."""
    best: dict[str, float] = {}
    cpu: dict[str, float] = {}
    ready = []
    for _ in range(repeats):
        for name, tree in trees.items():
            lines = dict(line.split(" ", 1) for line in probe(tree, "coldstart", assets).strip().splitlines())
            best[name] = min(best.get(name, float("inf")), float(lines["first_frame"].split()[0]))
            cpu[name] = min(cpu.get(name, float("inf")), float(lines["first_frame_cpu"]))
            if "jit_ready" in lines:
                ready.append(float(lines["jit_ready"].split()[0]))
    figures["cold_start_to_first_frame_s: today (target <= baseline)"] = best["today"]
    if "baseline" in best:
        figures["cold_start_to_first_frame_s: baseline"] = best["baseline"]
        figures["cold_start: today / baseline"] = best["today"] / best["baseline"]
    figures["cold_start_to_first_frame_cpu_s: today (all the process's threads)"] = cpu["today"]
    if "baseline" in cpu:
        figures["cold_start_to_first_frame_cpu_s: baseline"] = cpu["baseline"]
        figures["cold_start cpu: today / baseline (target <= 1)"] = cpu["today"] / cpu["baseline"]
    if ready:
        figures["cold_start: kernels loaded after the first frame s (numpy until then)"] = min(ready)


def run(guards: tuple[int, ...] = (1, 10, 50), particles: int = 5000) -> dict:
    from game.anim.model import load_model

    assets = _assets()
    models = {n: load_model(assets / "models" / f"{n}.swpak") for n in ("soldier", "guard")}
    figures: dict = {}
    bench_load(figures, assets, models)
    baseline = baseline_tree()
    trees = {"today": REPO} if baseline is None else {"today": REPO, "baseline": baseline}
    if baseline is None:
        figures["baseline"] = f"skipped: no git checkout with {BASELINE_REF}"
    else:
        figures["baseline"] = f"game/ of {BASELINE_REF}"
    try:
        bench_cold_start(figures, assets, trees)
        bench_frame(figures, assets, trees, guards, particles)
        bench_window_quality(figures, assets)
    except Exception as exc:  # no EGL here: the load figures still stand
        figures["frame"] = f"skipped: {exc}"
    finally:
        if baseline is not None:
            shutil.rmtree(baseline, ignore_errors=True)
    return figures


def main(argv: list[str] | None = None) -> None:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m bench.bench_game", description=__doc__.splitlines()[0])
    parser.add_argument("--guards", type=int, nargs="+", default=[1, 10, 50], help="guard counts to measure")
    parser.add_argument("--particles", type=int, default=5000, help="live particles to reach")
    args = parser.parse_args(argv)
    for key, value in run(tuple(args.guards), args.particles).items():
        print(f"{key:<72} {value:,.4g}" if isinstance(value, float) else f"{key:<72} {value}")


if __name__ == "__main__":
    main()
