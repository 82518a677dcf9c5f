"""The blender's widgets: the window (menus, panels, preview, prompt, shortcuts) and
the per-model rows (animations, joint tree, mix tracks).

Layout only: every callback goes to the :class:`tools.anim_blender.app.AnimBlender`
passed in, and tags name the widgets that tests click (``mix:run``, ``joint:3``, ...).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import dearpygui.dearpygui as dpg
import numpy as np

from tools.preview_texture import UV_MAX, UV_MIN, PreviewTexture
from tools.window_theme import bind_flat_backgrounds

if TYPE_CHECKING:
    from tools.anim_blender.app import AnimBlender

LEFT_WIDTH = 440
TRACK_WIDTH = 210
VIEWPORT_SIZE = (1320, 860)
# the Animations table's columns: fixed widths from the first frame (fitting them to
# their contents showed one-character columns until the table had been drawn once)
ANIM_COLUMNS = (("mix", 30), ("animation", 124), ("priority", 84), ("loop", 30), ("fade (s)", 84))
PLACEHOLDER_TEXT = {
    "preview_none": ("No model open", "File > Open (O), or: sweetwater-anim MODEL_DIR"),
    "preview_loading": ("Loading the model...", "the preview starts in a moment"),
}


def srgb255(linear_rgb) -> tuple[int, int, int, int]:
    """A linear overlay colour as the sRGB bytes the preview shows it with."""
    from game.color import linear_to_srgb

    r, g, b = (int(round(float(c) * 255)) for c in linear_to_srgb(linear_rgb))
    return (r, g, b, 255)


def placeholder_pixels(size: tuple[int, int], title: str, line: str) -> np.ndarray:
    """(W*H*4,) float RGBA of the preview's background colour with two centred lines:
    what the preview shows before it has drawn (never the noise the direct texture is
    found by, tools/preview_texture.py)."""
    from PIL import Image, ImageDraw

    from game.color import linear_to_srgb
    from game.gameplay.hud import font
    from tools.anim_blender.viewport import CLEAR

    w, h = size
    background = tuple(int(round(float(c) * 255)) for c in linear_to_srgb(np.asarray(CLEAR[:3])))
    image = Image.new("RGBA", (w, h), background + (255,))
    draw = ImageDraw.Draw(image)
    for text, size_px, colour, dy in ((title, 22, (200, 204, 212), -16), (line, 13, (150, 154, 164), 16)):
        f = font(max(8, int(size_px * min(w, h) / 512)))
        tw = draw.textlength(text, font=f)
        draw.text(((w - tw) / 2, h / 2 + dy * min(w, h) / 512 - size_px / 2), text, font=f, fill=colour + (255,))
    return (np.asarray(image, np.float32) / 255.0).reshape(-1)


def build_window(editor: AnimBlender) -> None:
    """The viewport and every widget that does not depend on the open model."""
    dpg.create_context()
    dpg.configure_app(manual_callback_management=True)
    dpg.create_viewport(
        title="Sweet Water animation blender", width=VIEWPORT_SIZE[0], height=VIEWPORT_SIZE[1], disable_close=True
    )
    w, h = editor.viewport.size
    with dpg.texture_registry() as registry:
        # the image shows a placeholder until the preview has drawn a frame (app.py)
        editor.viewport.output = PreviewTexture(dpg, "preview_tex", (w, h), registry)
        for tag, (title, line) in PLACEHOLDER_TEXT.items():
            dpg.add_static_texture(w, h, placeholder_pixels((w, h), title, line), tag=tag)
    # A plain window sized to the viewport, without a background (the viewport's clear
    # colour shows): a primary window always fills its background, which costs
    # llvmpipe about 10 ms a frame at this size; panels likewise (tools/window_theme.py).
    bind_flat_backgrounds(dpg)
    with dpg.window(
        tag="main",
        pos=(0, 0),
        width=VIEWPORT_SIZE[0],
        height=VIEWPORT_SIZE[1],
        no_title_bar=True,
        no_move=True,
        no_resize=True,
        no_collapse=True,
        no_scrollbar=True,
        no_background=True,
        no_bring_to_front_on_focus=True,
    ):
        with dpg.menu_bar():
            with dpg.menu(label="File"):
                dpg.add_menu_item(label="Open model folder...  O", tag="menu_open", callback=editor.ask_open)
                dpg.add_menu_item(label="Save  Ctrl+S", tag="menu_save", callback=editor.save)
                dpg.add_menu_item(
                    label="Save as a new model folder...", tag="menu_save_as", callback=editor.ask_save_as
                )
                dpg.add_menu_item(label="Revert to saved", tag="menu_revert", callback=editor.revert)
                dpg.add_menu_item(label="Quit", tag="menu_quit", callback=editor.request_quit)
            with dpg.menu(label="Edit"):
                dpg.add_menu_item(label="Undo  Ctrl+Z", tag="menu_undo", callback=editor.undo)
                dpg.add_menu_item(label="Redo  Ctrl+Y", tag="menu_redo", callback=editor.redo)
        dpg.add_text("", tag="status", wrap=1280)
        with dpg.group(horizontal=True):
            with dpg.child_window(width=LEFT_WIDTH, tag="left"):
                dpg.add_text(
                    "Animations: tick to play in the mix, click a name to edit its prioritized joints",
                    wrap=LEFT_WIDTH - 20,
                )
                dpg.add_group(tag="anim_panel")
                dpg.add_separator()
                dpg.add_text("Prioritized joints", tag="joints_title")
                with dpg.group(horizontal=True):
                    dpg.add_input_text(tag="joint_filter", hint="filter joints", width=200, callback=editor.on_filter)
                    dpg.add_button(label="all", tag="joints_all", callback=lambda: editor.set_all(True))
                    dpg.add_button(label="none", tag="joints_none", callback=lambda: editor.set_all(False))
                with dpg.child_window(tag="joint_panel", border=False):
                    pass
            with dpg.group():
                dpg.add_image("preview_none", tag="preview_image", width=w, height=h, uv_min=UV_MIN, uv_max=UV_MAX)
                with dpg.group(horizontal=True):
                    dpg.add_button(label="pause", tag="play_all", width=70, callback=editor.toggle_play)
                    dpg.add_button(label="restart", tag="restart", callback=editor.restart)
                    dpg.add_checkbox(
                        label="skeleton",
                        tag="show_skeleton",
                        default_value=True,
                        callback=lambda s, v: setattr(editor.viewport, "show_skeleton", bool(v)),
                    )
                    dpg.add_checkbox(
                        label="shadows",
                        tag="show_shadows",
                        default_value=True,
                        callback=lambda s, v: setattr(editor.viewport, "show_shadows", bool(v)),
                    )
                    dpg.add_button(label="reset view", tag="reset_view", callback=editor.reset_view)
                dpg.add_text(
                    "left drag: orbit   right drag: pan   wheel: zoom   Space: play/pause   R: restart",
                    color=(150, 150, 160, 255),
                )
                dpg.add_text("", tag="stats")
            with dpg.child_window(tag="right", width=-1):
                dpg.add_text(
                    "Mix: the name's colour marks the joints it drives in the skeleton overlay", wrap=TRACK_WIDTH + 20
                )
                dpg.add_group(tag="mix_panel")
                dpg.add_separator()
                with dpg.group(horizontal=True):
                    dpg.add_text("From the baked pack:", color=(150, 150, 160, 255))
                    dpg.add_button(label="copy", tag="cli_copy", small=True, callback=editor.copy_command)
                dpg.add_input_text(tag="cli_command", readonly=True, multiline=True, width=-1, height=150)
    editor.prompt.build(width=460, height=130, pos=(430, 300))
    editor.open_dialog.build()
    editor.save_as_dialog.build()
    with dpg.handler_registry(tag="handlers"):
        dpg.add_mouse_drag_handler(
            button=dpg.mvMouseButton_Left, tag="drag_left", callback=lambda s, a: editor.on_drag("orbit", a)
        )
        dpg.add_mouse_drag_handler(
            button=dpg.mvMouseButton_Right, tag="drag_right", callback=lambda s, a: editor.on_drag("pan", a)
        )
        dpg.add_mouse_release_handler(callback=editor.end_drag)
        dpg.add_mouse_wheel_handler(callback=editor.on_wheel, tag="wheel")
        dpg.add_key_press_handler(dpg.mvKey_S, tag="key_s", callback=lambda: editor.ctrl_key(editor.save))
        dpg.add_key_press_handler(dpg.mvKey_Z, tag="key_z", callback=lambda: editor.history_key(editor.undo))
        dpg.add_key_press_handler(dpg.mvKey_Y, tag="key_y", callback=lambda: editor.history_key(editor.redo))
        dpg.add_key_press_handler(
            dpg.mvKey_Spacebar, tag="key_space", callback=lambda: editor.plain_key(editor.toggle_play)
        )
        dpg.add_key_press_handler(dpg.mvKey_R, tag="key_r", callback=lambda: editor.plain_key(editor.restart))
        dpg.add_key_press_handler(dpg.mvKey_O, tag="key_o", callback=lambda: editor.plain_key(editor.ask_open))
    dpg.set_exit_callback(editor.request_quit)
    dpg.set_viewport_resize_callback(editor.on_resize)


def build_model_panels(editor: AnimBlender) -> None:
    """(Re)make the per-model widgets: animation rows, joint rows, mix tracks."""
    for panel in ("anim_panel", "joint_panel", "mix_panel"):
        dpg.delete_item(panel, children_only=True)
    doc = editor.doc
    if doc is None:
        return
    with dpg.table(
        parent="anim_panel",
        header_row=True,
        borders_innerH=True,
        tag="anim_table",
        policy=dpg.mvTable_SizingFixedFit,
        height=min(34 + 24 * len(doc.clips), 330),
        scrollY=True,
    ):
        for label, width in ANIM_COLUMNS:
            dpg.add_table_column(label=label, width_fixed=True, init_width_or_weight=width)
        for name in doc.animation_names:
            with dpg.table_row():
                dpg.add_checkbox(tag=f"mix:{name}", user_data=name, callback=editor.on_mix)
                dpg.add_selectable(label=name, tag=f"sel:{name}", user_data=name, width=120, callback=editor.on_select)
                dpg.add_input_int(
                    tag=f"prio:{name}",
                    user_data=name,
                    width=80,
                    min_value=0,
                    max_value=4,
                    min_clamped=True,
                    max_clamped=True,
                    callback=editor.on_priority,
                )
                dpg.add_checkbox(tag=f"loop:{name}", user_data=name, callback=editor.on_loop)
                dpg.add_drag_float(
                    tag=f"fade:{name}",
                    user_data=name,
                    width=80,
                    speed=0.005,
                    min_value=0.0,
                    max_value=10.0,
                    clamped=True,
                    format="%.2f",
                    callback=editor.on_fade,
                )
    for j, joint in enumerate(doc.joint_names):
        with dpg.group(horizontal=True, parent="joint_panel", tag=f"jrow:{j}"):
            dpg.add_spacer(width=4 + 16 * doc.depth[j])
            dpg.add_checkbox(label=joint, tag=f"joint:{j}", user_data=j, callback=editor.on_joint)
            if doc.children[j]:
                dpg.add_button(label="subtree", tag=f"subtree:{j}", user_data=j, small=True, callback=editor.on_subtree)
    for name in doc.animation_names:
        info = doc.clips[name]
        with dpg.group(parent="mix_panel", tag=f"track:{name}", show=False):
            dpg.add_separator()
            with dpg.group(horizontal=True):
                dpg.add_text(name, tag=f"track_name:{name}", color=srgb255(editor.active_mix.colour_of(name)))
                dpg.add_button(
                    label="pause", tag=f"play:{name}", user_data=name, small=True, callback=editor.on_track_play
                )
                dpg.add_button(
                    label="remove",
                    tag=f"remove:{name}",
                    user_data=name,
                    small=True,
                    callback=lambda s, a, u: editor.set_in_mix(u, False),
                )
            dpg.add_slider_float(
                label="time",
                tag=f"time:{name}",
                user_data=name,
                min_value=0.0,
                max_value=max(info.duration, 1e-3),
                format="%.2f s",
                width=TRACK_WIDTH,
                callback=editor.on_scrub,
            )
            dpg.add_slider_float(
                label="speed",
                tag=f"speed:{name}",
                user_data=name,
                min_value=0.0,
                max_value=3.0,
                default_value=1.0,
                format="%.2fx",
                width=TRACK_WIDTH,
                callback=editor.on_speed,
            )
            dpg.add_progress_bar(tag=f"weight:{name}", width=TRACK_WIDTH, overlay="weight 0.00")
    editor.refresh()
