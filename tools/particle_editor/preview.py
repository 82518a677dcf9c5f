"""The editor's live preview: an EffectPlayer drawn by game.render into a Dear PyGui texture.

The frame is drawn in Dear PyGui's own GL context (moderngl attached to it) straight
into the texture the image widget shows (tools/preview_texture.py, an sRGB target with
no resolve pass), so nothing is read back or uploaded. Playback runs the fixed-step
simulation at real time x speed.
Particles are drawn at half resolution and composited (game/render/particles.py): on
llvmpipe the particle pass is fill-bound, and a dense effect would otherwise cap the
editor well under 30 frames/s.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from game.particles.player import EffectPlayer
from game.particles.preview import PreviewScene
from game.render.particles import check_scale

if TYPE_CHECKING:  # imported where used: GL comes up after the window
    import moderngl

    from game.render.context import RenderTarget
    from tools.preview_texture import PreviewTexture

BACKGROUNDS = {
    "night": (0.008, 0.01, 0.016, 1.0),
    "grey": (0.18, 0.18, 0.2, 1.0),
    "sky": (0.35, 0.5, 0.75, 1.0),
    "black": (0.0, 0.0, 0.0, 1.0),
}
MAX_STEPS_PER_FRAME = 8
PARTICLE_SCALE = 0.5


class ScaledPreviewScene(PreviewScene):
    """The shared preview scene with its renderer's particle resolution set."""

    particle_scale: float = PARTICLE_SCALE

    def _setup(self, ctx):
        state = super()._setup(ctx)
        state["renderer"].particle_scale = self.particle_scale
        return state

    def set_particle_scale(self, scale: float) -> None:
        """Change the particle resolution, also for a renderer already built."""
        self.particle_scale = check_scale(scale)
        renderer = self._state.get("renderer")
        if renderer is not None:
            renderer.particle_scale = self.particle_scale


class LivePreview:
    def __init__(self, size: tuple[int, int] = (512, 384), particle_scale: float = PARTICLE_SCALE) -> None:
        self.size = size
        self.scene = ScaledPreviewScene(size=size)
        self.scene.set_particle_scale(particle_scale)
        self.player: EffectPlayer | None = None
        self.playing = True
        self.speed = 1.0
        self.yaw, self.pitch, self.distance = 0.0, 12.0, 3.6
        self.target = (0.0, 0.8, 0.0)
        self.ctx: moderngl.Context | None = None
        self.error: str | None = None
        self.sim_ms = self.render_ms = 0.0
        self._carry = 0.0
        self._last = time.perf_counter()
        self.output: PreviewTexture | None = None  # shown by the window
        self._target: RenderTarget | None = None  # without an output (tests): an sRGB target of our own
        self._drawing: RenderTarget | None = None  # the target of a render() not finished yet

    def set_particle_scale(self, scale: float) -> None:
        """Draw particles at this fraction of the preview's resolution (0.25..1)."""
        self.scene.set_particle_scale(scale)

    def set_effect(self, compiled, keep_time: bool = True) -> None:
        """Play a (re)compiled effect, at the same time as before when keep_time."""
        t = self.player.time if (self.player is not None and keep_time) else 0.0
        self.player = EffectPlayer(compiled, seed=0)
        if t:
            self.player.seek(t)

    def restart(self) -> None:
        if self.player is not None:
            self.player.seek(0.0)

    def seek(self, t: float) -> None:
        if self.player is not None:
            t0 = time.perf_counter()
            self.player.seek(t)
            self.sim_ms = (time.perf_counter() - t0) * 1e3

    def advance(self) -> None:
        """Step the simulation by the real time since the last call (x speed)."""
        now = time.perf_counter()
        elapsed, self._last = now - self._last, now
        if not self.playing or self.player is None:
            return
        self._carry += min(elapsed, 0.25) * self.speed
        dt = self.player.system.dt
        steps = min(int(self._carry / dt), MAX_STEPS_PER_FRAME)
        self._carry -= steps * dt
        if self._carry > dt:
            self._carry = 0.0  # falling behind: drop time rather than spiral
        t0 = time.perf_counter()
        self.player.step(steps)
        self.sim_ms = (time.perf_counter() - t0) * 1e3

    def eye(self) -> tuple[float, float, float]:
        from game.render.camera import orbit_eye

        return orbit_eye(self.target, self.yaw, self.pitch, self.distance)

    def attach(self) -> None:
        """Attach moderngl to the GL context current on this (the main) thread."""
        if self.ctx is not None or self.error is not None:
            return
        from tools.preview_texture import attach_to_window

        self.ctx, self.error = attach_to_window(self.output)

    def render(self, finish: bool = True) -> bool:
        """Draw the current state into the output; False when there is nothing to draw.
        finish=False leaves the particles' composite for :meth:`finish`, so the caller
        can step the simulation while llvmpipe rasterizes the particles."""
        if self.ctx is None or self.player is None:
            return False
        from game.render.context import RenderTarget

        self.scene.eye = self.eye()
        self.scene.target = self.target
        t0 = time.perf_counter()
        if self.output is None and self._target is None:
            self._target = RenderTarget(self.ctx, self.size, hdr=False)
        self._drawing = self.output.target if self.output is not None else self._target
        self.scene.draw(self.ctx, self.player, self._drawing, defer_particles=True)
        self.render_ms = (time.perf_counter() - t0) * 1e3
        if finish:
            self.finish()
        return True

    def finish(self) -> None:
        """Composite the particles of the last :meth:`render` and hand the frame over."""
        if self._drawing is None:
            return
        t0 = time.perf_counter()
        self.scene.finish(self._drawing)
        self._drawing = None
        assert self.ctx is not None  # render() drew with it
        if self.output is not None:
            self.output.present()
        elif self.ctx.screen is not None:
            self.ctx.screen.use()
        self.render_ms += (time.perf_counter() - t0) * 1e3

    def image(self) -> np.ndarray:
        """The last frame as (H, W, 4) uint8, top row first (tests and screenshots)."""
        target = self.output.target if self.output is not None else self._target
        if target is None:
            return np.zeros((self.size[1], self.size[0], 4), np.uint8)
        return target.read()
