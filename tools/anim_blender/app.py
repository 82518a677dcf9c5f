"""``sweetwater-anim [MODEL_DIR]``: the animation blender window (Dear PyGui).

The editing model lives in ``document.py`` (settings, undo, save) and ``mix.py``
(playback); this module only lays out widgets, forwards their callbacks and draws the
preview (``viewport.py``) every frame. Callbacks run on the main thread
(``manual_callback_management``) because the preview's GL work must stay there.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Callable

import dearpygui.dearpygui as dpg

from tools.anim_blender.document import AnimDocument, DocumentError
from tools.anim_blender.mix import Mix
from tools.anim_blender.viewport import Viewport

DEFAULT_OUT = "build/assets"
ERROR_COLOUR = (255, 110, 100, 255)
OK_COLOUR = (170, 220, 170, 255)
LEFT_WIDTH = 440


def _c255(rgb) -> tuple[int, int, int, int]:
    return (int(rgb[0] * 255), int(rgb[1] * 255), int(rgb[2] * 255), 255)


class AnimBlender:
    """The window: an animation table, a joint tree, the preview and the mix panel."""

    def __init__(self, out_root: str | Path = DEFAULT_OUT, preview_size=(512, 512)) -> None:
        self.out_root = Path(out_root)
        self.doc: AnimDocument | None = None
        self.mix: Mix | None = None
        self.viewport = Viewport(preview_size)
        self.selected: str | None = None
        self.status = ""
        self.status_is_error = False
        self._pending: Callable[[], None] | None = None
        self._applied_revision = -1
        self._preview_pending = False
        self._frames = 0
        self._last_time = time.perf_counter()
        self._fps_t0, self._fps_frames, self.fps = time.perf_counter(), 0, 0.0
        self._drag_last: tuple[float, float] | None = None
        self._drag_mode: str | None = None

    # ------------------------------------------------------------------ building
    def build(self) -> None:
        dpg.create_context()
        dpg.configure_app(manual_callback_management=True)
        dpg.create_viewport(title="Sweet Water animation blender", width=1320, height=860,
                            disable_close=True)
        w, h = self.viewport.size
        with dpg.texture_registry():
            dpg.add_raw_texture(w, h, self.viewport.pixels, format=dpg.mvFormat_Float_rgba, tag="preview_tex")
        dpg.add_file_dialog(show=False, callback=self._on_open_dialog, tag="open_dialog", width=640,
                            height=420, directory_selector=True, label="Open a model folder")
        with dpg.window(tag="main", no_scrollbar=True):
            with dpg.menu_bar():
                with dpg.menu(label="File"):
                    dpg.add_menu_item(label="Open model folder...  O", tag="menu_open", callback=self.ask_open)
                    dpg.add_menu_item(label="Save  Ctrl+S", tag="menu_save", callback=self.save)
                    dpg.add_menu_item(label="Quit", tag="menu_quit", callback=self.request_quit)
                with dpg.menu(label="Edit"):
                    dpg.add_menu_item(label="Undo  Ctrl+Z", tag="menu_undo", callback=self.undo)
                    dpg.add_menu_item(label="Redo  Ctrl+Y", tag="menu_redo", callback=self.redo)
            dpg.add_text("", tag="status", wrap=1280)
            with dpg.group(horizontal=True):
                with dpg.child_window(width=LEFT_WIDTH, tag="left"):
                    dpg.add_text("Animations  (tick to add to the mix; click a name to edit its joints)")
                    dpg.add_group(tag="anim_panel")
                    dpg.add_separator()
                    dpg.add_text("Prioritized joints", tag="joints_title")
                    with dpg.group(horizontal=True):
                        dpg.add_input_text(tag="joint_filter", hint="filter joints", width=200,
                                           callback=self._on_filter)
                        dpg.add_button(label="all", tag="joints_all", callback=lambda: self._set_all(True))
                        dpg.add_button(label="none", tag="joints_none", callback=lambda: self._set_all(False))
                    with dpg.child_window(tag="joint_panel", border=False):
                        pass
                with dpg.group():
                    dpg.add_image("preview_tex", tag="preview_image", width=w, height=h)
                    with dpg.group(horizontal=True):
                        dpg.add_button(label="pause", tag="play_all", width=70, callback=self.toggle_play)
                        dpg.add_button(label="restart", tag="restart", callback=self.restart)
                        dpg.add_checkbox(label="skeleton", tag="show_skeleton", default_value=True,
                                         callback=lambda s, v: setattr(self.viewport, "show_skeleton", bool(v)))
                        dpg.add_checkbox(label="shadows", tag="show_shadows", default_value=True,
                                         callback=lambda s, v: setattr(self.viewport, "show_shadows", bool(v)))
                        dpg.add_button(label="reset view", tag="reset_view", callback=self._reset_view)
                    dpg.add_text("left drag: orbit   right drag: pan   wheel: zoom   "
                                 "Space: play/pause   R: restart", color=(150, 150, 160, 255))
                    dpg.add_text("", tag="stats")
                with dpg.child_window(tag="right", width=-1):
                    dpg.add_text("Mix  (skeleton colours: which animation drives each joint)")
                    dpg.add_group(tag="mix_panel")
        with dpg.window(label="Unsaved changes", modal=True, show=False, tag="discard_prompt", no_close=True,
                        width=380, height=120, pos=(500, 300)):
            dpg.add_text("This model has unsaved changes.", tag="prompt_text")
            with dpg.group(horizontal=True):
                dpg.add_button(label="Save", tag="prompt_save", callback=lambda: self._resolve_prompt("save"))
                dpg.add_button(label="Discard", tag="prompt_discard", callback=lambda: self._resolve_prompt("discard"))
                dpg.add_button(label="Cancel", tag="prompt_cancel", callback=lambda: self._resolve_prompt("cancel"))
        with dpg.handler_registry(tag="handlers"):
            dpg.add_mouse_drag_handler(button=dpg.mvMouseButton_Left, tag="drag_left",
                                       callback=lambda s, a: self._on_drag("orbit", a))
            dpg.add_mouse_drag_handler(button=dpg.mvMouseButton_Right, tag="drag_right",
                                       callback=lambda s, a: self._on_drag("pan", a))
            dpg.add_mouse_release_handler(callback=self._end_drag)
            dpg.add_mouse_wheel_handler(callback=self._on_wheel, tag="wheel")
            dpg.add_key_press_handler(dpg.mvKey_S, tag="key_s", callback=lambda: self._ctrl_key(self.save))
            dpg.add_key_press_handler(dpg.mvKey_Z, tag="key_z", callback=lambda: self._ctrl_key(self.undo))
            dpg.add_key_press_handler(dpg.mvKey_Y, tag="key_y", callback=lambda: self._ctrl_key(self.redo))
            dpg.add_key_press_handler(dpg.mvKey_Spacebar, tag="key_space", callback=lambda: self._plain_key(self.toggle_play))
            dpg.add_key_press_handler(dpg.mvKey_R, tag="key_r", callback=lambda: self._plain_key(self.restart))
            dpg.add_key_press_handler(dpg.mvKey_O, tag="key_o", callback=lambda: self._plain_key(self.ask_open))
        dpg.set_exit_callback(self.request_quit)
        dpg.set_primary_window("main", True)

    def _build_model_panels(self) -> None:
        """(Re)make the per-model widgets: animation rows, joint rows, mix tracks."""
        for panel in ("anim_panel", "joint_panel", "mix_panel"):
            dpg.delete_item(panel, children_only=True)
        doc = self.doc
        if doc is None:
            return
        with dpg.table(parent="anim_panel", header_row=True, borders_innerH=True, tag="anim_table",
                       policy=dpg.mvTable_SizingFixedFit, height=min(34 + 24 * len(doc.clips), 330),
                       scrollY=True):
            for label in ("mix", "animation", "priority", "loop", "fade (s)"):
                dpg.add_table_column(label=label)
            for name in doc.animation_names:
                with dpg.table_row():
                    dpg.add_checkbox(tag=f"mix:{name}", user_data=name, callback=self._on_mix)
                    dpg.add_selectable(label=name, tag=f"sel:{name}", user_data=name, width=120,
                                       callback=self._on_select)
                    dpg.add_input_int(tag=f"prio:{name}", user_data=name, width=80, min_value=0, max_value=4,
                                      min_clamped=True, max_clamped=True, callback=self._on_priority)
                    dpg.add_checkbox(tag=f"loop:{name}", user_data=name, callback=self._on_loop)
                    dpg.add_drag_float(tag=f"fade:{name}", user_data=name, width=80, speed=0.005,
                                       min_value=0.0, max_value=10.0, clamped=True, format="%.2f",
                                       callback=self._on_fade)
        for j, joint in enumerate(doc.joint_names):
            with dpg.group(horizontal=True, parent="joint_panel", tag=f"jrow:{j}"):
                dpg.add_spacer(width=4 + 16 * doc.depth[j])
                dpg.add_checkbox(label=joint, tag=f"joint:{j}", user_data=j, callback=self._on_joint)
                if doc.children[j]:
                    dpg.add_button(label="subtree", tag=f"subtree:{j}", user_data=j, small=True,
                                   callback=self._on_subtree)
        for name in doc.animation_names:
            info = doc.clips[name]
            with dpg.group(parent="mix_panel", tag=f"track:{name}", show=False):
                dpg.add_separator()
                with dpg.group(horizontal=True):
                    dpg.add_text(name, tag=f"track_name:{name}", color=_c255(self.mix.colour_of(name)))
                    dpg.add_button(label="pause", tag=f"play:{name}", user_data=name, small=True,
                                   callback=self._on_track_play)
                    dpg.add_button(label="remove", tag=f"remove:{name}", user_data=name, small=True,
                                   callback=lambda s, a, u: self.set_in_mix(u, False))
                dpg.add_slider_float(label="time", tag=f"time:{name}", user_data=name, min_value=0.0,
                                     max_value=max(info.duration, 1e-3), format="%.2f s", width=260,
                                     callback=self._on_scrub)
                dpg.add_slider_float(label="speed", tag=f"speed:{name}", user_data=name, min_value=0.0,
                                     max_value=3.0, default_value=1.0, format="%.2fx", width=260,
                                     callback=self._on_speed)
                dpg.add_progress_bar(tag=f"weight:{name}", width=260, overlay="weight 0.00")
        self.refresh()

    # ------------------------------------------------------------------ state -> widgets
    def set_status(self, text: str, error: bool = False) -> None:
        self.status, self.status_is_error = text, error
        if dpg.does_item_exist("status"):
            dpg.set_value("status", text)
            dpg.configure_item("status", color=ERROR_COLOUR if error else OK_COLOUR)

    def refresh(self) -> None:
        """Put the document's settings into the widgets (after edits, undo, redo, open)."""
        doc = self.doc
        if doc is None:
            return
        for name, s in doc.settings.items():
            dpg.set_value(f"prio:{name}", s.priority)
            dpg.set_value(f"loop:{name}", s.loop)
            dpg.set_value(f"fade:{name}", s.fade)
            dpg.set_value(f"sel:{name}", name == self.selected)
            dpg.set_value(f"mix:{name}", self.mix.tracks[name].active)
        chosen = doc.settings[self.selected].prioritized if self.selected else frozenset()
        for j in range(len(doc.joint_names)):
            dpg.set_value(f"joint:{j}", j in chosen)
        title = f"Prioritized joints of '{self.selected}'" if self.selected else "Prioritized joints"
        if self.selected and not doc.settings[self.selected].explicit:
            title += "  (default: its animated joints)"
        dpg.set_value("joints_title", title)
        dirty = "*" if doc.dirty else ""
        dpg.set_viewport_title(f"{doc.name}{dirty} - Sweet Water animation blender")

    # ------------------------------------------------------------------ edits
    def edit(self, action: Callable[[], Any]) -> bool:
        """Run a document edit; a refused one shows its line and changes nothing."""
        if self.doc is None:
            return False
        try:
            action()
        except DocumentError as exc:
            self.set_status(str(exc), error=True)
            self.refresh()
            return False
        self.refresh()
        return True

    def _on_priority(self, sender, value, name) -> None:
        self.edit(lambda: self.doc.set_priority(name, int(value)))

    def _on_loop(self, sender, value, name) -> None:
        self.edit(lambda: self.doc.set_loop(name, bool(value)))

    def _on_fade(self, sender, value, name) -> None:
        self.edit(lambda: self.doc.set_fade(name, float(value), merge=True))

    def _on_select(self, sender, value, name) -> None:
        self.select(name)

    def select(self, name: str) -> None:
        self.selected = name
        self.refresh()

    def _on_joint(self, sender, value, joint) -> None:
        if self.selected is None:
            self.set_status("select an animation first (click its name)", error=True)
            self.refresh()
            return
        self.edit(lambda: self.doc.set_joint(self.selected, int(joint), bool(value)))

    def _on_subtree(self, sender, value, joint) -> None:
        """Toggle the joint and everything below it: all on, unless all are on already."""
        if self.selected is None:
            self.set_status("select an animation first (click its name)", error=True)
            return
        below = self.doc.subtree(int(joint))
        on = not all(j in self.doc.settings[self.selected].prioritized for j in below)
        self.edit(lambda: self.doc.set_subtree(self.selected, int(joint), on))

    def _set_all(self, on: bool) -> None:
        if self.selected is None or self.doc is None:
            return
        self.edit(lambda: self.doc.set_joints(self.selected, list(range(len(self.doc.joint_names))), on))

    def _on_filter(self, sender, text) -> None:
        self.filter_joints(str(text))

    def filter_joints(self, text: str) -> None:
        """Show only the joints whose names contain the text (any case)."""
        needle = text.strip().lower()
        for j, name in enumerate(self.doc.joint_names if self.doc else []):
            dpg.configure_item(f"jrow:{j}", show=not needle or needle in name.lower())

    def undo(self) -> None:
        if self.doc is not None:
            label = self.doc.undo()
            self.set_status(f"undid {label}" if label else "nothing to undo")
            self.refresh()

    def redo(self) -> None:
        if self.doc is not None:
            label = self.doc.redo()
            self.set_status(f"redid {label}" if label else "nothing to redo")
            self.refresh()

    # ------------------------------------------------------------------ transport
    def _on_mix(self, sender, value, name) -> None:
        self.set_in_mix(name, bool(value))

    def set_in_mix(self, name: str, on: bool) -> None:
        if self.mix is None:
            return
        self.mix.set_active(name, on)
        dpg.set_value(f"mix:{name}", on)
        dpg.configure_item(f"track:{name}", show=on)

    def _on_track_play(self, sender, value, name) -> None:
        paused = not self.mix.tracks[name].paused
        self.mix.set_paused(name, paused)
        dpg.configure_item(f"play:{name}", label="play" if paused else "pause")

    def _on_scrub(self, sender, value, name) -> None:
        self.mix.scrub(name, float(value))
        self.set_in_mix(name, True)

    def _on_speed(self, sender, value, name) -> None:
        self.mix.set_speed(name, float(value))

    def toggle_play(self) -> None:
        if self.mix is None:
            return
        self.mix.playing = not self.mix.playing
        dpg.configure_item("play_all", label="pause" if self.mix.playing else "play")

    def restart(self) -> None:
        if self.mix is not None:
            self.mix.restart()

    def _reset_view(self) -> None:
        self.viewport.camera.reset()

    # ------------------------------------------------------------------ mouse and keys
    def _on_drag(self, mode: str, app_data) -> None:
        """Orbit (left) or pan (right) while a drag that started on the preview goes on;
        app_data: button, dx, dy since the press."""
        dx, dy = float(app_data[1]), float(app_data[2])
        if self._drag_mode is None:
            if not dpg.is_item_hovered("preview_image"):
                return
            self._drag_mode, self._drag_last = mode, (0.0, 0.0)
        if self._drag_mode != mode:
            return
        last = self._drag_last or (0.0, 0.0)
        step_x, step_y = dx - last[0], dy - last[1]
        self._drag_last = (dx, dy)
        if mode == "orbit":
            self.viewport.camera.orbit(step_x, step_y)
        else:
            self.viewport.camera.pan(step_x, step_y, self.viewport.size[1])

    def _end_drag(self) -> None:
        self._drag_mode = self._drag_last = None

    def _on_wheel(self, sender, steps) -> None:
        if dpg.is_item_hovered("preview_image"):
            self.viewport.camera.zoom(float(steps))

    def _ctrl_down(self) -> bool:
        return dpg.is_key_down(dpg.mvKey_LControl) or dpg.is_key_down(dpg.mvKey_RControl)

    def _ctrl_key(self, action: Callable[[], Any]) -> None:
        if self._ctrl_down():
            action()

    def _plain_key(self, action: Callable[[], Any]) -> None:
        """Single-key shortcuts, except while typing in the filter or with Ctrl held."""
        if not self._ctrl_down() and not dpg.is_item_active("joint_filter"):
            action()

    # ------------------------------------------------------------------ files
    def guard(self, action: Callable[[], None], what: str) -> None:
        """Run ``action`` now, or after asking when there are unsaved changes."""
        if self.doc is None or not self.doc.dirty:
            action()
            return
        self._pending = action
        dpg.set_value("prompt_text", f"'{self.doc.name}' has unsaved changes. Save them before {what}?")
        dpg.configure_item("discard_prompt", show=True)

    def _resolve_prompt(self, choice: str) -> None:
        dpg.configure_item("discard_prompt", show=False)
        action, self._pending = self._pending, None
        if choice == "save" and not self.save():
            return
        if choice in ("save", "discard") and action is not None:
            action()

    def request_quit(self) -> None:
        self.guard(dpg.stop_dearpygui, "closing")

    def ask_open(self) -> None:
        dpg.show_item("open_dialog")

    def _on_open_dialog(self, sender, app_data) -> None:
        path = app_data.get("file_path_name") if isinstance(app_data, dict) else None
        if path:
            self.open_model(path)

    def open_model(self, folder: str | Path) -> None:
        """Open a model folder, asking first when the current one has unsaved changes."""
        self.guard(lambda: self.load(folder), "opening another model")

    def load(self, folder: str | Path) -> bool:
        """Open a model folder now; a bad one shows its error and keeps the current model."""
        from game.assets.model import load_model
        from game.assets.pack import PackError, encode_pack, load_pack_bytes
        try:
            doc = AnimDocument.open(folder)
            model = load_model(load_pack_bytes(encode_pack(doc.meta, doc.arrays), name=str(doc.folder)))
        except DocumentError as exc:
            self.set_status(str(exc), error=True)
            return False
        except PackError as exc:
            self.set_status(f"{folder}: {exc}", error=True)
            return False
        self.doc = doc
        self.mix = Mix(model, doc.settings)
        self._applied_revision = doc.revision
        self.viewport.set_model(model)
        names = doc.animation_names
        self.selected = next((n for n in names if doc.settings[n].priority > 0), names[0])
        self._build_model_panels()
        first = "idle" if "idle" in names else names[0]
        self.set_in_mix(first, True)
        warn = f" ({len(doc.warnings)} warnings: {doc.warnings[0]})" if doc.warnings else ""
        self.set_status(f"opened {doc.folder}: {len(doc.joint_names)} joints, "
                        f"{len(names)} animations{warn}")
        return True

    def save(self) -> bool:
        if self.doc is None:
            return False
        try:
            pack = self.doc.save(self.out_root)
        except DocumentError as exc:
            self.set_status(str(exc), error=True)
            self.refresh()
            return False
        self.set_status(f"saved {self.doc.toml_path.name} and rebuilt {pack}")
        self.refresh()
        return True

    # ------------------------------------------------------------------ frame loop
    def frame(self) -> None:
        """One editor frame: callbacks, settings to the mix, playback, preview, draw."""
        dpg.run_callbacks(dpg.get_callback_queue())
        now = time.perf_counter()
        dt, self._last_time = min(now - self._last_time, 0.1), now
        if self._frames > 0:
            self.viewport.attach()
            if self.viewport.error and self.status != self.viewport.error:
                self.set_status(self.viewport.error, error=True)
        if self.mix is not None and self.doc is not None:
            if self._applied_revision != self.doc.revision:
                self._applied_revision = self.doc.revision
                self.mix.apply_settings(self.doc.settings)
            self.mix.advance(dt)
            if self._preview_pending:    # drawn last frame: read it now (pipelined)
                dpg.set_value("preview_tex", self.viewport.collect())
            self._preview_pending = bool(self.viewport.render(self.mix, collect=False))
            self._update_tracks()
        dpg.render_dearpygui_frame()
        self._frames += 1
        self._fps_frames += 1
        elapsed = time.perf_counter() - self._fps_t0
        if elapsed > 0.5:
            self.fps, self._fps_t0, self._fps_frames = self._fps_frames / elapsed, time.perf_counter(), 0

    def _update_tracks(self) -> None:
        mix = self.mix
        for name in mix.names:
            if not mix.tracks[name].active:
                continue
            if not dpg.is_item_active(f"time:{name}"):
                dpg.set_value(f"time:{name}", mix.time(name))
            w = mix.weight(name)
            dpg.set_value(f"weight:{name}", w)
            dpg.configure_item(f"weight:{name}", overlay=f"weight {w:.2f}")
        dpg.set_value("stats", f"{self.fps:.0f} fps   preview {self.viewport.render_ms:.1f} ms   "
                               f"{len(mix.animator.instances)} playing")

    def show(self) -> None:
        dpg.setup_dearpygui()
        dpg.show_viewport()

    def run(self) -> None:
        self.show()
        while dpg.is_dearpygui_running():
            self.frame()
        dpg.destroy_context()


def main(argv: list[str] | None = None) -> int:
    """``sweetwater-anim [MODEL_DIR] [--out BUILD_ASSETS]``."""
    parser = argparse.ArgumentParser(prog="sweetwater-anim",
                                     description="Edit a model's animation priorities, prioritized "
                                                 "joints and fades, with a live preview.")
    parser.add_argument("model_dir", nargs="?", help="a model source folder, e.g. assets_src/models/soldier")
    parser.add_argument("--out", default=DEFAULT_OUT,
                        help=f"where saving rebuilds the pack: OUT/models/NAME.swpak (default {DEFAULT_OUT})")
    parser.add_argument("--preview-size", type=int, default=512, help="preview pixels a side (default 512)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if not 64 <= args.preview_size <= 2048:
        parser.error("--preview-size must be 64..2048")
    editor = AnimBlender(args.out, (args.preview_size, args.preview_size))
    editor.build()
    if args.model_dir:
        editor.load(args.model_dir)       # a bad folder shows its error in the window
    else:
        editor.set_status("open a model folder (File > Open, or O)")
    editor.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
