"""The game in a pyglet window: OpenGL 3.3 core, input, the fixed-step loop, audio.

Simulation steps are fixed (1/60 s) and consumed from an accumulator of real time;
each drawn frame is interpolated between the last two steps by the leftover fraction,
so the game runs the same at 30, 60 or 144 frames a second.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

from game.app.session import GameOptions, Session
from game.engine.events import Action, attach_controller, attach_window, to_player_input
from game.physics.world import STEP

log = logging.getLogger(__name__)
MAX_STEPS_PER_FRAME = 5  # after a long stall, slow down instead of spiralling


class WindowApp:
    def __init__(self, args: GameOptions) -> None:
        import pyglet

        from game.engine.settings import load_settings, save_settings
        from game.render.context import RenderTarget, wrap_window_context

        self.args = args
        self.settings = load_settings()
        self._save_settings = save_settings
        size = args.size or tuple(self.settings.video.resolution)
        config = pyglet.gl.Config(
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
        self.session = Session(
            self.ctx, args.assets, args.seed, "title", args.debug_view or self.settings.gameplay.debug_view
        )
        self.session.show_stats = self.settings.gameplay.show_fps
        self.session.flow.settings = self.settings
        self.session.flow.on_settings_changed = self.apply_settings
        if args.level:
            self.session.flow.start_level(args.level)
        self.mapper = self.settings.controls.mapper()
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
        self.target = None
        self._RenderTarget = RenderTarget
        self.accumulator = 0.0
        self.last = time.perf_counter()
        self.frame_times: list[float] = []
        self.window.push_handlers(on_draw=self.on_draw, on_close=self.on_close, on_key_press=self.on_key_press)

    def _open_audio(self):
        try:
            from game.engine.audio import create_audio

            audio = create_audio(self.settings.audio, asset_root=self.args.assets)
        except Exception as exc:  # never let sound stop the game
            log.warning("audio unavailable (%s); playing silently", exc)
            return None
        self.session.attach_audio(audio)
        return audio

    def apply_settings(self) -> None:
        if self.audio is not None:
            a = self.settings.audio
            self.audio.set_volumes(a.master, a.music, a.effects)
        try:
            self.mapper = self.settings.controls.mapper()
            attach_window(self.mapper, self.window)
        except ValueError as exc:
            log.warning("key bindings not applied: %s", exc)
        w, h = self.settings.video.resolution
        if not self.window.fullscreen and (self.window.width, self.window.height) != (w, h):
            self.window.set_size(w, h)
        self.window.set_fullscreen(self.settings.video.fullscreen)
        self._save_settings(self.settings)

    def on_key_press(self, symbol, modifiers):
        import pyglet

        from game.engine.events import key_name

        if self.session.flow.awaiting_key is not None:
            self.session.flow.capture_key(key_name(symbol))
            self.mapper.release_all()
            return pyglet.event.EVENT_HANDLED
        if symbol == pyglet.window.key.ESCAPE:
            return pyglet.event.EVENT_HANDLED  # handled as an action, never closes the window
        return None

    def handle_actions(self, snapshot) -> None:
        flow = self.session.flow
        if snapshot.was_pressed(Action.DEBUG_VIEW):
            self.session.debug_view = not self.session.debug_view
        if snapshot.was_pressed(Action.SCREENSHOT) and self.target is not None:
            from game.render.context import save_png

            path = Path.home() / f"sweetwater-{time.strftime('%Y%m%d-%H%M%S')}.png"
            save_png(self.target.read(), path)
            flow.messages.add(f"Screenshot saved: {path.name}", flow.world.time if flow.world else 0.0)
        if flow.screen == "playing":
            if snapshot.was_pressed(Action.PAUSE):
                flow.toggle_pause()
            return
        if snapshot.was_pressed(Action.MENU_UP):
            flow.menu_move(-1)
        if snapshot.was_pressed(Action.MENU_DOWN):
            flow.menu_move(1)
        if snapshot.was_pressed(Action.MENU_SELECT):
            flow.menu_select()
        if snapshot.was_pressed(Action.MOVE_LEFT):
            flow.menu_adjust(-1)
        if snapshot.was_pressed(Action.MOVE_RIGHT):
            flow.menu_adjust(1)
        if snapshot.was_pressed(Action.MENU_BACK) or snapshot.was_pressed(Action.PAUSE):
            flow.menu_back()
        if flow.quit_requested:
            self.window.close()

    def on_draw(self) -> None:
        now = time.perf_counter()
        self.accumulator = min(self.accumulator + now - self.last, MAX_STEPS_PER_FRAME * STEP)
        self.last = now
        while self.accumulator >= STEP:
            snapshot = self.mapper.step()
            self.handle_actions(snapshot)
            self.session.step(to_player_input(snapshot), STEP)
            self.accumulator -= STEP
        size = self.window.get_framebuffer_size()
        if self.target is None or self.target.size != tuple(size):
            if self.target is not None:
                self.target.release()
            self.target = self._RenderTarget(self.ctx, size)
        self.session.render(self.target, self.accumulator / STEP)
        self.target.present(self.ctx.screen)
        self.frame_times.append(time.perf_counter() - now)

    def on_close(self) -> None:
        if self.audio is not None:
            self.audio.close()
        self.window.close()

    def run(self) -> int:
        import pyglet

        pyglet.clock.schedule_interval(lambda dt: None, 1 / 120.0)  # keep on_draw coming
        pyglet.app.run(interval=1 / 120.0)
        return 0
