"""The particle editor window (Dear PyGui): effect tree, inspector, curve and gradient
editors, a live preview with transport, timeline and a shape gizmo, files, undo/redo,
autosave.

Everything an edit does goes through :class:`EffectDocument` (validated, undoable); the
window only turns widget values into document edits and back. Typed values (a text
field, a number typed into a slider, a hex colour) are edits only once the field is
left (Enter, Tab, a click elsewhere): one edit and one undo step, not one per key. The
preview (preview.py) runs within a budget, so the panels stay responsive whatever it
costs.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
import dearpygui.dearpygui as dpg
import numpy as np
from click.shell_completion import CompletionItem

from game.engine.cli import (
    CONTEXT_SETTINGS,
    common_options,
    console_logging,
    help_epilog,
    require_display,
    run,
    verbosity_options,
)
from game.particles.errors import EffectError
from tools.editor_loop import EditorLoop
from tools.editor_prompts import UnsavedChangesPrompt
from tools.particle_editor import gizmo
from tools.particle_editor.autosave import Recovery, resolved, summary
from tools.particle_editor.document import PRESETS, EditError, EffectDocument
from tools.particle_editor.preview import BACKGROUNDS, LivePreview
from tools.particle_editor.recent import load_recent, remember
from tools.particle_editor.schema import SECTIONS
from tools.preview_texture import UV_MAX, UV_MIN
from tools.window_theme import bind_flat_backgrounds

AUTOSAVE_SECONDS = 10.0
TEXTURE_POLL_SECONDS = 1.0
TIMELINE_SECONDS = 6.0
VIEWPORT_SIZE = (1360, 860)
TREE_WIDTH, INSPECTOR_WIDTH = 270, 520
STATUS_INFO, STATUS_ERROR = (160, 200, 160), (255, 120, 100)
RESOLUTIONS = {"auto": None, "100%": 1.0, "75%": 0.75, "50%": 0.5, "35%": 0.35}
GIZMO_COLOUR, HANDLE_COLOUR, HANDLE_HOT = (90, 200, 255, 200), (255, 220, 90, 255), (255, 255, 255, 255)


def _c255(c) -> list[float]:
    return [max(0.0, min(255.0, float(x) * 255.0)) for x in c]


def _c01(value) -> list[float]:
    """A colour widget's value as 0..1 floats (Dear PyGui reports 0..255 or 0..1), to 4
    decimals: every 8-bit step stays distinct and files do not fill with noise."""
    v = [float(x) for x in list(value)[:4]]
    if len(v) == 3:
        v.append(255.0 if max(v) > 1.0 else 1.0)
    v = [x / 255.0 for x in v] if max(v) > 1.0 else v
    return [round(x, 4) for x in v]


def f32(x: Any) -> float:
    """A widget's float in its shortest form: Dear PyGui hands over float32 values as
    doubles (0.3 arrives as 0.30000001192092896), which files should never show."""
    x = float(x)
    single = np.float32(x)
    return float(str(single)) if float(single) == x else x


def _keyed(value: float, places: int = 4) -> float:
    """A dragged curve key's coordinate, to a precision an artist can see."""
    return round(float(value), places)


class ParticleEditor(EditorLoop):
    def __init__(self, document: EffectDocument | None = None, preview_size=(512, 384), threaded: bool = True) -> None:
        self.doc = document or EffectDocument.from_preset("fire")
        self.selected = "emitters[0]"
        self.preview = LivePreview(preview_size, threaded=threaded)
        self.status = ""
        self.status_error = False
        self.prompt = UnsavedChangesPrompt(
            is_dirty=lambda: self.doc.dirty and not self.doc.pristine,
            name=lambda: self.doc.path.name if self.doc.path else str(self.doc.doc.get("name", "effect")),
            save=self.save,
            on_discard=lambda: self.doc.discard_autosave(),
        )
        self.recent: list[Path] = []
        self.show_gizmo = True
        self._last_autosave = time.monotonic()
        self._last_texture_poll = time.monotonic()
        self._frames = 0
        self._fps_t0, self._fps_frames, self.fps = time.perf_counter(), 0, 0.0
        self.frame_times: list[float] = []  # seconds per UI frame, the latest last (measure.py)
        self._built_revision = -1
        self._preview_revision: tuple[int, int, int] | None = None  # what the preview plays
        self._texture_revision = 0  # bumps when a sprite file changed on disk
        self._pending: dict[str, Callable[[], Any]] = {}  # typed values, applied when the field is left
        self._recovery: Recovery | None = None  # the autosave the recovery dialog offers
        self._recoveries: list[Recovery] = []  # more to offer after it
        self._drag_from: tuple[float, float] | None = None
        self._handle: gizmo.Handle | None = None  # the gizmo handle being dragged
        self._hot_handle: gizmo.Handle | None = None
        self._display = (0, 0)
        self._frame_start: float | None = None

    # ------------------------------------------------------------------ building
    def build(self) -> None:
        dpg.create_context()
        dpg.configure_app(manual_callback_management=True)
        dpg.create_viewport(
            title="Sweet Water particles", width=VIEWPORT_SIZE[0], height=VIEWPORT_SIZE[1], disable_close=True
        )
        bind_flat_backgrounds(dpg)  # panels without fills: half the window's cost on llvmpipe
        w, h = self.preview.size
        with dpg.texture_registry() as registry:
            self.preview.bind(dpg, registry, "preview_image")
        with dpg.file_dialog(
            show=False,
            callback=self._on_file_dialog,
            tag="file_dialog",
            width=600,
            height=400,
            directory_selector=False,
        ):
            dpg.add_file_extension(".json", color=(150, 255, 150, 255))
        # not a primary window (that always fills its background): a plain one sized to
        # the viewport, without a background, following it when the viewport is resized
        with dpg.window(
            tag="main",
            pos=(0, 0),
            width=VIEWPORT_SIZE[0],
            height=VIEWPORT_SIZE[1],
            no_title_bar=True,
            no_move=True,
            no_resize=True,
            no_collapse=True,
            no_background=True,
            no_bring_to_front_on_focus=True,
        ):
            with dpg.menu_bar():
                with dpg.menu(label="File"):
                    with dpg.menu(label="New from preset"):
                        for name in PRESETS:
                            dpg.add_menu_item(
                                label=name,
                                tag=f"new_{name}",
                                user_data=name,
                                callback=lambda s, a, u: self.guard(lambda: self.new_from_preset(u)),
                            )
                    dpg.add_menu_item(label="Open...", tag="menu_open", callback=lambda: self.guard(self._ask_open))
                    dpg.add_menu(label="Open recent", tag="menu_recent")
                    dpg.add_menu_item(label="Reload", tag="menu_reload", callback=lambda: self.reload())
                    dpg.add_menu_item(label="Save", tag="menu_save", callback=lambda: self.save())
                    dpg.add_menu_item(label="Save as...", tag="menu_save_as", callback=lambda: self._ask_save())
                    dpg.add_menu_item(label="Quit", tag="menu_quit", callback=lambda: self.guard(dpg.stop_dearpygui))
                with dpg.menu(label="Edit"):
                    dpg.add_menu_item(label="Undo", tag="menu_undo", callback=lambda: self.undo())
                    dpg.add_menu_item(label="Redo", tag="menu_redo", callback=lambda: self.redo())
            with dpg.group(horizontal=True):
                with dpg.child_window(width=TREE_WIDTH, tag="tree_panel"):
                    dpg.add_input_text(
                        label="effect",
                        tag="effect_name",
                        callback=lambda s, a: self._input(s, lambda: self.edit(lambda: self.doc.set_effect_name(a))),
                    )
                    dpg.add_listbox([], tag="tree", num_items=14, width=-1, callback=self._on_tree)
                    with dpg.group(horizontal=True):
                        dpg.add_button(label="add", tag="tree_add", callback=lambda: self._tree_op("add"))
                        dpg.add_button(label="add child", tag="tree_add_child", callback=lambda: self._tree_op("child"))
                        dpg.add_button(label="dup", tag="tree_dup", callback=lambda: self._tree_op("dup"))
                    with dpg.group(horizontal=True):
                        dpg.add_button(label="remove", tag="tree_remove", callback=lambda: self._tree_op("remove"))
                        dpg.add_button(label="up", tag="tree_up", callback=lambda: self._tree_op("up"))
                        dpg.add_button(label="down", tag="tree_down", callback=lambda: self._tree_op("down"))
                    dpg.add_combo(
                        ["birth", "death", "collision"],
                        default_value="death",
                        label="child trigger",
                        tag="child_trigger",
                        width=110,
                    )
                    dpg.add_input_text(
                        label="rename",
                        tag="rename",
                        callback=lambda s, a: self._input(
                            s, lambda: self.edit(lambda: self.doc.rename_emitter(self.selected, a))
                        ),
                    )
                with dpg.child_window(width=self._preview_width(VIEWPORT_SIZE[0]), tag="preview_panel"):
                    with dpg.drawlist(width=w, height=h, tag="preview_draw"):
                        dpg.draw_image(
                            self.preview.texture_tag(),
                            (0, 0),
                            (w, h),
                            uv_min=UV_MIN,
                            uv_max=UV_MAX,
                            tag="preview_image",
                        )
                        dpg.add_draw_layer(tag="gizmo_layer")
                    with dpg.group(tag="preview_controls"):
                        with dpg.group(horizontal=True):
                            dpg.add_button(label="pause", tag="play", callback=self._toggle_play)
                            dpg.add_button(label="restart", tag="restart", callback=lambda: self.preview.restart())
                            dpg.add_slider_float(
                                label="speed",
                                tag="speed",
                                default_value=1.0,
                                min_value=0.05,
                                max_value=3.0,
                                width=150,
                                callback=lambda s, a: setattr(self.preview, "speed", a),
                            )
                        dpg.add_slider_float(
                            label="time",
                            tag="timeline",
                            min_value=0.0,
                            max_value=TIMELINE_SECONDS,
                            width=420,
                            callback=self._on_timeline,
                        )
                        with dpg.group(horizontal=True):
                            dpg.add_slider_float(
                                label="yaw",
                                tag="yaw",
                                default_value=0.0,
                                min_value=-180,
                                max_value=180,
                                width=110,
                                callback=lambda s, a: setattr(self.preview, "yaw", a),
                            )
                            dpg.add_slider_float(
                                label="pitch",
                                tag="pitch",
                                default_value=12.0,
                                min_value=-10,
                                max_value=80,
                                width=90,
                                callback=lambda s, a: setattr(self.preview, "pitch", a),
                            )
                            dpg.add_slider_float(
                                label="dist",
                                tag="distance",
                                default_value=3.6,
                                min_value=0.5,
                                max_value=20,
                                width=90,
                                callback=lambda s, a: setattr(self.preview, "distance", a),
                            )
                        with dpg.group(horizontal=True):
                            dpg.add_combo(
                                list(BACKGROUNDS),
                                default_value="night",
                                label="background",
                                width=80,
                                tag="background",
                                callback=lambda s, a: setattr(self.preview.scene, "background", BACKGROUNDS[a]),
                            )
                            dpg.add_checkbox(
                                label="floor",
                                default_value=True,
                                tag="floor",
                                callback=lambda s, a: setattr(self.preview.scene, "floor", a),
                            )
                            dpg.add_checkbox(
                                label="shape",
                                default_value=True,
                                tag="show_gizmo",
                                callback=lambda s, a: setattr(self, "show_gizmo", bool(a)),
                            )
                            dpg.add_combo(
                                list(RESOLUTIONS),
                                default_value="auto",
                                label="resolution",
                                width=70,
                                tag="resolution",
                                callback=lambda s, a: self.preview.set_scale(RESOLUTIONS[a]),
                            )
                        dpg.add_text("", tag="stats")
                        dpg.add_text("", tag="status", color=STATUS_INFO, wrap=520)
                with dpg.child_window(tag="inspector", width=-1):
                    pass
        self.prompt.build(width=420, height=130, pos=(470, 300))
        with dpg.window(
            label="Recover unsaved edits",
            modal=True,
            show=False,
            tag="recover_prompt",
            no_close=True,
            width=640,
            autosize=True,
            pos=(360, 240),
        ):
            dpg.add_text("", tag="recover_source", wrap=620)
            dpg.add_text("", tag="recover_age")
            dpg.add_text("", tag="recover_warning", color=(255, 200, 80), wrap=620, show=False)
            dpg.add_text("", tag="recover_changes", wrap=620)
            dpg.add_text(
                "Restore: take these edits (not saved until you save). Discard: delete them.", color=(160, 160, 160)
            )
            with dpg.group(horizontal=True):
                dpg.add_button(label="Restore", tag="recover_restore", callback=lambda: self._recover(True))
                dpg.add_button(label="Discard", tag="recover_discard", callback=lambda: self._recover(False))
        with dpg.handler_registry(tag="editor_handlers"):
            dpg.add_mouse_click_handler(button=dpg.mvMouseButton_Left, callback=self._on_press, tag="preview_press")
            dpg.add_mouse_drag_handler(button=dpg.mvMouseButton_Left, callback=self._on_drag, tag="orbit_drag")
            dpg.add_mouse_release_handler(button=dpg.mvMouseButton_Left, callback=self._end_drag)
            dpg.add_mouse_wheel_handler(callback=self._on_wheel, tag="orbit_wheel")
            dpg.add_key_press_handler(dpg.mvKey_Z, callback=lambda: self._shortcut(self.undo, text_too=False))
            dpg.add_key_press_handler(dpg.mvKey_Y, callback=lambda: self._shortcut(self.redo, text_too=False))
            dpg.add_key_press_handler(dpg.mvKey_S, callback=lambda: self._shortcut(self.save))
        dpg.set_viewport_resize_callback(self.on_resize)
        dpg.set_exit_callback(lambda: self.guard(dpg.stop_dearpygui))
        self.recent = load_recent()
        self._build_recent_menu()
        self.refresh(full=True)
        self._check_recovery()
        self._offer_untitled()

    @staticmethod
    def _preview_width(viewport_width: int) -> int:
        return max(320, viewport_width - TREE_WIDTH - INSPECTOR_WIDTH - 40)

    def on_resize(self) -> None:
        """The viewport's size changed: the window follows it, the preview pane takes
        what the tree and the inspector leave, and the preview fills the pane."""
        super().on_resize()
        dpg.configure_item("preview_panel", width=self._preview_width(dpg.get_viewport_client_width()))

    def _layout_preview(self) -> None:
        """Size the preview to fill its pane above the controls (square pixels: the
        camera's aspect is the pane's), and tell the preview to render at that size."""
        pane_w, pane_h = dpg.get_item_rect_size("preview_panel")
        controls_h = dpg.get_item_rect_size("preview_controls")[1]
        if pane_w <= 0 or pane_h <= 0 or controls_h <= 0:
            return
        size = (max(64, int(pane_w) - 16), max(64, int(pane_h - controls_h) - 24))
        if size != self._display:
            self._display = size
            dpg.configure_item("preview_draw", width=size[0], height=size[1])
            dpg.configure_item("preview_image", pmax=size)
            self.preview.request_display(size)

    # ------------------------------------------------------------------ document plumbing
    def edit(self, action: Callable[[], Any], rebuild: bool = False) -> bool:
        """Run a document edit; a refused one shows its message and restores the widgets."""
        try:
            action()
        except EditError as exc:
            self.set_status(str(exc), error=True)
            self.refresh(full=True)
            return False
        self.set_status("")
        self.refresh(full=rebuild)
        return True

    def set_field(self, field: str, value: Any, merge: str | None = None) -> bool:
        return self.edit(lambda: self.doc.set(self.selected, field, value, merge))

    def _typing(self, sender: str | int | None) -> bool:
        """Whether a widget's change is being typed (the field is active with no mouse
        button held): it becomes an edit only when the field is left."""
        if sender is None or not dpg.does_item_exist(sender) or not dpg.is_item_active(sender):
            return False
        return not (
            dpg.is_mouse_button_down(dpg.mvMouseButton_Left) or dpg.is_mouse_button_down(dpg.mvMouseButton_Right)
        )

    def _input(self, sender, apply: Callable[[], Any]) -> None:
        """Apply a widget's change now (a drag, a click), or keep it until the field is
        left when it is being typed (Enter, Tab or a click elsewhere commits it)."""
        if self._typing(sender):
            self._pending[sender] = apply
            return
        self._pending.pop(sender, None)
        apply()

    def commit_typed(self, force: bool = False) -> None:
        """Apply the typed values of the fields that were left (all of them with force)."""
        for tag in list(self._pending):
            if force or not dpg.does_item_exist(tag) or not dpg.is_item_active(tag):
                apply = self._pending.pop(tag)
                if dpg.does_item_exist(tag):
                    apply()

    def set_status(self, text: str, error: bool = False) -> None:
        """Show one line under the preview: errors in red, everything else quietly."""
        self.status, self.status_error = text, error
        if dpg.does_item_exist("status"):
            dpg.set_value("status", text)
            dpg.configure_item("status", color=STATUS_ERROR if error else STATUS_INFO)

    def title(self) -> str:
        """The window title: the file's full path (or the effect's name), * when unsaved."""
        if self.doc.path is not None:
            name = str(Path(self.doc.path).resolve())
        else:
            name = f"{self.doc.doc.get('name', 'effect')} (not saved yet)"
        dirty = self.doc.dirty and not self.doc.pristine
        return f"Sweet Water particles - {name}{' *' if dirty else ''}"

    def refresh(self, full: bool = False) -> None:
        """Bring the tree (always) and the inspector (when full) up to date with the document."""
        paths = [p for p, _, _ in self.doc.emitter_paths()]
        if self.selected not in paths:
            self.selected = paths[0]
        labels = [f"{'    ' * depth}{name}" for _, depth, name in self.doc.emitter_paths()]
        dpg.configure_item("tree", items=labels)
        dpg.set_value("tree", labels[paths.index(self.selected)])
        if "effect_name" not in self._pending:
            dpg.set_value("effect_name", self.doc.doc.get("name", ""))
        if "rename" not in self._pending:
            dpg.set_value("rename", self.doc.emitter_dict(self.selected)["name"])
        dpg.set_viewport_title(self.title())
        if full or self._built_revision < 0:
            self.build_inspector()

    def _on_tree(self, sender, label) -> None:
        labels = dpg.get_item_configuration("tree")["items"]
        paths = [p for p, _, _ in self.doc.emitter_paths()]
        if label in labels:
            self.select(paths[labels.index(label)])

    def select(self, path: str) -> None:
        self.commit_typed(force=True)
        self.selected = path
        self.refresh(full=True)

    def _tree_op(self, op: str) -> None:
        path = self.selected

        def act() -> None:
            if op == "add":
                self.selected = self.doc.add_emitter()
            elif op == "child":
                self.selected = self.doc.add_emitter(path, dpg.get_value("child_trigger"))
            elif op == "dup":
                self.selected = self.doc.duplicate_emitter(path)
            elif op == "remove":
                if len(self.doc.emitter_paths()) == 1:
                    raise EditError("an effect needs at least one emitter")
                self.doc.remove_emitter(path)
                self.selected = "emitters[0]"
            elif op in ("up", "down"):
                self.selected = self.doc.move_emitter(path, -1 if op == "up" else 1)

        self.commit_typed(force=True)
        self.edit(act, rebuild=True)

    def undo(self) -> None:
        self.commit_typed(force=True)
        label = self.doc.undo()
        self.set_status(f"undid {label}" if label else "nothing to undo")
        self.refresh(full=True)

    def redo(self) -> None:
        self.commit_typed(force=True)
        label = self.doc.redo()
        self.set_status(f"redid {label}" if label else "nothing to redo")
        self.refresh(full=True)

    # ------------------------------------------------------------------ inspector
    def build_inspector(self) -> None:
        pending, self._pending = self._pending, {}
        for apply in pending.values():  # a value typed into a field being rebuilt is kept
            apply()
        opened = {}
        for title, _ in SECTIONS:
            tag = f"section:{title}"
            if dpg.does_item_exist(tag):
                opened[title] = dpg.get_value(tag)
        dpg.delete_item("inspector", children_only=True)
        self._built_revision = self.doc.revision
        for title, rows in SECTIONS:
            with dpg.collapsing_header(
                label=title,
                parent="inspector",
                tag=f"section:{title}",
                default_open=opened.get(title, title in ("Emission", "Start")),
            ):
                for field, label, kind, opts in rows:
                    getattr(self, f"_w_{kind}")(field, label, opts, self.doc.get(self.selected, field))

    def _tag(self, field: str, suffix: str = "") -> str:
        return f"f:{field}{suffix}"

    def _w_float(self, field, label, opts, value) -> None:
        dpg.add_drag_float(
            label=label,
            tag=self._tag(field),
            default_value=float(value),
            speed=0.01,
            min_value=opts.get("min", -1e6),
            max_value=opts.get("max", 1e6),
            clamped=True,
            width=160,
            callback=lambda s, a: self._input(s, lambda: self.set_field(field, f32(a), merge=field)),
        )

    def _w_int(self, field, label, opts, value) -> None:
        dpg.add_input_int(
            label=label,
            tag=self._tag(field),
            default_value=int(value),
            width=160,
            min_value=opts.get("min", 0),
            max_value=opts.get("max", 1 << 30),
            min_clamped=True,
            max_clamped=True,
            callback=lambda s, a: self._input(s, lambda: self.set_field(field, int(a))),
        )

    def _w_bool(self, field, label, opts, value) -> None:
        dpg.add_checkbox(
            label=label,
            tag=self._tag(field),
            default_value=bool(value),
            callback=lambda s, a: self.set_field(field, bool(a)),
        )

    def _w_choice(self, field, label, opts, value) -> None:
        dpg.add_combo(
            list(opts["items"]),
            label=label,
            tag=self._tag(field),
            default_value=value,
            width=160,
            callback=lambda s, a: self.set_field(field, a),
        )

    def _w_text(self, field, label, opts, value) -> None:
        dpg.add_input_text(
            label=label,
            tag=self._tag(field),
            default_value=value or "",
            width=200,
            callback=lambda s, a: self._input(s, lambda: self.set_field(field, a or None)),
        )

    def _w_vec3(self, field, label, opts, value) -> None:
        dpg.add_drag_floatx(
            label=label,
            tag=self._tag(field),
            size=3,
            default_value=list(value),
            speed=0.01,
            width=200,
            callback=lambda s, a: self._input(s, lambda: self.set_field(field, [f32(x) for x in a[:3]], merge=field)),
        )

    def _w_range(self, field, label, opts, value) -> None:
        lo, hi = (value, value) if not isinstance(value, dict) else (value["min"], value["max"])

        def changed(sender, app_data) -> None:
            a, b = (f32(x) for x in app_data[:2])
            self._input(sender, lambda: self.set_field(field, {"min": a, "max": max(a, b)}, merge=field))

        dpg.add_drag_floatx(
            label=label + " min/max",
            tag=self._tag(field),
            size=2,
            default_value=[lo, hi],
            speed=0.01,
            min_value=opts.get("min", -1e6),
            width=200,
            callback=changed,
        )

    def _w_color_range(self, field, label, opts, value) -> None:
        lo, hi = (value, value) if not isinstance(value, dict) else (value["min"], value["max"])

        def changed(which: str):
            def cb(sender, app_data) -> None:
                colour = _c01(app_data)

                def apply() -> None:
                    current = self.doc.get(self.selected, field)
                    pair = dict(current) if isinstance(current, dict) else {"min": current, "max": current}
                    pair[which] = colour
                    self.set_field(field, pair, merge=field + which)

                self._input(sender, apply)

            return cb

        dpg.add_color_edit(
            _c255(lo),
            label=label + " min",
            tag=self._tag(field, ".min"),
            alpha_bar=True,
            width=200,
            callback=changed("min"),
        )
        dpg.add_color_edit(
            _c255(hi),
            label=label + " max",
            tag=self._tag(field, ".max"),
            alpha_bar=True,
            width=200,
            callback=changed("max"),
        )

    def _w_curve(self, field, label, opts, keys) -> None:
        keys = [list(k) for k in keys]
        t_max = opts.get("t_max") or float(self.doc.get(self.selected, "emission.duration"))
        with dpg.plot(label=label, height=150, width=-1, tag=self._tag(field), no_menus=True):
            dpg.add_plot_axis(dpg.mvXAxis, tag=self._tag(field, ".x"))
            dpg.set_axis_limits(self._tag(field, ".x"), 0.0, t_max)
            with dpg.plot_axis(dpg.mvYAxis, tag=self._tag(field, ".y")):
                ts = [k[0] for k in keys] if len(keys) > 1 else [0.0, t_max]
                vs = [k[1] for k in keys] if len(keys) > 1 else [keys[0][1]] * 2
                dpg.add_line_series(ts, vs, tag=self._tag(field, ".line"))
            for i, (t, v) in enumerate(keys):
                dpg.add_drag_point(
                    default_value=(t, v),
                    tag=self._tag(field, f".k{i}"),
                    user_data=i,
                    callback=lambda s, a, u: self._drag_key(field, u, s, t_max),
                )
        with dpg.group(horizontal=True):
            dpg.add_button(label="+ key", tag=self._tag(field, ".add"), callback=lambda: self._add_key(field, t_max))
            dpg.add_input_int(
                label="key",
                tag=self._tag(field, ".sel"),
                default_value=len(keys) - 1,
                width=90,
                min_value=0,
                max_value=max(0, len(keys) - 1),
                min_clamped=True,
                max_clamped=True,
            )
            dpg.add_button(label="- key", tag=self._tag(field, ".del"), callback=lambda: self._del_key(field))

    def _drag_key(self, field: str, index: int, sender, t_max: float) -> None:
        keys = [list(k) for k in self.doc.get(self.selected, field)]
        x, y = dpg.get_value(sender)[:2]
        lo = keys[index - 1][0] if index > 0 else 0.0
        hi = keys[index + 1][0] if index + 1 < len(keys) else t_max
        keys[index] = [_keyed(min(max(float(x), lo), hi)), _keyed(y)]
        if self.set_field(field, keys, merge=f"{field}.k{index}"):
            dpg.set_value(
                self._tag(field, ".line"),
                [[k[0] for k in keys], [k[1] for k in keys]] if len(keys) > 1 else [[0.0, t_max], [keys[0][1]] * 2],
            )

    def _add_key(self, field: str, t_max: float) -> None:
        keys = [list(k) for k in self.doc.get(self.selected, field)]
        edges = [0.0] + [k[0] for k in keys] + [t_max]
        gaps = [(edges[i + 1] - edges[i], i) for i in range(len(edges) - 1)]
        width, i = max(gaps)
        t = edges[i] + width / 2
        from game.particles.curves import Curve

        keys.insert(i, [_keyed(t), _keyed(float(Curve([tuple(k) for k in keys]).evaluate(t)))])
        self.edit(lambda: self.doc.set(self.selected, field, keys), rebuild=True)

    def _del_key(self, field: str) -> None:
        keys = [list(k) for k in self.doc.get(self.selected, field)]
        if len(keys) <= 1:
            self.set_status(f"{field}: a curve keeps at least one key", error=True)
            return
        index = min(int(dpg.get_value(self._tag(field, ".sel"))), len(keys) - 1)
        del keys[index]
        self.edit(lambda: self.doc.set(self.selected, field, keys), rebuild=True)

    def _w_gradient(self, field, label, opts, stops) -> None:
        dpg.add_text(label)
        width, height = 300, 22
        with dpg.drawlist(width=width, height=height, tag=self._tag(field, ".bar")):
            self._draw_gradient(field, stops, width, height)
        for i, stop in enumerate(stops):
            with dpg.group(horizontal=True):
                dpg.add_drag_float(
                    tag=self._tag(field, f".t{i}"),
                    default_value=stop["t"],
                    min_value=0.0,
                    max_value=1.0,
                    clamped=True,
                    speed=0.005,
                    width=70,
                    callback=lambda s, a, u: self._input(s, lambda: self._edit_stop(field, u, "t", f32(a))),
                    user_data=i,
                )
                dpg.add_color_edit(
                    _c255(stop["color"]),
                    tag=self._tag(field, f".c{i}"),
                    alpha_bar=True,
                    no_inputs=True,
                    user_data=i,
                    callback=lambda s, a, u: self._input(s, lambda: self._edit_stop(field, u, "color", _c01(a))),
                )
                dpg.add_button(
                    label="x",
                    tag=self._tag(field, f".x{i}"),
                    user_data=i,
                    callback=lambda s, a, u: self._del_stop(field, u),
                )
        dpg.add_button(label="+ stop", tag=self._tag(field, ".add"), callback=lambda: self._add_stop(field))

    def _draw_gradient(self, field, stops, width, height) -> None:
        tag = self._tag(field, ".bar")
        dpg.delete_item(tag, children_only=True)
        points = [(0.0, stops[0]["color"])] + [(s["t"], s["color"]) for s in stops] + [(1.0, stops[-1]["color"])]
        for (t0, c0), (t1, c1) in zip(points, points[1:], strict=False):
            if t1 <= t0:
                continue
            a, b = _c255(c0), _c255(c1)
            dpg.draw_rectangle(
                (t0 * width, 0), (t1 * width, height), parent=tag, multicolor=True, fill=a, corner_colors=[a, b, b, a]
            )

    def _edit_stop(self, field: str, index: int, key: str, value) -> None:
        stops = self.doc.get(self.selected, field)
        stops[index][key] = value
        if key == "t":
            lo = stops[index - 1]["t"] if index > 0 else 0.0
            hi = stops[index + 1]["t"] if index + 1 < len(stops) else 1.0
            stops[index]["t"] = min(max(value, lo), hi)
        if self.set_field(field, stops, merge=f"{field}.{key}{index}"):
            self._draw_gradient(field, stops, 300, 22)

    def _add_stop(self, field: str) -> None:
        stops = self.doc.get(self.selected, field)
        edges = [0.0] + [s["t"] for s in stops] + [1.0]
        width, i = max((edges[k + 1] - edges[k], k) for k in range(len(edges) - 1))
        neighbour = stops[min(i, len(stops) - 1)]["color"]
        stops.insert(i, {"t": _keyed(edges[i] + width / 2), "color": list(neighbour)})
        self.edit(lambda: self.doc.set(self.selected, field, stops), rebuild=True)

    def _del_stop(self, field: str, index: int) -> None:
        stops = self.doc.get(self.selected, field)
        if len(stops) <= 1:
            self.set_status(f"{field}: a gradient keeps at least one stop", error=True)
            return
        del stops[index]
        self.edit(lambda: self.doc.set(self.selected, field, stops), rebuild=True)

    def _w_records(self, field, label, opts, records) -> None:
        dpg.add_text(label)
        for i, record in enumerate(records):
            with dpg.group(horizontal=True):
                for name, kind, _ in opts["fields"]:
                    tag = self._tag(field, f".{i}.{name}")
                    cb = (lambda n: lambda s, a, u: self._input(s, lambda: self._edit_record(field, u, n, a)))(name)
                    if kind == "int":
                        dpg.add_input_int(
                            label=name,
                            tag=tag,
                            default_value=int(record[name]),
                            width=80,
                            user_data=i,
                            callback=cb,
                        )
                    elif kind == "vec3":
                        dpg.add_drag_floatx(
                            label=name,
                            tag=tag,
                            size=3,
                            default_value=record[name],
                            width=150,
                            speed=0.01,
                            user_data=i,
                            callback=cb,
                        )
                    else:
                        dpg.add_drag_float(
                            label=name,
                            tag=tag,
                            default_value=float(record[name]),
                            width=60,
                            speed=0.01,
                            user_data=i,
                            callback=cb,
                        )
                dpg.add_button(
                    label="x",
                    tag=self._tag(field, f".{i}.del"),
                    user_data=i,
                    callback=lambda s, a, u: self._records_op(field, "del", u, opts),
                )
        dpg.add_button(
            label=f"+ {label[:-1]}",
            tag=self._tag(field, ".add"),
            callback=lambda: self._records_op(field, "add", None, opts),
        )

    def _edit_record(self, field: str, index: int, name: str, value) -> None:
        records = self.doc.get(self.selected, field)
        if isinstance(value, (list, tuple)):
            value = [f32(x) for x in value[:3]]
        elif isinstance(value, float):
            value = f32(value)
        records[index][name] = value
        self.set_field(field, records, merge=f"{field}.{index}.{name}")

    def _records_op(self, field: str, op: str, index, opts) -> None:
        records = self.doc.get(self.selected, field)
        if op == "add":
            records.append({name: default for name, _, default in opts["fields"]})
        else:
            del records[index]
        self.edit(lambda: self.doc.set(self.selected, field, records), rebuild=True)

    # ------------------------------------------------------------------ the shape gizmo
    def _projector(self) -> gizmo.Projector:
        emitter = self._emitter()
        return gizmo.Projector(self.preview.view_proj(), self._display, emitter.start.direction)

    def _emitter(self):
        return dict(self.doc.effect.walk())[self.selected]

    def _mouse_in_preview(self) -> tuple[float, float] | None:
        if not dpg.does_item_exist("preview_draw") or self._display == (0, 0):
            return None
        x, y = dpg.get_mouse_pos(local=False)
        x0, y0 = dpg.get_item_rect_min("preview_draw")
        return (x - x0, y - y0)

    def _draw_gizmo(self) -> None:
        dpg.delete_item("gizmo_layer", children_only=True)
        if not self.show_gizmo or self._display == (0, 0):
            return
        emitter = self._emitter()
        lines, handles = gizmo.outline(emitter)
        projector = self._projector()
        for line in lines:
            pts, front = projector.screen(line)
            if front.all():
                dpg.draw_polyline(pts.tolist(), color=GIZMO_COLOUR, thickness=1.5, parent="gizmo_layer")
        if handles:
            pts, front = projector.screen(np.stack([h.point for h in handles]))
            for handle, p, ok in zip(handles, pts, front, strict=True):
                if ok:
                    active = self._handle if self._handle is not None else self._hot_handle
                    hot = active is not None and handle.key == active.key
                    dpg.draw_circle(
                        p.tolist(),
                        6 if hot else 4.5,
                        color=HANDLE_HOT if hot else HANDLE_COLOUR,
                        fill=HANDLE_COLOUR,
                        parent="gizmo_layer",
                    )

    def handle_at(self, mouse: tuple[float, float]) -> gizmo.Handle | None:
        """The gizmo handle under ``mouse`` (pixels in the preview), if any."""
        if not self.show_gizmo:
            return None
        return gizmo.pick(gizmo.outline(self._emitter())[1], self._projector(), mouse)

    def drag_handle(self, handle: gizmo.Handle, mouse: tuple[float, float]) -> None:
        """Set the handle's field so the handle sits under ``mouse`` (one undo step a drag)."""
        emitter = self._emitter()
        number = round(gizmo.drag_value(handle, self._projector(), mouse, emitter), 3)
        value: float | list[float] = number
        if handle.index is not None:
            vector = list(self.doc.get(self.selected, handle.field))
            vector[handle.index] = max(number, 0.0)
            value = vector
        if self.set_field(handle.field, value, merge=f"gizmo:{handle.field}"):
            tag = self._tag(handle.field)
            if dpg.does_item_exist(tag):
                dpg.set_value(tag, value)

    # ------------------------------------------------------------------ camera and keys
    def _on_press(self) -> None:
        """A press on a gizmo handle starts resizing the shape instead of orbiting."""
        mouse = self._mouse_in_preview()
        if mouse is None or not dpg.is_item_hovered("preview_draw"):
            return
        self._handle = self.handle_at(mouse)

    def _on_drag(self, sender, app_data) -> None:
        """Drag a gizmo handle, or orbit while dragging on the preview (app_data: button,
        dx, dy since the press)."""
        if self._handle is not None:
            mouse = self._mouse_in_preview()
            if mouse is not None:
                self.drag_handle(self._handle, mouse)
            return
        if self._drag_from is None:
            if not dpg.is_item_hovered("preview_draw"):
                return
            self._drag_from = (self.preview.yaw, self.preview.pitch)
        yaw, pitch = self._drag_from
        self.preview.yaw = (yaw - float(app_data[1]) * 0.4 + 180.0) % 360.0 - 180.0
        self.preview.pitch = max(-10.0, min(80.0, pitch + float(app_data[2]) * 0.3))
        dpg.set_value("yaw", self.preview.yaw)
        dpg.set_value("pitch", self.preview.pitch)

    def _end_drag(self) -> None:
        self._drag_from = None
        self._handle = None
        self.doc.end_merge()  # the next drag is an undo step of its own

    def _on_wheel(self, sender, app_data) -> None:
        if dpg.is_item_hovered("preview_draw"):
            self.preview.distance = max(0.5, min(20.0, self.preview.distance * (0.9 ** float(app_data))))
            dpg.set_value("distance", self.preview.distance)

    def _shortcut(self, action: Callable[[], Any], text_too: bool = True) -> None:
        """Ctrl+key; undo and redo are the text field's own while one is being typed in."""
        if not (dpg.is_key_down(dpg.mvKey_LControl) or dpg.is_key_down(dpg.mvKey_RControl)):
            return
        if not text_too and any(dpg.does_item_exist(t) and dpg.is_item_active(t) for t in self._pending):
            return
        action()

    # ------------------------------------------------------------------ transport
    def _toggle_play(self) -> None:
        self.preview.playing = not self.preview.playing
        dpg.configure_item("play", label="pause" if self.preview.playing else "play")

    def _on_timeline(self, sender, t) -> None:
        if self.preview.playing:
            self._toggle_play()
        self.preview.seek(float(t))

    # ------------------------------------------------------------------ files
    def guard(self, action: Callable[[], object], what: str | None = None) -> None:
        """Run ``action`` now, or after asking when there are unsaved changes."""
        self.commit_typed(force=True)
        self.prompt.guard(action, what)

    def _resolve_prompt(self, choice: str) -> None:
        self.prompt.resolve(choice)

    def new_from_preset(self, name: str) -> None:
        self.set_document(EffectDocument.from_preset(name))

    def open_file(self, path: str | Path) -> bool:
        try:
            document = EffectDocument.open(path)
        except EffectError as exc:
            self.set_status(str(exc), error=True)
            return False
        self.set_document(document)
        self._remember(document.path)
        self._check_recovery()
        return True

    def reload(self) -> None:
        """File > Reload: read the file again (asking first when there are unsaved edits)."""
        if self.doc.path is None:
            self.set_status("nothing to reload: the effect was never saved", error=True)
            return
        path = self.doc.path

        def again() -> None:
            if self.open_file(path):
                self.set_status(f"reloaded {path}")

        self.guard(again)

    def _remember(self, path: Path | None) -> None:
        if path is not None:
            self.recent = remember(path)
            self._build_recent_menu()

    def _build_recent_menu(self) -> None:
        if not dpg.does_item_exist("menu_recent"):
            return
        dpg.delete_item("menu_recent", children_only=True)
        if not self.recent:
            dpg.add_menu_item(label="(none yet)", parent="menu_recent", enabled=False)
        for i, path in enumerate(self.recent):
            dpg.add_menu_item(
                label=str(path),
                tag=f"recent_{i}",
                parent="menu_recent",
                user_data=str(path),
                callback=lambda s, a, u: self.guard(lambda: self.open_file(u)),
            )

    def set_document(self, document: EffectDocument) -> None:
        self.doc = document
        # a file's autosave is offered with that file open only
        self._recoveries = [r for r in self._recoveries if r.source is None]
        if self._recovery is not None and self._recovery.source is not None:
            self._recovery = None
            dpg.configure_item("recover_prompt", show=False)
        self.selected = "emitters[0]"
        self._preview_revision = None
        self.set_status(f"opened {document.path}" if document.path else "new effect from a preset")
        self.refresh(full=True)

    def save(self, path: str | Path | None = None) -> bool:
        self.commit_typed(force=True)
        if path is None and self.doc.path is None:
            self._ask_save()
            return False
        try:
            written = self.doc.save(path)
        except (EditError, OSError) as exc:
            self.set_status(f"save failed: {exc}", error=True)
            return False
        self.set_status(f"saved {written}")
        self._remember(written)
        self.refresh()
        return True

    def _ask_open(self) -> None:
        start = str(self.doc.path.resolve().parent) if self.doc.path else str(Path.cwd())
        dpg.configure_item(
            "file_dialog", label="Open effect", user_data="open", default_filename="", default_path=start
        )
        dpg.show_item("file_dialog")

    def _ask_save(self) -> None:
        dpg.configure_item(
            "file_dialog",
            label="Save effect as",
            user_data="save",
            default_filename=f"{self.doc.doc.get('name', 'effect')}.particle",
        )
        dpg.show_item("file_dialog")

    def _on_file_dialog(self, sender, app_data, user_data) -> None:
        path = app_data.get("file_path_name") if isinstance(app_data, dict) else None
        if not path:
            return
        mode = dpg.get_item_user_data("file_dialog")
        if mode == "save":
            self.save(path)
        else:
            self.open_file(path)

    # ------------------------------------------------------------------ crash recovery
    def _check_recovery(self) -> None:
        """Offer the autosaves of the file just opened (never one of another file)."""
        self._recoveries[:0] = self.doc.recoveries()
        self._offer_next()

    def _offer_untitled(self) -> None:
        """At start: offer the never-saved documents that crashed editors left behind."""

        def preset_doc(name: str) -> dict | None:
            return EffectDocument.from_preset(name, self.doc.store).doc if name in PRESETS else None

        self._recoveries += self.doc.store.untitled(base_of=preset_doc)
        self._offer_next()

    def _offer_next(self) -> None:
        if self._recovery is not None or not self._recoveries:
            return
        self._recovery = recovery = self._recoveries.pop(0)
        dpg.set_value("recover_source", recovery.title())
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(recovery.edited_at))
        dpg.set_value("recover_age", f"Last edited {recovery.age()} ({when})")
        warnings = recovery.warnings()
        dpg.set_value("recover_warning", "\n".join(warnings))
        dpg.configure_item("recover_warning", show=bool(warnings))
        if recovery.source is not None:
            heading = "Changes from the file:"
        elif recovery.preset:
            heading = f"Changes from the preset {recovery.preset}:"
        else:
            heading = "Changes:"
        lines = summary(recovery.changed) or ["(none that can be listed)"]
        dpg.set_value("recover_changes", "\n".join([heading] + [f"  {line}" for line in lines]))
        dpg.configure_item("recover_prompt", show=True)

    def _recover(self, restore: bool) -> None:
        """Restore or discard the offered autosave; either way it is not offered again."""
        dpg.configure_item("recover_prompt", show=False)
        recovery, self._recovery = self._recovery, None
        if recovery is None:
            return
        if not restore:
            self.doc.discard(recovery)
            self.set_status(f"discarded the autosave of {recovery.title()}")
        elif recovery.source is None:

            def take() -> None:
                self.set_document(EffectDocument.from_recovery(recovery, self.doc.store))
                self.set_status(f'restored the unsaved effect "{recovery.label}"')
                self._offer_next()

            if self.doc.pristine:  # a new document nobody edited yet: nothing to ask
                self.doc.discard_autosave()
                take()
            else:
                self.guard(take)
            return
        elif self.doc.path is None or resolved(self.doc.path) != recovery.source:
            self.set_status(f"not restored: the autosave belongs to {recovery.source}", error=True)
        else:
            self.doc.restore(recovery)
            self.set_status(f"restored the autosave of {recovery.source}")
        self.refresh(full=True)
        self._offer_next()

    # ------------------------------------------------------------------ frame loop
    def frame(self) -> None:
        """One editor frame: callbacks, typed values, playback, preview, stats, autosave, draw."""
        t_frame = time.perf_counter()
        dpg.run_callbacks(dpg.get_callback_queue())
        self.commit_typed()
        if self._frames > 0:
            self.preview.attach()
            error = self.preview.error or self.preview.sim.error
            if error and self.status != error:
                self.set_status(error, error=True)
            self._layout_preview()
        now = time.monotonic()
        if now - self._last_texture_poll > TEXTURE_POLL_SECONDS:
            self._last_texture_poll = now
            if self.doc.textures_changed():
                self._texture_revision += 1
                self.set_status("sprite textures changed on disk: reloaded")
        revision = (self.doc.revision, self._texture_revision, id(self.doc))
        if self._preview_revision != revision:
            fresh = self._preview_revision is None or self._preview_revision[2] != id(self.doc)
            self._preview_revision = revision
            self.preview.set_effect(self.doc.compiled(), keep_time=not fresh)
        self.preview.advance()
        self.preview.update()
        if self.preview.player is not None:
            self._update_stats()
        self._hot_handle = None
        mouse = self._mouse_in_preview()
        if mouse is not None and self._handle is None and dpg.is_item_hovered("preview_draw"):
            self._hot_handle = self.handle_at(mouse)
        self._draw_gizmo()
        if now - self._last_autosave > AUTOSAVE_SECONDS:
            self._last_autosave = now
            try:
                self.doc.autosave()
            except OSError as exc:
                self.set_status(f"autosave failed: {exc}", error=True)
        dpg.render_dearpygui_frame()
        self._frames += 1
        self._fps_frames += 1
        end = time.perf_counter()
        self.frame_times.append(end - t_frame)
        if self._frame_start is not None:
            self.preview.note_ui_frame(t_frame - self._frame_start)  # the whole loop, start to start
        self._frame_start = t_frame
        del self.frame_times[:-600]
        elapsed = end - self._fps_t0
        if elapsed > 0.5:
            self.fps, self._fps_t0, self._fps_frames = self._fps_frames / elapsed, end, 0

    def _update_stats(self) -> None:
        preview, stats = self.preview, self.preview.stats
        if preview.playing and not stats.catching_up:
            dpg.set_value("timeline", stats.time % TIMELINE_SECONDS)
        state = "catching up   " if stats.catching_up else ""
        slow = f"   slow motion x{stats.sim_rate:.2f}" if preview.playing and stats.sim_rate < 0.9 else ""
        w, h = preview.size
        dpg.set_value(
            "stats",
            f"{state}{stats.count} particles   step {stats.step_ms:.1f} ms   draw {preview.render_ms:.1f} ms\n"
            f"UI {self.fps:.0f} fps   "
            + (f"preview {preview.fps:.0f} fps" if preview.playing else "preview paused")
            + f" at {w}x{h}   t={stats.time:.2f}s{slow}",
        )

    def run(self) -> None:
        try:
            super().run()
        finally:
            self.preview.close()


PROG = "sweetwater-particles"


def _complete_effect(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
    """Shell completion for EFFECT: the presets, then the shell's own file names."""
    presets = [CompletionItem(name) for name in PRESETS if name.startswith(incomplete)]
    return [*presets, CompletionItem(incomplete, type="file")]


def starting_document(effect: str | None) -> tuple[EffectDocument, str]:
    """The document to start with and the error line to show: a file or preset named on
    the command line, else the fire preset; one that does not open leaves the fire
    preset, untouched and not marked unsaved (there is nothing to lose), and says why."""
    if effect is None:
        return EffectDocument.from_preset("fire"), ""
    if effect in PRESETS:
        return EffectDocument.from_preset(effect), ""
    try:
        return EffectDocument.open(effect), ""
    except EffectError as exc:
        document = EffectDocument.from_preset("fire")
        document.dirty = False
        return document, str(exc)


@click.command(
    context_settings=CONTEXT_SETTINGS,
    epilog=help_epilog(
        PROG,
        f"Presets: {', '.join(PRESETS)}.",
        "Relative paths are relative to the working folder. Unsaved edits are autosaved\n"
        f"every {AUTOSAVE_SECONDS:g} s under $XDG_CACHE_HOME/sweetwater/particle_editor\n"
        "(default ~/.cache/sweetwater/particle_editor), never beside the sources.\n"
        "Needs a display (X11 or Wayland; Xvfb works).",
    ),
)
@click.argument("effect", required=False, metavar="[EFFECT.particle.json | PRESET]", shell_complete=_complete_effect)
@verbosity_options
@common_options(PROG)
def command(effect: str | None, verbose: int, quiet: bool) -> int:
    """Edit a particle effect (emitters, curves, gradients) with a live preview.

    EFFECT is an effect file to open, or the name of a preset to start from (default:
    the fire preset). A file that does not open shows its error in the window.
    """
    console_logging(verbose, quiet)
    require_display()  # before any GLFW call: no display is one line, not an abort
    document, error = starting_document(effect)
    editor = ParticleEditor(document)
    editor.build()
    if document.path is not None:
        editor._remember(document.path)
    if error:
        editor.set_status(error, error=True)
    editor.run()
    return 0


def main(argv: list[str] | None = None) -> int:
    """``sweetwater-particles [EFFECT | PRESET]``: the shared conventions of :mod:`game.engine.cli`."""
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
