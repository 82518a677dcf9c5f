"""The editors' window theme: panels without background fills.

Dear PyGui fills every child window's background, and on a software rasterizer
(llvmpipe, what these machines have) those large blended fills cost about half of the
window's frame: the blender's window drew at about 80 frames/s with them and about
145 without. So panels are transparent and the viewport's clear colour, Dear PyGui's
own dark window colour, shows through: the same look, for a glClear.
"""

from __future__ import annotations

WINDOW_BACKGROUND = (15, 15, 15, 255)  # Dear PyGui's dark window colour


def bind_flat_backgrounds(dpg) -> None:
    """Clear the viewport to the window colour and make panel (child window) and menu
    bar backgrounds transparent; windows keep theirs (dialogs must stay opaque), so a
    full-viewport main window should be made with ``no_background=True``."""
    dpg.set_viewport_clear_color(list(WINDOW_BACKGROUND))
    with dpg.theme() as theme, dpg.theme_component(dpg.mvAll):
        dpg.add_theme_color(dpg.mvThemeCol_ChildBg, (0, 0, 0, 0))
        dpg.add_theme_color(dpg.mvThemeCol_MenuBarBg, (0, 0, 0, 0))
    dpg.bind_theme(theme)
