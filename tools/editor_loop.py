"""The Dear PyGui loop both editors run: the app draws one frame in ``frame()``."""

from __future__ import annotations

import dearpygui.dearpygui as dpg


class EditorLoop:
    """``show()`` and ``run()`` for an editor whose ``frame()`` handles one frame (tests
    call ``show()`` and then ``frame()`` themselves)."""

    def frame(self) -> None:
        raise NotImplementedError

    def on_resize(self) -> None:
        """Keep the background-less ``main`` window the viewport's size (a primary window
        would fill its background every frame: tools/window_theme.py)."""
        dpg.configure_item("main", width=dpg.get_viewport_client_width(), height=dpg.get_viewport_client_height())

    def show(self) -> None:
        dpg.setup_dearpygui()
        dpg.show_viewport()

    def run(self) -> None:
        self.show()
        while dpg.is_dearpygui_running():
            self.frame()
        dpg.destroy_context()
