"""What one running game is: the options it started with, and the session on a GL context.

A :class:`Session` owns the flow (screens, levels, saves), the current level's view and
the HUD; the window and the headless runner both drive one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from game.physics.world import STEP

if TYPE_CHECKING:  # imported lazily below: the session starts before the renderer and audio load
    from game.gameplay.soundscape import Soundscape
    from game.gameplay.view import GameView

LEVELS = ("cellblock", "hangar")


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


class Session:
    """The flow, its current view and the HUD overlay on one GL context."""

    def __init__(self, ctx, assets: Path, seed: int, start_screen: str, debug_view: bool = False) -> None:
        from game.gameplay.flow import GameFlow
        from game.gameplay.hud import HudOverlay
        from game.render.renderer import Renderer

        self.ctx = ctx
        self.assets = assets
        self.renderer = Renderer(ctx)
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
        )
        self.hud = HudOverlay(ctx)
        self.show_stats = False
        self.audio = None
        self.soundscape: Soundscape | None = None

    def _new_world(self, world) -> None:
        from game.gameplay.view import GameView

        self.view = GameView(self.ctx, world, self.assets, renderer=self.renderer)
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
            text = (
                f"{stats.draw_calls} draws  {stats.triangles} tris  "
                f"cpu {stats.cpu_ms:.1f} ms  python {stats.python_ms:.1f} ms"
            )
        self.hud.update(self.flow.hud_state(text), target.size)
        self.hud.composite(target, self.renderer.library)
        return stats
