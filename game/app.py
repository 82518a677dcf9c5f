"""``sweetwater``: the application controller. Start-up, the game loop, clean shutdown.

The simulation runs at a fixed 60 steps a second; rendering happens as often as the
display allows and is interpolated between the last two steps, so the game plays the
same at any frame rate. ``--headless`` renders through EGL with no display at all;
with ``--demo`` a bot plays the first level and screenshots plus a frame-time report
are written (what ``make play`` does on a machine without a display).
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import sys
import time
from pathlib import Path

from game.physics.world import STEP

log = logging.getLogger("game.app")
REPO = Path(__file__).resolve().parents[1]
DEFAULT_ASSETS = REPO / "build" / "assets"


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="sweetwater", description="Sweet Water: escape the prison ship.")
    p.add_argument("--assets", type=Path, default=Path(os.environ.get("SWEETWATER_ASSETS", DEFAULT_ASSETS)),
                   help="folder of baked packs (sweetwater-assets build assets_src -o DIR)")
    p.add_argument("--headless", action="store_true", help="no window: render offscreen through EGL")
    p.add_argument("--demo", action="store_true", help="a bot plays the first level")
    p.add_argument("--seconds", type=float, default=20.0, help="how long the headless run lasts (game time)")
    p.add_argument("--screenshots", type=Path, help="write screenshots and frame_report.json here")
    p.add_argument("--shot-every", type=float, default=2.0, help="seconds of game time between screenshots")
    p.add_argument("--level", choices=("cellblock", "hangar"), help="start in this level")
    p.add_argument("--size", default=None, help="render size WxH (default: settings, or 1280x720)")
    p.add_argument("--seed", type=int, default=1, help="random seed (same seed and inputs, same run)")
    p.add_argument("--fullscreen", action="store_true", help="fullscreen window")
    p.add_argument("--debug-view", action="store_true", help="start with the debug view on")
    p.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    return p.parse_args(argv)


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise SystemExit(f"sweetwater: --size {text!r} is not WxH (e.g. 1280x720)") from None
    if not (64 <= w <= 8192 and 64 <= h <= 8192):
        raise SystemExit(f"sweetwater: --size {text}: each side must be 64..8192")
    return w, h


def check_assets(assets: Path) -> None:
    needed = [assets / "levels" / "cellblock.swpak", assets / "models" / "soldier.swpak"]
    missing = [str(p) for p in needed if not p.exists()]
    if missing:
        raise SystemExit(f"sweetwater: baked assets missing ({', '.join(missing)}); "
                         f"run: sweetwater-assets build assets_src -o {assets}")


class Session:
    """The flow, its current view and the HUD overlay on one GL context."""

    def __init__(self, ctx, assets: Path, seed: int, start_screen: str, debug_view: bool = False) -> None:
        from game.flow import GameFlow
        from game.hud import HudOverlay
        from game.render.renderer import Renderer
        self.ctx = ctx
        self.assets = assets
        self.renderer = Renderer(ctx)
        self.view = None
        self.debug_view = debug_view
        from game import progress
        self.flow = GameFlow(assets, seed=seed, start_screen=start_screen, on_world=self._new_world,
                             load_progress=progress.load_progress, save_progress=progress.save_progress)
        self.hud = HudOverlay(ctx)
        self.show_stats = False
        self.audio = None
        self.soundscape = None

    def _new_world(self, world) -> None:
        from game.view import GameView
        self.view = GameView(self.ctx, world, self.assets, renderer=self.renderer)
        self.view.debug = self.debug_view
        if self.audio is not None:
            self.soundscape.attach(world)

    def attach_audio(self, audio) -> None:
        """Play the world's events as sounds (shots, hits, doors...) through ``audio``."""
        from game.soundscape import Soundscape
        self.audio = audio
        self.soundscape = Soundscape(audio)
        if self.flow.world is not None:
            self.soundscape.attach(self.flow.world)

    def step(self, player_input, dt: float = STEP) -> None:
        self.flow.step(player_input, dt)
        if self.view is not None and self.flow.screen == "playing":
            self.view.step(dt)
            if self.soundscape is not None:
                self.soundscape.step(dt, self.view.follow)

    def render(self, target, alpha: float):
        stats = None
        if self.view is not None and self.flow.world is not None:
            self.view.debug = self.debug_view
            stats = self.view.render(target, alpha)
        else:
            target.clear((0.01, 0.012, 0.02, 1.0))
            target.resolve(self.renderer.library)
        text = ""
        if self.show_stats and stats is not None:
            text = (f"{stats.draw_calls} draws  {stats.triangles} tris  "
                    f"cpu {stats.cpu_ms:.1f} ms  python {stats.python_ms:.1f} ms")
        self.hud.update(self.flow.hud_state(text), target.size)
        self.hud.composite(target, self.renderer.library)
        return stats


def run_headless(args: argparse.Namespace) -> int:
    """Render offscreen (EGL); with --demo a bot plays. Writes screenshots and a report."""
    from game.bot import Bot
    from game.entities.player import PlayerInput
    from game.render.context import RenderTarget, create_headless_context, save_png
    size = parse_size(args.size or "1280x720")
    ctx = create_headless_context()
    session = Session(ctx, args.assets, args.seed, "title", args.debug_view)
    out = args.screenshots
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    target = RenderTarget(ctx, size)
    shots: list[str] = []

    def shoot(label: str) -> None:
        if out is None:
            return
        t0 = time.perf_counter()
        stats = session.render(target, 1.0)
        cpu = (time.perf_counter() - t0) * 1e3
        ctx.finish()
        total = (time.perf_counter() - t0) * 1e3
        path = out / f"{len(shots):02d}_{label}.png"
        save_png(target.read(), path)
        shots.append(path.name)
        if stats is not None:
            frames.append({"update_ms": update_ms[-1] if update_ms else 0.0, "render_cpu_ms": cpu,
                           "render_python_ms": stats.python_ms, "frame_total_ms": total,
                           "draw_calls": stats.draw_calls, "triangles": stats.triangles,
                           "particles": stats.particles})

    frames: list[dict] = []
    update_ms: list[float] = []
    shoot("title")
    if args.level:
        session.flow.start_level(args.level)
    else:
        session.flow.new_game()
    bot = Bot(session.flow.world) if args.demo else None
    steps = int(round(args.seconds / STEP))
    shot_every = max(1, int(round(args.shot_every / STEP)))
    for i in range(steps):
        flow = session.flow
        if flow.screen in ("complete",):
            shoot("level_complete")
            flow.menu_select(0)             # continue to the next level
            bot = Bot(flow.world) if args.demo else None
            continue
        if flow.screen in ("ending", "game_over"):
            shoot(flow.screen)
            break
        t0 = time.perf_counter()
        inp = bot.next_input(STEP) if bot is not None else PlayerInput()
        session.step(inp)
        update_ms.append((time.perf_counter() - t0) * 1e3)
        if (i + 1) % shot_every == 0:
            shoot(f"{flow.progress.level}_{(i + 1) * STEP:05.1f}s")
    report = _report(frames, update_ms, size, args, session)
    if out is not None:
        (out / "frame_report.json").write_text(json.dumps(report, indent=2) + "\n")
    print(f"sweetwater: headless {'demo ' if args.demo else ''}run of {args.seconds:g} s game time: "
          f"{len(shots)} screenshots" + (f" in {out}" if out else "") +
          f"; update {report['update_ms']['mean']:.2f} ms/step, render submit "
          f"{report['render_cpu_ms']['mean']:.1f} ms (python {report['render_python_ms']['mean']:.1f} ms), "
          f"frame total {report['frame_total_ms']['mean']:.0f} ms on {report['renderer']}; "
          f"ended on '{session.flow.screen}' in {session.flow.progress.level}")
    return 0


def _summary(values: list[float]) -> dict:
    if not values:
        return {"mean": 0.0, "p95": 0.0, "max": 0.0}
    ordered = sorted(values)
    return {"mean": statistics.fmean(values), "p95": ordered[int(0.95 * (len(ordered) - 1))],
            "max": ordered[-1]}


def _report(frames: list[dict], update_ms: list[float], size, args, session) -> dict:
    world = session.flow.world
    return {
        "size": list(size), "seconds": args.seconds, "seed": args.seed,
        "renderer": session.ctx.info.get("GL_RENDERER", "?"),
        "steps": len(update_ms), "update_ms": _summary(update_ms),
        "render_cpu_ms": _summary([f["render_cpu_ms"] for f in frames]),
        "render_python_ms": _summary([f["render_python_ms"] for f in frames]),
        "frame_total_ms": _summary([f["frame_total_ms"] for f in frames]),
        "frames": frames, "screen": session.flow.screen, "level": session.flow.progress.level,
        "player": None if world is None else {"position": list(world.player.position),
                                              "health": world.player.health, "lives": world.player.lives},
    }


def run_window(args: argparse.Namespace) -> int:
    """The game in a pyglet window."""
    from game.window import WindowApp
    return WindowApp(args).run()


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    from game.log import setup_logging
    setup_logging(console_level="debug" if args.verbose else "warning")
    check_assets(args.assets)
    if args.headless or args.demo and not os.environ.get("DISPLAY"):
        return run_headless(args)
    if not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        print("sweetwater: no display; running headless (use --headless --demo for the bot)")
        return run_headless(args)
    return run_window(args)


if __name__ == "__main__":
    raise SystemExit(main())
