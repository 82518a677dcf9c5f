"""What one running game is: the options it started with, and the session on a GL context.

A :class:`Session` owns the flow (screens, levels, saves), the current level's view and
the HUD; the window and the headless runner both drive one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from game.physics.world import STEP

if TYPE_CHECKING:  # imported lazily below: the session starts before the renderer and audio load
    from game.gameplay.soundscape import Soundscape
    from game.gameplay.view import GameView

LEVELS = ("cellblock", "hangar")
STATS_EVERY = 0.5  # seconds between updates of the stats line


@dataclass
class GameOptions:
    """The command line's choices, in one typed value."""

    assets: Path
    headless: bool = False
    demo: bool = False
    seconds: float = 20.0
    screenshots: Path | None = None
    shot_every: float = 2.0
    level: str | None = None
    size: tuple[int, int] | None = None
    seed: int = 1
    fullscreen: bool = False
    debug_view: bool = False
    quality: str = "auto"  # game.render.quality.CHOICES


class Session:
    """The flow, its current view and the HUD overlay on one GL context."""

    def __init__(self, ctx, assets: Path, seed: int, start_screen: str, debug_view: bool = False, quality=None) -> None:
        """quality: a game.render.quality.Quality (default: full)."""
        from game.anim import jit
        from game.gameplay.flow import GameFlow
        from game.gameplay.hud import HudOverlay
        from game.render.quality import FULL
        from game.render.renderer import Renderer

        # numba loads on a thread once the first frame is out (see render); until then
        # the numpy animation code, with the same results, so no frame waits for it
        jit.prefer_background()
        self._frames = 0

        self.ctx = ctx
        self.assets = assets
        self.quality = quality or FULL
        self.renderer = Renderer(
            ctx, shadow_resolution=self.quality.shadow_resolution, shadow_filter=self.quality.shadow_filter
        )
        self.view: GameView | None = None
        self.debug_view = debug_view
        from game.gameplay import progress

        self.flow = GameFlow(
            assets,
            seed=seed,
            start_screen=start_screen,
            on_world=self._new_world,
            load_progress=progress.load_progress,
            save_progress=progress.save_progress,
            has_save=lambda: progress.progress_path().exists(),
        )
        self.hud = HudOverlay(ctx)
        self.show_stats = False
        self.fps = 0.0  # frames a second, measured by the window (the stats line shows it)
        self._stats, self._stats_at = "", 0.0
        self.audio = None
        self.soundscape: Soundscape | None = None

    def _new_world(self, world) -> None:
        from game.gameplay.view import GameView

        self.view = GameView(self.ctx, world, self.assets, renderer=self.renderer, quality=self.quality)
        self.view.debug = self.debug_view
        if self.soundscape is not None:  # set with self.audio
            self.soundscape.attach(world)

    def attach_audio(self, audio) -> None:
        """Play the world's events as sounds (shots, hits, doors...) through ``audio``."""
        from game.gameplay.soundscape import Soundscape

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

    def render(self, target, alpha: float, output=None):
        """Draw the frame into ``target`` with the HUD over it; with ``output`` (a
        game.render.present.ScaledOutput of the window's size) the 3D frame in ``target``
        is scaled up into it and the HUD is drawn at the output's size."""
        self._frames += 1
        if self._frames == 2:  # the first frame has been shown: start loading the kernels
            from game.anim import jit
            from game.particles import jit as particle_jit

            jit.start_loading()
            particle_jit.start_loading()
        stats = None
        if self.view is not None and self.flow.world is not None:
            self.view.debug = self.debug_view
            stats = self.view.render(target, alpha)
        else:
            target.clear((0.01, 0.012, 0.02, 1.0))
            target.resolve(self.renderer.library)
        text = self._stats_line(stats, target.size) if self.show_stats and stats is not None else ""
        self.hud.update(self.flow.hud_state(text), output.size if output is not None else target.size)
        if output is None:
            self.hud.composite(target, self.renderer.library)
        else:
            output.compose(self.renderer.library, target, self.hud.texture)
        return stats

    def _stats_line(self, stats, size: tuple[int, int]) -> str:
        """The stats line, new twice a second: each new text redraws and uploads the HUD."""
        now = time.perf_counter()
        if now - self._stats_at >= STATS_EVERY or not self._stats:
            self._stats, self._stats_at = self.stats_text(stats, size), now
        return self._stats

    def stats_text(self, stats, size: tuple[int, int]) -> str:
        """The stats line: frame rate first, then what the frame cost."""
        text = (
            f"{self.fps:.0f} fps  {stats.draw_calls} draws  {stats.triangles / 1000:.1f}k tris  "
            f"cpu {stats.cpu_ms:.1f} ms"
        )
        if self.quality.name != "full":
            text += f"  3D {size[0]}x{size[1]} ({self.quality.name})"
        return text
