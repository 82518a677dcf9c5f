"""``sweetwater-anim [MODEL_DIR]``: the animation blender window (Dear PyGui).

The editing model lives in ``document.py`` (settings, undo, save) and ``mix.py``
(playback), the widgets in ``layout.py``; this module is the controller: it turns
callbacks into edits and transport changes, and runs the frame loop that draws the
preview (``viewport.py``). Callbacks run on the main thread
(``manual_callback_management``) because the preview's GL work must stay there.
"""

from __future__ import annotations

import os
import shlex
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
import dearpygui.dearpygui as dpg

from game.engine.cli import (
    CONTEXT_SETTINGS,
    common_options,
    console_logging,
    help_epilog,
    require_display,
    run,
    verbosity_options,
)
from game.engine.userfiles import DEFAULT_ASSETS, default_assets
from tools.anim_blender.budget import PreviewBudget
from tools.anim_blender.document import AnimDocument, DocumentError
from tools.anim_blender.folder_dialog import FolderDialog
from tools.anim_blender.layout import build_model_panels, build_window, srgb255
from tools.anim_blender.mix import Mix
from tools.anim_blender.mix_memory import MixChoice, MixMemory
from tools.anim_blender.viewport import Viewport
from tools.editor_loop import EditorLoop
from tools.editor_prompts import UnsavedChangesPrompt

DEFAULT_OUT = DEFAULT_ASSETS  # under the working folder, like the game's --assets
ERROR_COLOUR = (255, 110, 100, 255)
OK_COLOUR = (170, 220, 170, 255)
# per-animation widgets whose values a user types or drags: Ctrl+Z / Ctrl+Y end their
# editing first, so the field cannot write its stale text back over the undo
VALUE_FIELDS = ("prio", "fade", "time", "speed")
TEXT_FIELDS = ("joint_filter", "open_dialog:path", "save_as_dialog:path")
MODALS = ("open_dialog", "save_as_dialog", "discard_prompt")
FIRST_DRAW_FRAMES = 2  # frames drawn after opening before the (slow) first upload
CHAR_PX = 7  # Dear PyGui's default font: pixels a character


class AnimBlender(EditorLoop):
    """The window: an animation table, a joint tree, the preview and the mix panel."""

    def __init__(
        self, out_root: str | Path = DEFAULT_OUT, preview_size=(512, 512), memory: MixMemory | None = None
    ) -> None:
        self.out_root = Path(out_root)
        self.doc: AnimDocument | None = None
        self.mix: Mix | None = None
        self.viewport = Viewport(preview_size)
        self.selected: str | None = None
        self.status = ""
        self.status_is_error = False
        self.prompt = UnsavedChangesPrompt(
            is_dirty=lambda: self.doc is not None and self.doc.dirty,
            name=lambda: self.doc.name if self.doc is not None else "",
            save=self.save,
        )
        self._applied_revision = -1
        self._preview_error_shown = False
        self._frames = 0
        self._last_time = time.perf_counter()
        self._fps_t0, self._fps_frames, self.fps = time.perf_counter(), 0, 0.0
        self._drag_last: tuple[float, float] | None = None
        self._drag_mode: str | None = None
        self.budget = PreviewBudget()
        self.memory = memory if memory is not None else MixMemory()
        self._released_field: str | None = None  # a field whose editing Ctrl+Z/Y ended
        self._frames_since_load = 0
        self._preview_shown = False  # the image shows the drawn preview, not a placeholder
        self._drew_last = False
        self._counted_last = True
        self.open_dialog = FolderDialog("open_dialog", "Open a model folder", "Open", self._open_chosen)
        self.save_as_dialog = FolderDialog(
            "save_as_dialog", "Save as a new model folder", "Save as", self._save_as_chosen, must_exist=False
        )

    # ------------------------------------------------------------------ building
    def build(self) -> None:
        build_window(self)

    def _build_model_panels(self) -> None:
        build_model_panels(self)
        self.refresh()

    # ------------------------------------------------------------------ state -> widgets
    def set_status(self, text: str, error: bool = False) -> None:
        self.status, self.status_is_error = text, error
        if dpg.does_item_exist("status"):
            dpg.set_value("status", text)
            dpg.configure_item("status", color=ERROR_COLOUR if error else OK_COLOUR)

    @property
    def document(self) -> AnimDocument:
        """The open document, for what runs only with one open (edits, mix widgets' callbacks)."""
        assert self.doc is not None, "no model open"
        return self.doc

    @property
    def active_mix(self) -> Mix:
        """The open model's mix (made with the document), for what runs only with one open."""
        assert self.mix is not None, "no model open"
        return self.mix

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
            dpg.set_value(f"mix:{name}", self.active_mix.tracks[name].active)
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

    def on_priority(self, sender, value, name) -> None:
        self.edit(lambda: self.document.set_priority(name, int(value)))

    def on_loop(self, sender, value, name) -> None:
        self.edit(lambda: self.document.set_loop(name, bool(value)))

    def on_fade(self, sender, value, name) -> None:
        self.edit(lambda: self.document.set_fade(name, float(value), merge=True))

    def on_select(self, sender, value, name) -> None:
        self.select(name)

    def select(self, name: str) -> None:
        self.selected = name
        self.refresh()

    def on_joint(self, sender, value, joint) -> None:
        if self.selected is None:
            self.set_status("select an animation first (click its name)", error=True)
            self.refresh()
            return
        selected = self.selected
        self.edit(lambda: self.document.set_joint(selected, int(joint), bool(value)))

    def on_subtree(self, sender, value, joint) -> None:
        """Toggle the joint and everything below it: all on, unless all are on already."""
        if self.selected is None:
            self.set_status("select an animation first (click its name)", error=True)
            return
        selected = self.selected
        below = self.document.subtree(int(joint))
        on = not all(j in self.document.settings[selected].prioritized for j in below)
        self.edit(lambda: self.document.set_subtree(selected, int(joint), on))

    def set_all(self, on: bool) -> None:
        if self.selected is None or self.doc is None:
            return
        selected = self.selected
        self.edit(lambda: self.document.set_joints(selected, list(range(len(self.document.joint_names))), on))

    def on_filter(self, sender, text) -> None:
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
    def on_mix(self, sender, value, name) -> None:
        self.set_in_mix(name, bool(value))

    def set_in_mix(self, name: str, on: bool) -> None:
        if self.mix is None:
            return
        self.mix.set_active(name, on)
        dpg.configure_item(f"track_name:{name}", color=srgb255(self.mix.colour_of(name)))
        dpg.set_value(f"mix:{name}", on)
        dpg.configure_item(f"track:{name}", show=on)

    def on_track_play(self, sender, value, name) -> None:
        paused = not self.active_mix.tracks[name].paused
        self.active_mix.set_paused(name, paused)
        dpg.configure_item(f"play:{name}", label="play" if paused else "pause")

    def on_scrub(self, sender, value, name) -> None:
        self.set_in_mix(name, True)
        self.active_mix.scrub(name, float(value))

    def on_speed(self, sender, value, name) -> None:
        self.active_mix.set_speed(name, float(value))

    def toggle_play(self) -> None:
        if self.mix is None:
            return
        self.mix.playing = not self.mix.playing
        dpg.configure_item("play_all", label="pause" if self.mix.playing else "play")

    def restart(self) -> None:
        if self.mix is not None:
            self.mix.restart()

    def reset_view(self) -> None:
        self.viewport.camera.reset()

    # ------------------------------------------------------------------ mouse and keys
    def on_drag(self, mode: str, app_data) -> None:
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

    def end_drag(self) -> None:
        self._drag_mode = self._drag_last = None

    def on_wheel(self, sender, steps) -> None:
        if dpg.is_item_hovered("preview_image"):
            self.viewport.camera.zoom(float(steps))

    def _ctrl_down(self) -> bool:
        return dpg.is_key_down(dpg.mvKey_LControl) or dpg.is_key_down(dpg.mvKey_RControl)

    def ctrl_key(self, action: Callable[[], Any]) -> None:
        if self._ctrl_down():
            action()

    def _typing(self) -> bool:
        """A text field has the keyboard, or a dialog is up: single keys are text."""
        if any(dpg.does_item_exist(t) and dpg.is_item_active(t) for t in TEXT_FIELDS):
            return True
        return any(dpg.is_item_shown(t) for t in MODALS)

    def plain_key(self, action: Callable[[], Any]) -> None:
        """Single-key shortcuts, except while typing (the filter, a dialog) or with Ctrl held."""
        if not self._ctrl_down() and not self._typing():
            action()

    def active_field(self) -> str | None:
        """The per-animation value field being edited (has the keyboard), if any."""
        if self.doc is None:
            return None
        for name in self.doc.animation_names:
            for kind in VALUE_FIELDS:
                tag = f"{kind}:{name}"
                if dpg.does_item_exist(tag) and dpg.is_item_active(tag):
                    return tag
        return None

    def history_key(self, action: Callable[[], Any]) -> None:
        """Ctrl+Z / Ctrl+Y: one document step per press, also while a just-edited field
        still has the keyboard. The field's editing ends first (its own text undo and its
        stale text are dropped, :meth:`_drop_field_jobs`), then the widgets show the
        document's values again."""
        if not self._ctrl_down() or any(dpg.is_item_shown(t) for t in MODALS):
            return  # a dialog is up: its text field's own undo, not the document's
        field = self.active_field()
        if field is not None:
            self._released_field = field
            # focusing another panel ends the field's editing (Dear PyGui has no other way)
            dpg.focus_item("right" if field.split(":", 1)[0] in ("prio", "fade") else "left")
        action()

    def _drop_field_jobs(self, jobs: list | None) -> list | None:
        """Callbacks to run this frame: a value field's own reaction to Ctrl+Z / Ctrl+Y
        (its text undo) and anything a released field sends before it lets go are dropped."""
        if not jobs:
            return jobs
        aliases = [dpg.get_item_alias(j[1]) if isinstance(j[1], int) else str(j[1]) for j in jobs]
        history = self._ctrl_down() and any(a in ("key_z", "key_y") for a in aliases)

        def dropped(alias: str) -> bool:
            if alias == self._released_field:
                return True
            return history and alias.split(":", 1)[0] in VALUE_FIELDS

        return [j for j, a in zip(jobs, aliases, strict=True) if not dropped(a)]

    # ------------------------------------------------------------------ files
    def guard(self, action: Callable[[], object], what: str) -> None:
        """Run ``action`` now, or after asking when there are unsaved changes."""
        self.prompt.guard(action, what)

    def resolve_prompt(self, choice: str) -> None:
        self.prompt.resolve(choice)

    def request_quit(self) -> None:
        self.remember_mix()
        self.guard(dpg.stop_dearpygui, "closing")

    def ask_open(self) -> None:
        """File > Open: the folder dialog, in the current model's folder."""
        self.open_dialog.show(self.doc.folder if self.doc is not None else None)

    def _open_chosen(self, folder: Path) -> str | None:
        """The dialog's Open: a bad folder keeps the dialog up with its error line."""
        if self.doc is not None and self.doc.dirty:
            self.open_dialog.hide()  # the unsaved-changes prompt asks next
            self.open_model(folder)
            return None
        return None if self.load(folder) else self.status

    def ask_save_as(self) -> None:
        """File > Save as: a new model folder beside this one (name_copy to start with)."""
        if self.doc is None:
            self.set_status("open a model folder first", error=True)
            return
        self.save_as_dialog.show(self.doc.folder.with_name(f"{self.doc.folder.name}_copy"))

    def _save_as_chosen(self, folder: Path) -> str | None:
        """Copy the model's sources into ``folder``, save the edits there, open it and
        build its pack (named after the new folder); the original stays as it was saved."""
        doc = self.doc
        if doc is None:
            return "no model open"
        try:
            doc.save_as(folder)
        except DocumentError as exc:
            return str(exc)
        choice = self.mix_choice()
        if not self.load(folder, choice):
            return self.status
        return None if self.save() else self.status

    def revert(self) -> None:
        """Back to the last saved settings: one undo step, so Ctrl+Z brings the edits back."""
        if self.doc is None:
            return
        if self.doc.revert():
            self.set_status("reverted to the saved settings (Ctrl+Z brings the edits back)")
        else:
            self.set_status("nothing to revert: no unsaved changes")
        self.refresh()

    def open_model(self, folder: str | Path) -> None:
        """Open a model folder, asking first when the current one has unsaved changes."""
        self.guard(lambda: self.load(folder), "opening another model")

    def load(self, folder: str | Path, choice: MixChoice | None = None) -> bool:
        """Open a model folder now; a bad one shows its error and keeps the current model.
        The mix is ``choice``, else the one this model was last previewed with, else idle."""
        from game.anim.model import load_model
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
        except Exception as exc:  # a compiler bug must not close the editor: report it
            self.set_status(f"{folder}: cannot open: internal error: {type(exc).__name__}: {exc}", error=True)
            return False
        self.remember_mix()
        self.doc = doc
        self.mix = Mix(model, doc.settings)
        self._applied_revision = doc.revision
        self.viewport.set_model(model)
        self._show_placeholder("preview_loading")
        self._frames_since_load = 0
        names = doc.animation_names
        self.selected = next((n for n in names if doc.settings[n].priority > 0), names[0])
        self._build_model_panels()
        choice = choice or self.memory.get(doc.folder, names)
        if choice is None:
            self.set_in_mix("idle" if "idle" in names else names[0], True)
        else:
            self.apply_mix_choice(choice)
        warn = f" ({len(doc.warnings)} warnings: {doc.warnings[0]})" if doc.warnings else ""
        self.set_status(f"opened {doc.folder}: {len(doc.joint_names)} joints, {len(names)} animations{warn}")
        return True

    # ------------------------------------------------------------------ the mix, remembered
    def mix_choice(self) -> MixChoice | None:
        """The current mix: the animations in it (in the order they joined), speeds, pauses."""
        if self.mix is None:
            return None
        tracks = self.mix.tracks
        order = {i.name: i.order for i in self.mix.animator.instances}
        active = sorted((n for n in self.mix.names if tracks[n].active), key=lambda n: order.get(n, 1 << 30))
        speeds = {n: tracks[n].speed for n in self.mix.names if tracks[n].speed != 1.0}
        return MixChoice(active, speeds, [n for n in self.mix.names if tracks[n].paused])

    def apply_mix_choice(self, choice: MixChoice) -> None:
        mix = self.active_mix
        for name, speed in choice.speeds.items():
            mix.set_speed(name, speed)
            dpg.set_value(f"speed:{name}", speed)
        for name in choice.paused:
            mix.set_paused(name, True)
            dpg.configure_item(f"play:{name}", label="play")
        for name in choice.active:
            self.set_in_mix(name, True)

    def remember_mix(self) -> None:
        """Keep the open model's mix for the next time it is opened (this session or later)."""
        choice = self.mix_choice()
        if self.doc is not None and choice is not None and choice.active:
            self.memory.remember(self.doc.folder, choice)

    # ------------------------------------------------------------------ the preview image
    def _show_placeholder(self, tag: str) -> None:
        """Show a placeholder (no model, loading) instead of the preview texture."""
        self._preview_shown = False
        if dpg.does_item_exist("preview_image"):
            dpg.configure_item("preview_image", texture_tag=tag, uv_min=(0.0, 0.0), uv_max=(1.0, 1.0))

    def _show_preview(self) -> None:
        """The preview has drawn: show its texture (the part drawn at the budget's scale)."""
        out = self.viewport.output
        if out is None:
            return
        uv_min, uv_max = self.viewport.shown_uv()
        dpg.configure_item("preview_image", texture_tag=out.shown_tag, uv_min=uv_min, uv_max=uv_max)
        self._preview_shown = True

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
        """One editor frame: callbacks, settings to the mix, playback, preview (within the
        frame budget), draw."""
        dpg.run_callbacks(self._drop_field_jobs(dpg.get_callback_queue()))
        now = time.perf_counter()
        frame_s, self._last_time = now - self._last_time, now
        dt = min(frame_s, 0.1)
        if self._frames > 0:
            self.budget.record(frame_s * 1e3, self._drew_last, now, counted=self._counted_last)
            self.viewport.attach()
        if self._released_field is not None and not dpg.is_item_active(self._released_field):
            self._released_field = None
            self.refresh()  # the field shows the document's value again
        if self.viewport.error and not self._preview_error_shown:
            self._preview_error_shown = True
            self.set_status(self.viewport.error, error=True)
        drew = False
        if self.mix is not None and self.doc is not None:
            if self._applied_revision != self.doc.revision:
                self._applied_revision = self.doc.revision
                self.mix.apply_settings(self.doc.settings)
            self.mix.advance(dt)
            # the panels are drawn (laid out) before the first upload, which takes a while
            if self._frames_since_load >= FIRST_DRAW_FRAMES and self.budget.due(now):
                self.viewport.scale = self.budget.scale
                drew = self.viewport.render(self.mix) is True  # straight into the widget's texture
                if drew:
                    self._show_preview()
            self._update_tracks()
        self._frames_since_load += 1
        self._drew_last, self._counted_last = drew, not self.viewport.last_uploaded
        dpg.render_dearpygui_frame()
        self._frames += 1
        self._fps_frames += 1
        elapsed = time.perf_counter() - self._fps_t0
        if elapsed > 0.5:
            self.fps, self._fps_t0, self._fps_frames = self._fps_frames / elapsed, time.perf_counter(), 0

    # ------------------------------------------------------------------ the command box
    def command_args(self) -> list[str]:
        """The mix as a ``sweetwater-assets preview`` command line (arguments)."""
        name = self.document.name
        pack = _display_path(self.out_root / "models" / f"{name}.swpak")
        args = ["sweetwater-assets", "preview", pack]
        for spec in self.active_mix.cli_specs():
            args += ["--anim", spec]
        return args + ["-o", f"{name}.png"]

    def command_text(self, columns: int) -> str:
        """The command for the box: one argument a line, long words (the pack's path)
        broken after a ``/`` with a backslash-newline, which the shell joins again."""
        args = [shlex.quote(a) for a in self.command_args()]
        lines = [f"{args[0]} {args[1]}"]
        rest, i = [], 2
        while i < len(args):
            if args[i] == "--anim" or args[i] == "-o":
                rest.append(f"{args[i]} {args[i + 1]}")
                i += 2
            else:
                rest.append(args[i])
                i += 1
        lines += ["\\\n".join(_break_word("  " + word, columns - 2)) for word in rest]
        return " \\\n".join(lines)

    def copy_command(self) -> None:
        """The copy button: the command on one line, to paste into a shell."""
        if self.doc is None or self.mix is None:
            return
        dpg.set_clipboard_text(shlex.join(self.command_args()))
        self.set_status("copied the command line")

    def _update_tracks(self) -> None:
        mix = self.active_mix
        for name in mix.names:
            if not mix.tracks[name].active:
                continue
            if not dpg.is_item_active(f"time:{name}"):
                dpg.set_value(f"time:{name}", mix.time(name))
            w = mix.weight(name)
            dpg.set_value(f"weight:{name}", w)
            dpg.configure_item(f"weight:{name}", overlay=f"weight {w:.2f}")
        if not dpg.is_item_active("cli_command"):
            width = dpg.get_item_rect_size("cli_command")[0] or 330
            dpg.set_value("cli_command", self.command_text(max(24, int(width) // CHAR_PX - 3)))
        dpg.set_value("stats", self.stats_line())

    def stats_line(self) -> str:
        """Frame rate, the preview's cost and scale, and what the mix is doing."""
        mix = self.active_mix
        running = [i for i in mix.animator.instances if i.stopping is None]
        paused = sum(1 for i in running if i.paused)
        if not running:
            doing = "nothing in the mix"
        elif not mix.playing:
            doing = f"{len(running)} in the mix, all paused"
        elif paused:
            doing = f"{len(running) - paused} playing, {paused} paused"
        else:
            doing = f"{len(running)} playing"
        scale = f" at {self.viewport.drawn_scale:.0%}" if self.viewport.drawn_scale < 1 else ""
        return f"{self.fps:.0f} fps   preview {self.viewport.render_ms:.1f} ms{scale}   {doing}"


def _display_path(path: Path) -> str:
    """A path as short as it is exact: relative to the working folder when under it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path.resolve()) if not path.is_absolute() else os.path.normpath(path)


def _break_word(text: str, columns: int) -> list[str]:
    """``text`` in pieces of at most ``columns`` characters, broken after a ``/`` where it
    can be (continuation pieces start at column 0: a shell joins them into one word)."""
    pieces = []
    while len(text) > columns:
        cut = text.rfind("/", 0, columns - 1) + 1
        if cut <= 2:
            cut = columns - 1
        pieces.append(text[:cut])
        text = text[cut:]
    return pieces + [text]


PROG = "sweetwater-anim"


@click.command(
    context_settings=CONTEXT_SETTINGS,
    epilog=help_epilog(
        PROG,
        "Relative paths are relative to the working folder. Saving writes MODEL_DIR's\n"
        "NAME.anim.toml and rebuilds OUT/models/NAME.swpak, where the game reads it\n"
        "(sweetwater --assets OUT; both default to $SWEETWATER_ASSETS or build/assets).\n"
        "Needs a display (X11 or Wayland; Xvfb works).",
    ),
)
@click.argument("model_dir", required=False, type=click.Path(file_okay=False, path_type=Path))
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=default_assets,
    show_default="$SWEETWATER_ASSETS or build/assets",
    help="Where saving rebuilds the pack: OUT/models/NAME.swpak.",
)
@click.option(
    "--preview-size",
    type=click.IntRange(64, 2048),
    default=512,
    show_default=True,
    help="Preview pixels a side.",
)
@verbosity_options
@common_options(PROG)
def command(model_dir: Path | None, out: Path, preview_size: int, verbose: int, quiet: bool) -> int:
    """Edit a model's animation priorities, prioritized joints and fades, with a live preview.

    MODEL_DIR is a model source folder, e.g. assets_src/models/soldier (File > Open
    picks one later). A folder that does not open shows its error in the window.
    """
    console_logging(verbose, quiet)
    require_display()  # before any GLFW call: no display is one line, not an abort
    editor = AnimBlender(out, (preview_size, preview_size))
    editor.build()
    if model_dir is not None:
        editor.load(model_dir)  # a bad folder shows its error in the window
    else:
        editor.set_status("open a model folder (File > Open, or O)")
    editor.run()
    return 0


def main(argv: list[str] | None = None) -> int:
    """``sweetwater-anim [MODEL_DIR] [--out BUILD_ASSETS]``: the shared conventions of :mod:`game.engine.cli`."""
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
