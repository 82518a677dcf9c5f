"""The editor's live preview: an EffectPlayer drawn by game.render into Dear PyGui textures,
within a budget, so that the UI never waits on it.

- **Drawing.** Frames are drawn straight into the textures the preview widget shows
  (tools/preview_texture.py: sRGB storage, no read-back or upload). Where a second GL
  context can share Dear PyGui's (GLX: tools/side_context.py), the preview is drawn
  there, double-buffered, in steps that each wait for a fence: the scene and the
  particles are issued, the composite only once they are rasterized, and the widget
  switches to the new texture only once that is done. The main thread never waits on
  the rasterizer, and a new frame starts only when the last one is shown, so a slow
  preview lowers its own rate. Elsewhere it draws in Dear PyGui's context, at most
  every so often (its cost over ``DRAW_SHARE`` of the time).
- **Pacing.** The window reports each UI frame's time; while the UI runs slower than
  30 frames/s the preview waits longer between its frames and the simulation gets a
  smaller share of a core (slow motion), and once it is down to a frame every
  ``MAX_INTERVAL_S`` it lowers its resolution (``auto_scale``); when the UI has time to
  spare they come back. So the UI keeps its frame rate whatever the preview costs.
- **Resolution.** The preview fills its pane with square pixels (the camera's aspect is
  the pane's); it renders at ``scale`` of the pane's size, lowered by the pacing above.
  Particles are drawn at half of that and composited (game/render/particles.py).
- **Simulation.** Fixed steps at real time x speed, on the main thread, within
  ``SIM_SHARE`` of the time on average (a token bucket): an effect too heavy for real
  time plays in slow motion (``sim_rate`` says how slow) instead of stalling the UI.
  Issuing the draws is held to ``DRAW_SHARE`` the same way (the next frame starts no
  sooner than its cost allows).
- **Edits.** An edit does not replay the effect from 0 to now: the new effect starts at
  the same position in its loop (:func:`resume_time`, bounded by the effect's own
  loop and particle lifetimes, so an edit costs the same at t = 1 s and t = 600 s), and
  it is caught up within the same budget while the previous frame stays on screen.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from game.particles import jit
from game.particles.compiled import CompiledEffect
from game.particles.effect import Effect, Emitter
from game.particles.player import EffectPlayer
from game.particles.preview import PreviewScene
from game.particles.simulation import RenderBatch
from game.render.particles import check_scale

# the numba step once loaded (on a thread the preview starts), numpy until then: a first
# run's compile never holds up the preview
KERNELS: Final = "ready"

if TYPE_CHECKING:  # imported where used: GL comes up after the window
    import moderngl

    from game.render.context import RenderTarget
    from tools.preview_texture import PreviewTexture
    from tools.side_context import SideContext

log = logging.getLogger(__name__)

BACKGROUNDS = {
    "night": (0.008, 0.01, 0.016, 1.0),
    "grey": (0.18, 0.18, 0.2, 1.0),
    "sky": (0.35, 0.5, 0.75, 1.0),
    "black": (0.0, 0.0, 0.0, 1.0),
}
MAX_STEPS_PER_FRAME = 8
PARTICLE_SCALE = 0.5
SIM_SHARE = 0.3  # of the wall time: simulation and catching up after an edit, on average
DRAW_SHARE = 0.3  # of the wall time: issuing the preview's draws on the main thread
SCALES = (1.0, 0.75, 0.5, 0.35)  # the resolution steps (of the pane's size)
UI_FRAME_MS = 1000.0 / 30.0  # the UI's frame time the preview must leave it (30 frames/s)
MAX_INTERVAL_S = 0.5  # the preview slows to this many seconds a frame at most, then lowers resolution
SIM_SHARES = (0.1, 0.6)  # the simulation thread's share of one core: least (UI slow) and most
RESIZE_SETTLE_S = 0.25  # a new size is taken once it has held this long (dragging the window)
SETTLE_CAP_S = 20.0  # an effect whose sub-emitters loop forever never settles: cap the warm-up
PERIOD_CAP_S = 20.0  # loops whose common period would be longer: take the longest one


# ----------------------------------------------------------------------------- resuming


def _reach(emitter: Emitter) -> float:
    """How long after a particle of ``emitter`` is born it, and everything it fires, can
    still be on screen (its lifetime plus its sub-emitters' emission and lifetimes)."""
    extra = 0.0
    for child in emitter.children:
        em = child.emitter.emission
        emitting = math.inf if em.looping else em.duration
        extra = max(extra, em.start_delay + emitting + _reach(child.emitter))
    return emitter.start.lifetime.max + extra


def loop_of(effect: Effect, dt: float) -> tuple[float, float | None]:
    """(settle, period): after ``settle`` seconds the effect repeats every ``period``
    seconds (None: it never emits again after ``settle``)."""
    settle, durations = 0.0, []
    for emitter in effect.emitters:
        em = emitter.emission
        if em.looping:
            durations.append(em.duration)
            settle = max(settle, em.start_delay + _reach(emitter))
        else:
            settle = max(settle, em.start_delay + em.duration + _reach(emitter))
    settle = min(settle, SETTLE_CAP_S)
    if not durations:
        return settle, None
    steps = [max(1, round(d / dt)) for d in durations]
    exact = all(abs(n * dt - d) < 1e-6 for n, d in zip(steps, durations, strict=True))
    period_steps = math.lcm(*steps) if exact else max(steps)
    if period_steps * dt > PERIOD_CAP_S:
        period_steps = max(steps)
    return settle, period_steps * dt


def resume_time(effect: Effect, t: float, dt: float) -> float:
    """Where an edited effect starts when the old one was at ``t``: ``t`` itself while
    the effect is still warming up, else the same position in its loop one settle time
    in (a non-looping effect: where it ends). Never more than ``settle + period``."""
    settle, period = loop_of(effect, dt)
    if period is None:
        return min(t, settle)
    if t < settle + period:
        return t
    steps = round(t / dt)
    settle_steps, period_steps = math.ceil(settle / dt), round(period / dt)
    return (settle_steps + (steps - settle_steps) % period_steps) * dt


@dataclass
class _Catchup:
    """A player for an edited effect being stepped to where the old one was."""

    player: EffectPlayer
    target: int  # steps
    serial: int = 0  # the effect asked for

    @property
    def done(self) -> bool:
        return self.player.step_index >= self.target


@dataclass
class Stats:
    """What the simulation last reported (read by the window without touching the player)."""

    time: float = 0.0
    count: int = 0
    step_ms: float = 0.0  # the last step's cost
    sim_rate: float = 1.0  # simulated seconds per real second while playing (< 1: slow motion)
    catching_up: bool = False


class _Frame:
    """The batches of one simulation state, as the scene's ``player`` argument."""

    def __init__(self, batches: list[RenderBatch]) -> None:
        self._batches = batches

    def batches(self, camera_position: tuple[float, float, float] | None = None) -> list[RenderBatch]:
        return self._batches


class Simulation:
    """The preview's effect player(s): real-time stepping, catching up after edits, seeks,
    and render batches on request. ``threaded``: all of it on a worker thread, so no step,
    however long, is ever taken out of a UI frame (numpy releases the GIL for the
    arithmetic); else the window calls :meth:`work` each frame within ``SIM_SHARE``.

    Commands (:meth:`set_effect`, :meth:`seek`, :meth:`restart`) are queued and applied by
    whoever steps, between steps."""

    def __init__(self, threaded: bool = True) -> None:
        self.threaded = threaded
        jit.start_loading()
        self.player: EffectPlayer | None = None
        self.compiled: CompiledEffect | None = None
        self.playing = True
        self.speed = 1.0
        self.eye: tuple[float, float, float] = (0.0, 1.0, 3.0)
        self.stats = Stats()
        # (serial, batches, time): the latest asked for
        self.batches: tuple[int, list[RenderBatch], float] | None = None
        self._want_batches = False
        self._serial = 0
        self._job: _Catchup | None = None
        self._stale = False
        self._asked = 0  # effects asked for (set_effect calls)
        self._showing = 0  # the one the player shown is of
        self._latest = 0  # the latest one applied (what a catch-up started after it runs)
        self._commands: list[tuple] = []
        self._lock = threading.RLock()  # held while stepping, applying commands or packing batches
        self._wake = threading.Event()
        self._stop = False
        self._carry = 0.0
        self._last = time.perf_counter()
        self._bucket = _Bucket(SIM_SHARE)
        self._rate_t0, self._rate_sum = time.perf_counter(), 0.0
        self._thread: threading.Thread | None = None
        self.error: str | None = None  # why the simulation thread stopped, if it did

    @property
    def share(self) -> float:
        """The share of the time stepping may take (the pacing lowers it while the UI is slow)."""
        return self._bucket.share

    @share.setter
    def share(self, value: float) -> None:
        self._bucket.share = float(value)

    # ------------------------------------------------------------------ commands (any thread)
    def _command(self, *command) -> None:
        self._commands.append(command)
        self._wake.set()

    def set_effect(self, compiled: CompiledEffect, keep_time: bool = True) -> None:
        self._asked += 1
        self._command("effect", compiled, keep_time, self._asked)

    def seek(self, t: float) -> None:
        self._command("seek", float(t))

    def restart(self) -> None:
        self._command("restart")

    def want_batches(self) -> None:
        """Ask for the batches of the next state (read :attr:`batches` later)."""
        self._want_batches = True
        self._wake.set()

    @property
    def catching_up(self) -> bool:
        """Whether the player shown is not yet of the latest effect asked for."""
        return self._showing < self._asked

    # ------------------------------------------------------------------ the worker's side
    def _apply(self) -> None:
        while self._commands:
            command = self._commands.pop(0)
            kind = command[0]
            if kind == "effect":
                _, compiled, keep_time, serial = command
                self.compiled, self._latest = compiled, serial
                if self.player is None or not keep_time:
                    self._job, self._stale = None, False
                    self.player, self._showing = EffectPlayer(compiled, seed=0, kernels=KERNELS), serial
                elif self._job is not None:
                    self._stale = True  # the running catch-up finishes first: no restart per keystroke
                else:
                    self._start_job(self.player.time)
            elif kind == "seek":
                self._seek(command[1])
            elif kind == "restart":
                self._job, self._stale = None, False
                if self.compiled is not None and (self.player is None or self.player.compiled is not self.compiled):
                    self.player, self._showing = EffectPlayer(self.compiled, seed=0, kernels=KERNELS), self._latest
                elif self.player is not None:
                    self.player.seek(0.0)

    def _start_job(self, t: float) -> None:
        assert self.compiled is not None  # an effect command set it
        player = EffectPlayer(self.compiled, seed=0, kernels=KERNELS)
        dt = player.system.dt
        self._job = _Catchup(player, round(resume_time(self.compiled.effect, t, dt) / dt), self._latest)
        self._stale = False

    def _seek(self, t: float) -> None:
        if self._job is not None:
            dt = self._job.player.system.dt
            self._job.target = max(0, round(t / dt))
            if self._job.player.step_index > self._job.target:
                self._job.player.seek(t)
        elif self.player is not None:
            self.player.seek(t)

    def _take_job(self) -> None:
        job = self._job
        assert job is not None  # called once a catch-up is done
        self.player, self._showing, self._job = job.player, job.serial, None
        if self._stale:
            self._start_job(self.player.time)

    def _step(self, player: EffectPlayer) -> float:
        t0 = time.perf_counter()
        player.step(1)
        ms = (time.perf_counter() - t0) * 1e3
        self.stats.step_ms = ms
        return ms

    def work(self) -> None:
        """Apply the queued commands, step by the real time since the last call (or the
        catch-up) while :attr:`share` of the time allows, and pack the batches when asked."""
        with self._lock:
            now = time.perf_counter()
            elapsed, self._last = now - self._last, now
            self._bucket.refill()
            self._apply()
            simulated = 0.0
            if self._job is not None:
                job = self._job
                while not job.done and self._bucket.left > 0:
                    self._bucket.spend(self._step(job.player))
                    if self._commands:
                        break
                if job.done:
                    self._take_job()
                self._carry = 0.0
            elif self.playing and self.player is not None:
                dt = self.player.system.dt
                self._carry += min(elapsed, 0.25) * self.speed
                steps = min(int(self._carry / dt), MAX_STEPS_PER_FRAME)
                done = 0
                while done < steps and self._bucket.left > 0:
                    self._bucket.spend(self._step(self.player))
                    done += 1
                self._carry -= done * dt
                simulated = done * dt
                if self._carry > dt:
                    self._carry = 0.0  # falling behind: drop time (slow motion) rather than spiral
            self._rate(now, simulated)
            if self._want_batches and self.player is not None:
                self._want_batches = False
                self._serial += 1
                self.batches = (self._serial, self.player.batches(self.eye), self.player.time)
            if self.player is not None:
                self.stats.time, self.stats.count = self.player.time, self.player.system.count
            self.stats.catching_up = self._job is not None

    def _rate(self, now: float, simulated: float) -> None:
        self._rate_sum += simulated
        if now - self._rate_t0 > 0.5:
            expected = (now - self._rate_t0) * self.speed if (self.playing and self._job is None) else 0.0
            self.stats.sim_rate = self._rate_sum / expected if expected > 0 else 1.0
            self._rate_t0, self._rate_sum = now, 0.0

    def hold(self):
        """A context in which the worker thread waits (measure.py steps the player itself)."""
        return self._lock

    def settle(self) -> None:
        """Apply every command and finish any catch-up now (tests; waits for the worker)."""
        with self._lock:
            self._apply()
            while self._job is not None:
                job = self._job
                job.player.step(max(0, job.target - job.player.step_index))
                self._take_job()
                self._apply()
            if self.player is not None:
                self.stats.time, self.stats.count = self.player.time, self.player.system.count
            self.stats.catching_up = False

    # ------------------------------------------------------------------ the worker thread
    def start(self) -> None:
        if self.threaded and self._thread is None:
            self._thread = threading.Thread(target=self._run, name="particle-preview", daemon=True)
            self._thread.start()

    def _run(self) -> None:
        while not self._stop:
            try:
                self.work()
            except Exception as exc:  # a bug must not freeze the preview silently: say it and stop
                self.error = f"preview simulation stopped: {exc}"
                log.exception("the preview's simulation thread failed")
                return
            dt = self.player.system.dt if self.player is not None else 1 / 60
            busy = (self._job is not None or self._commands) and self._bucket.left > 0
            if not busy:
                self._wake.wait(timeout=dt)
                self._wake.clear()

    def close(self) -> None:
        self._stop = True
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None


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


class _Bucket:
    """Milliseconds of work allowed: ``share`` of the time that passes (kept up to
    ``cap_ms``); work runs while some is left and takes what it used, so a step longer
    than the budget runs only every few frames instead of stalling each one."""

    def __init__(self, share: float, cap_ms: float = 25.0) -> None:
        self.share, self.cap, self.left = share, cap_ms, cap_ms
        self._last = time.perf_counter()

    def refill(self) -> None:
        now = time.perf_counter()
        self.left = min(self.cap, self.left + (now - self._last) * 1e3 * self.share)
        self._last = now

    def spend(self, ms: float) -> None:
        self.left -= ms


def _release(target: RenderTarget) -> None:
    """A RenderTarget's own GL objects (not its colour: that is a widget's texture)."""
    for item in (target.scene_fbo, target.colour_only_fbo, target.depth):
        item.release()


def _target_of(texture: PreviewTexture) -> RenderTarget:
    """The target an attached texture draws into (attaching always makes one)."""
    assert texture.target is not None, "the texture is not attached yet"
    return texture.target


class _Surface:
    """The textures of one render size, and the targets that draw into them."""

    def __init__(
        self, size: tuple[int, int], textures: list[PreviewTexture], targets: list[RenderTarget] | None = None
    ) -> None:
        self.size = size
        self.textures = textures  # one or two
        self.targets = targets or []  # one per texture, in the drawing context
        self.front = 0  # the one the widget shows


# ----------------------------------------------------------------------------- preview


class LivePreview:
    """The preview's simulation, camera and drawing; the window calls :meth:`advance`
    and :meth:`update` once a frame. ``threaded``: the simulation runs on its own thread
    (the editor); without, it steps within each frame's budget (tests that need exact
    times call :meth:`settle`)."""

    def __init__(
        self, size: tuple[int, int] = (512, 384), particle_scale: float = PARTICLE_SCALE, threaded: bool = True
    ) -> None:
        self.size = (int(size[0]), int(size[1]))  # render size now
        self.display = self.size  # the widget's size
        self.scale = 1.0  # the chosen resolution (of the display size)
        self.auto_scale = True  # lower it while the preview is slow
        self.auto_level = 0  # steps below ``scale`` that auto scale took
        self.enabled = True  # False: neither simulated nor drawn (measure.py's baseline)
        self.scene = ScaledPreviewScene(size=self.size)
        self.scene.set_particle_scale(particle_scale)
        self.sim = Simulation(threaded)
        self.yaw, self.pitch, self.distance = 0.0, 12.0, 3.6
        self.target = (0.0, 0.8, 0.0)
        self.ctx: moderngl.Context | None = None  # Dear PyGui's context
        self.side: SideContext | None = None  # where the preview draws, if any
        self.side_error: str | None = None
        self.error: str | None = None
        self.render_ms = 0.0
        self.fps = 0.0  # preview frames shown per second
        self.frames_shown = 0
        self.output: PreviewTexture | None = None  # shown now (tests, screenshots)
        self.widget: str | None = None  # the item showing it
        self._dpg: Any = None  # dearpygui.dearpygui, once bound
        self._registry: int | str | None = None
        self._surface: _Surface | None = None
        self._next: tuple[_Surface, int] | None = None  # a surface of a new size, frames since it was added
        self._old: list[_Surface] = []  # surfaces to delete once nothing draws into them
        self._generation = 0
        self._size_asked: tuple[tuple[int, int], float] | None = None
        self._stage = "idle"  # idle -> asked (batches) -> drawn (particles rasterizing) -> finished -> shown
        self._drawn_serial = 0
        self._drawn_key: tuple | None = None
        self._fence: int | None = None
        self._next_draw = 0.0
        self._interval = 0.0  # seconds between preview frames the pacing asks for
        self._last_start = 0.0
        self._ui_ms = UI_FRAME_MS * 0.5  # the UI's frame time, smoothed
        self._pace_t0 = time.perf_counter()
        self._drawing: RenderTarget | None = None  # the target of a synchronous render() not finished yet
        self._own_target: RenderTarget | None = None  # without a widget (tests): an sRGB target of our own
        self._fps_t0, self._fps_n = time.perf_counter(), 0

    # ------------------------------------------------------------------ effect and time
    def set_particle_scale(self, scale: float) -> None:
        """Draw particles at this fraction of the preview's resolution (0.25..1)."""
        self.scene.set_particle_scale(scale)

    @property
    def player(self) -> EffectPlayer | None:
        """The player shown now (owned by the simulation: read it after :meth:`settle`)."""
        return self.sim.player

    @property
    def playing(self) -> bool:
        return self.sim.playing

    @playing.setter
    def playing(self, value: bool) -> None:
        self.sim.playing = bool(value)

    @property
    def speed(self) -> float:
        return self.sim.speed

    @speed.setter
    def speed(self, value: float) -> None:
        self.sim.speed = float(value)

    @property
    def stats(self) -> Stats:
        return self.sim.stats

    @property
    def catching_up(self) -> bool:
        return self.sim.catching_up

    @property
    def sim_rate(self) -> float:
        return self.sim.stats.sim_rate

    @property
    def sim_ms(self) -> float:
        return self.sim.stats.step_ms

    def set_effect(self, compiled: CompiledEffect, keep_time: bool = True) -> None:
        """Play a (re)compiled effect: from its current loop position when keep_time
        (the old frame stays up while it catches up), else from 0."""
        self.sim.set_effect(compiled, keep_time)
        self.sim.start()

    def settle(self) -> None:
        """Apply queued edits and seeks and finish any catch-up now."""
        self.sim.settle()

    def restart(self) -> None:
        self.sim.restart()

    def seek(self, t: float) -> None:
        """Show time ``t`` exactly (the timeline): the same particles as playing to it."""
        self.sim.seek(t)

    def advance(self) -> None:
        """Without a simulation thread: step by the real time since the last call (x
        speed), or the catch-up after an edit, within the simulation's share of the time."""
        self.sim.eye = self.eye()
        if self.enabled and not self.sim.threaded:
            self.sim.work()

    def close(self) -> None:
        self.sim.close()

    # ------------------------------------------------------------------ camera
    def eye(self) -> tuple[float, float, float]:
        from game.render.camera import orbit_eye

        return orbit_eye(self.target, self.yaw, self.pitch, self.distance)

    def view_proj(self) -> np.ndarray:
        """The camera's world -> clip matrix at the display's aspect (gizmos, picking)."""
        from game.render.camera import Camera

        camera = Camera(position=self.eye(), target=self.target)
        camera.aspect = self.display[0] / max(1, self.display[1])
        return camera.view_proj()

    # ------------------------------------------------------------------ textures
    def bind(self, dpg, registry, widget: str) -> None:
        """Make the textures the item ``widget`` shows (before the first frame is drawn)."""
        self._dpg, self._registry, self.widget = dpg, registry, widget
        self._surface = self._make_surface(self.size, count=2)
        self.output = self._surface.textures[0]

    def texture_tag(self) -> str:
        """The texture the widget should show now."""
        return self._surface.textures[self._surface.front].tag if self._surface else ""

    def _make_surface(self, size: tuple[int, int], count: int) -> _Surface:
        from tools.preview_texture import PreviewTexture

        self._generation += 1
        textures = [
            PreviewTexture(self._dpg, f"preview_tex_{self._generation}_{i}", size, self._registry, shown_by=())
            for i in range(count)
        ]
        return _Surface(size, textures)

    def _hand_back(self) -> None:
        """Leave Dear PyGui's context drawing to its window (attaching binds a framebuffer)."""
        if self.ctx is not None and self.ctx.screen is not None:
            self.ctx.screen.use()

    def _attach_surface(self, surface: _Surface) -> bool:
        """Find the surface's textures in Dear PyGui's context and make their targets in the
        drawing context; False when they are not usable directly (read-back fallback)."""
        from game.render.context import RenderTarget

        for texture in surface.textures:
            texture.attach(self.ctx)
        self._hand_back()
        side = self.side
        if side is None or not all(t.direct for t in surface.textures):
            for texture in surface.textures[1:]:
                self._dpg.delete_item(texture.tag)
            surface.textures = surface.textures[:1]
            surface.targets = [_target_of(surface.textures[0])]
            if not surface.textures[0].direct and self.widget is not None:
                self._dpg.configure_item(self.widget, texture_tag=surface.textures[0]._raw_tag)
            return surface.textures[0].direct
        side.enter()
        try:
            surface.targets = [
                RenderTarget(
                    side.ctx,
                    surface.size,
                    hdr=False,
                    colour=side.ctx.external_texture(_target_of(t).colour.glo, surface.size, 4, 0, "f1"),
                )
                for t in surface.textures
            ]
        finally:
            side.leave()
        return True

    def attach(self) -> None:
        """After Dear PyGui has drawn a frame: attach moderngl to its context, make the side
        context and the textures' targets (once)."""
        if self.ctx is not None or self.error is not None:
            return
        from tools import side_context
        from tools.preview_texture import attach_to_window

        self.ctx, self.error = attach_to_window(None)
        if self.ctx is None:
            return
        if self._surface is not None:
            self.side, self.side_error = side_context.create()
            if not self._attach_surface(self._surface) and self.side is not None:
                self.side = None  # read-back fallback: draw where it reads
                self.side_error = "preview textures not shared directly"
        self._hand_back()

    def request_display(self, size: tuple[int, int]) -> None:
        """The widget's size changed: render at ``scale`` of it once it has settled."""
        size = (max(16, int(size[0])), max(16, int(size[1])))
        if size != self.display:
            self.display = size
            self._size_asked = (self._render_size(), time.perf_counter())

    def set_scale(self, scale: float | None) -> None:
        """The resolution control: a fixed fraction of the pane, or None for auto (full
        resolution, lowered while slow)."""
        self.auto_scale = scale is None
        self.scale = 1.0 if scale is None else float(scale)
        self.auto_level = 0
        self._size_asked = (self._render_size(), 0.0)

    def effective_scale(self) -> float:
        steps = [s for s in SCALES if s <= self.scale + 1e-9] or [SCALES[-1]]
        return steps[min(self.auto_level, len(steps) - 1)]

    def _render_size(self) -> tuple[int, int]:
        s = self.effective_scale()
        return (max(16, round(self.display[0] * s)), max(16, round(self.display[1] * s)))

    def _resize(self, now: float) -> None:
        """Move to a surface of the asked size once it held (two frames: Dear PyGui uploads
        a new texture on the first, it can be found on the second)."""
        if self._next is not None:
            surface, frames = self._next
            if frames < 1:
                self._next = (surface, frames + 1)
                return
            if self._stage not in ("idle", "asked"):
                return
            self._next = None
            self._attach_surface(surface)
            if self._surface is not None:
                self._old.append(self._surface)
            self._surface = surface
            self.size = surface.size
            self.output = surface.textures[0]
            if self.widget is not None:
                self._dpg.configure_item(self.widget, texture_tag=self.texture_tag())
            self._stage = "idle"
            return
        if self._size_asked is None or self._surface is None or self.ctx is None:
            return
        size, since = self._size_asked
        if size == self._surface.size:
            self._size_asked = None
            return
        if now - since < RESIZE_SETTLE_S:
            return
        self._size_asked = None
        self._next = (self._make_surface(size, count=2 if self.side is not None else 1), 0)

    def _drop_old(self) -> None:
        """Free the surfaces of sizes no longer shown (once no frame draws into them)."""
        if self._stage not in ("idle", "asked") or not self._old:
            return
        for surface in self._old:
            if self.side is not None:
                self.side.enter()
                try:
                    for target in surface.targets:
                        _release(target)
                finally:
                    self.side.leave()
            for texture in surface.textures:
                if texture.target is not None:
                    _release(texture.target)  # its framebuffers in Dear PyGui's context
                self._dpg.delete_item(texture.tag)
        self._old.clear()

    # ------------------------------------------------------------------ drawing
    def update(self) -> bool:
        """One frame of the preview's drawing (after :meth:`advance`): start, continue or
        show a frame, within the budget; True when a new frame was shown."""
        now = time.perf_counter()
        shown = False
        if self.ctx is None or self.player is None or self._surface is None or not self.enabled:
            return False
        self._resize(now)
        if self._stage in ("idle", "asked"):
            key = self._state_key()
            if self._stage == "idle" and key is not None and key == self._drawn_key:
                pass  # paused and nothing moved: the frame shown is still right
            elif self._next is None and now >= self._next_draw and now >= self._last_start + self._interval:
                frame = self._frame_source()
                if frame is not None:
                    self._drawn_key, self._last_start = key, now
                    if self.side is not None:
                        self._issue(frame, now)
                    else:
                        t0 = time.perf_counter()
                        self.render(finish=True, frame=frame)
                        self._next_draw = now + (time.perf_counter() - t0) / DRAW_SHARE
                        self._stage, shown = "idle", True
        else:
            shown = self._continue_side()
        if shown:
            self._count_frame(now)
        self._drop_old()
        return shown

    def _state_key(self) -> tuple | None:
        """What the picture depends on while paused (None while playing: every frame is
        new); while it stays the same nothing is drawn."""
        if self.sim.playing or self.sim.catching_up:
            return None
        scene = self.scene
        return (
            self.sim.stats.time,
            self.sim._showing,
            self.eye(),
            self.target,
            tuple(scene.background),
            scene.floor,
            scene.particle_scale,
            self._surface.size if self._surface else None,
        )

    def _frame_source(self) -> _Frame | None:
        """The batches to draw next, or None while the simulation thread packs them."""
        if not self.sim.threaded:
            with self.sim._lock:
                player = self.sim.player
                return _Frame(player.batches(self.eye())) if player is not None else None
        if self._stage == "idle":
            self.sim.want_batches()
            self._stage = "asked"
            return None
        got = self.sim.batches
        if got is not None and got[0] > self._drawn_serial:
            self._drawn_serial = got[0]
            return _Frame(got[1])
        return None

    def _issue(self, frame: _Frame, now: float) -> None:
        """Start a frame in the side context: the scene and the particles, then a fence."""
        side, surface = self.side, self._surface
        assert side is not None and surface is not None  # update() draws here only with both
        back = 1 - surface.front if len(surface.targets) > 1 else surface.front
        t0 = time.perf_counter()
        self.scene.eye, self.scene.target = self.eye(), self.target
        side.enter()
        try:
            self.scene.draw(side.ctx, frame, surface.targets[back], defer_particles=True)
            self._fence = side.fence()
        finally:
            side.leave()
        self._stage = "drawn"
        self.render_ms = (time.perf_counter() - t0) * 1e3
        self._next_draw = now + self.render_ms / 1e3 / DRAW_SHARE

    def _continue_side(self) -> bool:
        """Composite once the particles are rasterized; show once that is done."""
        side, surface, fence = self.side, self._surface, self._fence
        assert side is not None and surface is not None and fence is not None  # a frame was issued
        back = 1 - surface.front if len(surface.targets) > 1 else surface.front
        if self._stage == "drawn" and side.done(fence):
            side.delete(fence)
            t0 = time.perf_counter()
            side.enter()
            try:
                self.scene.finish(surface.targets[back])
                self._fence = side.fence()
            finally:
                side.leave()
            self._stage = "finished"
            cost = (time.perf_counter() - t0) * 1e3
            self.render_ms += cost
            self._next_draw += cost / 1e3 / DRAW_SHARE
        elif self._stage == "finished" and side.done(fence):
            side.delete(fence)
            self._fence, self._stage = None, "idle"
            surface.front = back
            self.output = surface.textures[back]
            if self.widget is not None:
                self._dpg.configure_item(self.widget, texture_tag=surface.textures[back].tag)
            return True
        return False

    def _count_frame(self, now: float) -> None:
        self.frames_shown += 1
        self._fps_n += 1
        if now - self._fps_t0 >= 1.0:
            self.fps = self._fps_n / (now - self._fps_t0)
            self._fps_t0, self._fps_n = now, 0

    def note_ui_frame(self, seconds: float) -> None:
        """The window's frame time: pace the preview so the UI keeps 30 frames/s."""
        self._ui_ms += 0.2 * (seconds * 1e3 - self._ui_ms)
        now = time.perf_counter()
        if now - self._pace_t0 < 0.25 or not self.enabled:
            return
        self._pace_t0 = now
        least, most = SIM_SHARES
        if self._ui_ms > UI_FRAME_MS:  # the UI is slow: the preview steps back
            if self._interval >= MAX_INTERVAL_S:
                self._lower_scale()
            self._interval = min(MAX_INTERVAL_S, self._interval * 1.5 + 0.02)
            self.sim.share = max(least, self.sim.share * 0.7)
        elif self._ui_ms < 0.7 * UI_FRAME_MS:  # time to spare: the preview comes back
            if self._interval <= 0.0:
                self._raise_scale()
            self._interval = max(0.0, self._interval / 1.5 - 0.01)
            self.sim.share = min(most, self.sim.share * 1.3 + 0.02)

    def _lower_scale(self) -> None:
        steps = [s for s in SCALES if s <= self.scale + 1e-9]
        if self.auto_scale and self.auto_level + 1 < len(steps):
            self.auto_level += 1
            self._size_asked = (self._render_size(), 0.0)

    def _raise_scale(self) -> None:
        if self.auto_scale and self.auto_level > 0 and self.fps > 20:
            self.auto_level -= 1
            self._size_asked = (self._render_size(), 0.0)

    def render(self, finish: bool = True, frame: _Frame | None = None) -> bool:
        """Draw ``frame`` (default: the player's state now) in Dear PyGui's context (no side
        context, tests); False when there is nothing to draw. finish=False leaves the
        particles' composite for :meth:`finish`."""
        if self.ctx is None or self.player is None:
            return False
        if frame is None:
            with self.sim._lock:
                frame = _Frame(self.player.batches(self.eye()))
        from game.render.context import RenderTarget

        self.scene.eye = self.eye()
        self.scene.target = self.target
        t0 = time.perf_counter()
        if self._surface is not None:
            targets = self._surface.targets
            self._drawing = targets[0] if targets else _target_of(self._surface.textures[self._surface.front])
        else:
            if self._own_target is None or self._own_target.size != self.size:
                self._own_target = RenderTarget(self.ctx, self.size, hdr=False)
            self._drawing = self._own_target
        self.scene.draw(self.ctx, frame, self._drawing, defer_particles=True)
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
        """The frame the widget shows, as (H, W, 4) uint8, top row first (tests, screenshots)."""
        if self._surface is not None and self._surface.targets:
            target = self._surface.targets[self._surface.front]
            if self.side is not None:
                self.side.enter()
                try:
                    return target.read()
                finally:
                    self.side.leave()
            return target.read()
        if self._own_target is not None:
            return self._own_target.read()
        return np.zeros((self.size[1], self.size[0], 4), np.uint8)
