"""The game in a pyglet window: OpenGL 3.3 core, input, the fixed-step loop, audio.

Simulation steps are fixed (1/60 s) and consumed from an accumulator of real time;
each drawn frame is interpolated between the last two steps by the leftover fraction,
so the game runs the same at 30, 60 or 144 frames a second.

The window never opens larger than the screen (a ``--size`` that does not fit is
scaled down, keeping its shape), and the quality tier follows the GL renderer
(game/render/quality.py): on a software rasterizer the 3D frame is drawn smaller and
scaled up under a window-sized HUD (game/render/present.py).
"""

from __future__ import annotations

import logging
import time
from collections import deque
from pathlib import Path
from typing import TYPE_CHECKING

from game.app.session import GameOptions, Session
from game.engine.events import Action, Group, InputSnapshot, attach_controller, attach_window, to_player_input
from game.physics.world import STEP

if TYPE_CHECKING:
    from game.render.present import ScaledOutput

log = logging.getLogger(__name__)
MAX_STEPS_PER_FRAME = 5  # after a long stall, slow down instead of spiralling
SCREEN_MARGIN = (0, 64)  # room the window manager takes (title bar, panel), in pixels
FPS_WINDOW = 1.0  # seconds of frames the stats line's frame rate is counted over


def fit_to_screen(
    size: tuple[int, int], screen: tuple[int, int], margin: tuple[int, int] = SCREEN_MARGIN
) -> tuple[int, int]:
    """``size`` scaled down to fit the screen (less ``margin``), keeping its shape; as is
    when it fits."""
    room = (max(1, screen[0] - margin[0]), max(1, screen[1] - margin[1]))
    factor = min(room[0] / size[0], room[1] / size[1], 1.0)
    if factor >= 1.0:
        return (int(size[0]), int(size[1]))
    return (max(1, int(size[0] * factor)), max(1, int(size[1] * factor)))


def screen_size() -> tuple[int, int] | None:
    """The default screen's size in pixels (None when pyglet cannot say)."""
    import pyglet

    try:
        screen = pyglet.display.get_display().get_default_screen()
    except Exception as exc:  # no screen information: the size is used as asked
        log.info("screen size unknown: %s", exc)
        return None
    return (int(screen.width), int(screen.height))


class WindowApp:
    def __init__(self, args: GameOptions) -> None:
        import pyglet

        from game.engine.settings import load_settings, save_settings
        from game.render.context import RenderTarget, wrap_window_context

        self.args = args
        self.settings = load_settings()
        self._save_settings = save_settings
        self.screen = screen_size()
        w, h = args.size or self.settings.video.resolution
        size = self._fitted((int(w), int(h)), "--size" if args.size else "settings")
        self._resolution = tuple(self.settings.video.resolution)  # what Settings showed at start
        config = pyglet.gl.Config(  # type: ignore[abstract]  # the platform's concrete Config at run time
            major_version=3, minor_version=3, forward_compatible=True, double_buffer=True, depth_size=24
        )
        self.window = pyglet.window.Window(
            width=size[0],
            height=size[1],
            caption="Sweet Water",
            resizable=True,
            config=config,
            vsync=self.settings.video.vsync,
            fullscreen=args.fullscreen or self.settings.video.fullscreen,
        )
        self.ctx = wrap_window_context()
        from game.render.quality import choose_quality

        renderer = self.ctx.info.get("GL_RENDERER", "?")
        self.quality, line = choose_quality(renderer, args.quality)
        # one line, shown by default when the tier was lowered for this machine
        log.log(logging.WARNING if self.quality.name != "full" else logging.INFO, "%s", line)
        self.session = Session(
            self.ctx,
            args.assets,
            args.seed,
            "title",
            args.debug_view or self.settings.gameplay.debug_view,
            quality=self.quality,
        )
        self.session.show_stats = self.settings.gameplay.show_fps
        self.session.flow.settings = self.settings
        self.session.flow.on_settings_changed = self.apply_settings
        if args.level:
            self.session.flow.start_level(args.level)
        # the window's own handler first: pushed handlers run last-pushed first, so the
        # mapper below sees every key (Esc included) before this one stops pyglet closing
        self.window.push_handlers(on_draw=self.on_draw, on_close=self.on_close, on_key_press=self.on_key_press)
        self.mapper = self.settings.controls.mapper()  # one mapper for the session: rebinding updates it
        attach_window(self.mapper, self.window)
        self._controllers = []
        try:
            for controller in pyglet.input.get_controllers():
                controller.open()
                attach_controller(self.mapper, controller)
                self._controllers.append(controller)
        except Exception as exc:  # no joystick support on this machine: keyboard only
            log.info("no gamepads: %s", exc)
        self.audio = self._open_audio()
        self.target: RenderTarget | None = None
        self.output: ScaledOutput | None = None  # when the 3D frame is drawn smaller than the window
        self._RenderTarget = RenderTarget
        self.accumulator = 0.0
        self.last = time.perf_counter()
        self.frame_times: list[float] = []
        self._frame_starts: deque[float] = deque()

    def _open_audio(self):
        try:
            from game.engine.audio import create_audio

            audio = create_audio(self.settings.audio, asset_root=self.args.assets)
        except Exception as exc:  # never let sound stop the game
            log.warning("audio unavailable (%s); playing silently", exc)
            return None
        self.session.attach_audio(audio)
        return audio

    def _fitted(self, size: tuple[int, int], what: str) -> tuple[int, int]:
        """``size`` fitted to the screen, with one logged line when it had to shrink."""
        if self.screen is None:
            return size
        fitted = fit_to_screen(size, self.screen)
        if fitted != size:
            log.warning(
                "%s %dx%d does not fit the %dx%d screen: the window is %dx%d",
                what,
                *size,
                *self.screen,
                *fitted,
            )
        return fitted

    def apply_settings(self) -> None:
        self.session.show_stats = self.settings.gameplay.show_fps  # at once, no restart
        if self.audio is not None:
            a = self.settings.audio
            self.audio.set_volumes(a.master, a.music, a.effects)
        try:
            self.mapper.set_bindings(*self.settings.controls.bindings())
        except ValueError as exc:
            log.warning("key bindings not applied: %s", exc)
        rw, rh = self.settings.video.resolution
        resolution = (int(rw), int(rh))
        if resolution != self._resolution and not self.window.fullscreen:  # only a change the player made
            self.window.set_size(*self._fitted(resolution, "resolution"))
        self._resolution = resolution
        self.window.set_fullscreen(self.settings.video.fullscreen)
        self._save_settings(self.settings)

    def on_key_press(self, symbol, modifiers):
        import pyglet

        from game.engine.events import key_name

        if self.session.flow.awaiting_key is not None:
            self.session.flow.capture_key(key_name(symbol))
            self.mapper.release_all()
            self.mapper.drop_presses()
            return pyglet.event.EVENT_HANDLED
        if symbol == pyglet.window.key.ESCAPE:
            return pyglet.event.EVENT_HANDLED  # handled as an action, never closes the window
        return None

    def handle_actions(self, snapshot: InputSnapshot) -> None:
        """Global keys, then every press in the order it came (a menu never drops one)."""
        flow = self.session.flow
        for actions in snapshot.presses:
            # one key may be Pause in play and Back in menus: the screen's own group first, and
            # one action per press (Esc must not pause and then, as Back, resume at once)
            live = Group.GAMEPLAY if flow.screen == "playing" else Group.MENU
            for action in sorted(actions, key=lambda a: a.group not in (live, Group.GLOBAL)):
                if self._handle_press(action):
                    break
            if flow.quit_requested:
                self.window.close()
                return

    def _handle_press(self, action: Action) -> bool:
        """Do what ``action`` means on the current screen; False when it means nothing there."""
        flow = self.session.flow
        if action is Action.DEBUG_VIEW:
            self.session.debug_view = not self.session.debug_view
        elif action is Action.SCREENSHOT:
            if self.target is None:
                return False
            from game.render.context import save_png

            path = Path.home() / f"sweetwater-{time.strftime('%Y%m%d-%H%M%S')}.png"
            save_png((self.output or self.target).read(), path)
            flow.messages.add(f"Screenshot saved: {path.name}", flow.world.time if flow.world else 0.0)
        elif flow.screen == "playing":
            if action is not Action.PAUSE:
                return False  # gameplay actions reach the world through to_player_input
            flow.toggle_pause()
        elif action is Action.MENU_UP:
            flow.menu_move(-1)
        elif action is Action.MENU_DOWN:
            flow.menu_move(1)
        elif action is Action.MENU_SELECT:
            flow.menu_select()
        elif action is Action.MOVE_LEFT:
            flow.menu_adjust(-1)
        elif action is Action.MOVE_RIGHT:
            flow.menu_adjust(1)
        elif action in (Action.MENU_BACK, Action.PAUSE):
            flow.menu_back()
        else:
            return False
        return True

    def on_draw(self) -> None:
        now = time.perf_counter()
        self.accumulator = min(self.accumulator + now - self.last, MAX_STEPS_PER_FRAME * STEP)
        self.last = now
        while self.accumulator >= STEP:
            snapshot = self.mapper.step()
            self.handle_actions(snapshot)
            self.session.step(to_player_input(snapshot), STEP)
            self.accumulator -= STEP
        size = tuple(self.window.get_framebuffer_size())
        render_size = self.quality.render_size(size)
        if self.target is None or self.target.size != render_size:
            if self.target is not None:
                self.target.release()
            self.target = self._RenderTarget(self.ctx, render_size)
        if render_size != size and (self.output is None or self.output.size != size):
            from game.render.present import ScaledOutput

            if self.output is not None:
                self.output.release()
            self.output = ScaledOutput(self.ctx, size)
        elif render_size == size and self.output is not None:
            self.output.release()
            self.output = None
        self.session.fps = self._frame_rate(now)
        self.session.render(self.target, self.accumulator / STEP, output=self.output)
        (self.output or self.target).present(self.ctx.screen)
        self.frame_times.append(time.perf_counter() - now)
        self._frame_starts.append(now)

    def _frame_rate(self, now: float) -> float:
        """Frames drawn over the last second, or over the last two frames when they took
        longer (the stats line's fps)."""
        starts = self._frame_starts
        while len(starts) > 2 and now - starts[0] > FPS_WINDOW:
            starts.popleft()
        if len(starts) < 2:
            return 0.0
        return (len(starts) - 1) / max(starts[-1] - starts[0], 1e-6)

    def on_close(self) -> None:
        if self.audio is not None:
            self.audio.close()
        self.window.close()

    def run(self) -> int:
        import pyglet

        pyglet.clock.schedule_interval(lambda dt: None, 1 / 120.0)  # keep on_draw coming
        pyglet.app.run(interval=1 / 120.0)
        return 0
