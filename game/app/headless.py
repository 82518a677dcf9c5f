"""The game with no display: rendered offscreen through EGL; with a demo bot, a report.

What ``make play`` runs on a machine without a display: screenshots every few seconds
of game time and ``frame_report.json`` with update and render timings.
"""

from __future__ import annotations

import json
import statistics
import time
from typing import Any

from game.app.session import GameOptions, Session
from game.physics.world import STEP


def run_headless(args: GameOptions) -> int:
    """Render offscreen (EGL); with --demo a bot plays. Writes screenshots and a report."""
    from game.engine.events import PlayerInput
    from game.gameplay.bot import Bot
    from game.render.context import RenderTarget, create_headless_context, save_png

    size = args.size or (1280, 720)
    ctx = create_headless_context()
    from game.render.quality import TIERS

    # nothing waits for a headless frame: full quality unless asked (the window picks by renderer)
    quality = TIERS["low" if args.quality == "low" else "full"]
    session = Session(ctx, args.assets, args.seed, "title", args.debug_view, quality=quality)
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
            frames.append(
                {
                    "update_ms": update_ms[-1] if update_ms else 0.0,
                    "render_cpu_ms": cpu,
                    "render_python_ms": stats.python_ms,
                    "frame_total_ms": total,
                    "draw_calls": stats.draw_calls,
                    "triangles": stats.triangles,
                    "particles": stats.particles,
                }
            )

    frames: list[dict] = []
    update_ms: list[float] = []
    shoot("title")
    if args.level:
        session.flow.start_level(args.level)
    else:
        session.flow.new_game()
    assert session.flow.world is not None  # start_level and new_game make one
    bot = Bot(session.flow.world) if args.demo else None
    steps = int(round(args.seconds / STEP))
    shot_every = max(1, int(round(args.shot_every / STEP)))
    for i in range(steps):
        flow = session.flow
        if flow.screen in ("complete",):
            shoot("level_complete")
            flow.menu_select(0)  # continue to the next level
            assert flow.world is not None  # "Continue" starts the next level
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
    print(
        f"sweetwater: headless {'demo ' if args.demo else ''}run of {args.seconds:g} s game time: "
        f"{len(shots)} screenshots"
        + (f" in {out}" if out else "")
        + f"; update {report['update_ms']['mean']:.2f} ms/step, render submit "
        f"{report['render_cpu_ms']['mean']:.1f} ms (python {report['render_python_ms']['mean']:.1f} ms), "
        f"frame total {report['frame_total_ms']['mean']:.0f} ms on {report['renderer']}; "
        f"ended on '{session.flow.screen}' in {session.flow.progress.level}"
    )
    return 0


def _summary(values: list[float]) -> dict[str, float]:
    if not values:
        return {"mean": 0.0, "p95": 0.0, "max": 0.0}
    ordered = sorted(values)
    return {"mean": statistics.fmean(values), "p95": ordered[int(0.95 * (len(ordered) - 1))], "max": ordered[-1]}


def _report(
    frames: list[dict[str, Any]], update_ms: list[float], size: tuple[int, int], args: GameOptions, session: Session
) -> dict[str, Any]:
    world = session.flow.world
    player = world.player if world is not None else None
    return {
        "size": list(size),
        "seconds": args.seconds,
        "seed": args.seed,
        "renderer": session.ctx.info.get("GL_RENDERER", "?"),
        "steps": len(update_ms),
        "update_ms": _summary(update_ms),
        "render_cpu_ms": _summary([f["render_cpu_ms"] for f in frames]),
        "render_python_ms": _summary([f["render_python_ms"] for f in frames]),
        "frame_total_ms": _summary([f["frame_total_ms"] for f in frames]),
        "frames": frames,
        "screen": session.flow.screen,
        "level": session.flow.progress.level,
        "player": None
        if player is None
        else {"position": list(player.position), "health": player.health, "lives": player.lives},
    }
