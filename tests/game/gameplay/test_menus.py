"""The menus as the HUD shows them (issue 17 item 14): Continue without a save, the whole
key list, and a stats line that fits a 640x360 window."""

from __future__ import annotations

import numpy as np

from game.engine.settings import Settings
from game.gameplay.flow import GameFlow
from game.gameplay.hud import HudState, draw_hud
from game.gameplay.progress import Progress


def test_continue_is_disabled_until_there_is_a_save(tmp_path) -> None:
    saves: list[Progress] = []
    flow = GameFlow(tmp_path, has_save=lambda: bool(saves), save_progress=saves.append)
    assert flow.hud_state().disabled == (1,)
    flow.menu_move(1)
    assert flow.menu_items()[flow.menu_index] == "Settings"
    flow.menu_select(1)  # Continue, chosen anyway (a mouse, a test): nothing starts
    assert flow.screen == "title" and flow.world is None
    assert "No saved game yet" in flow.messages.items[-1][0]
    flow._save_exists = None
    saves.append(Progress())
    assert flow.hud_state().disabled == ()


def test_the_key_list_has_pause_debug_view_and_screenshot(tmp_path) -> None:
    flow = GameFlow(tmp_path)
    flow.settings = Settings()
    flow.screen = "settings"
    items = flow.menu_items()
    assert {"Pause: ESCAPE / P", "Debug view: F3", "Screenshot: F12"} <= set(items)
    pause = items.index("Pause: ESCAPE / P")
    flow.menu_select(pause)  # rebind Pause: the next key
    assert flow.awaiting_key == "pause"
    assert flow.capture_key("K")
    assert flow.settings.controls.keys["pause"] == ["ESCAPE", "K"]  # Esc always pauses
    flow.menu_select(items.index("Screenshot: F12"))
    assert flow.capture_key("F9") and flow.settings.controls.keys["screenshot"] == ["F9"]


def test_the_stats_line_fits_640x360() -> None:
    stats = "24 fps  28 draws  26.9k tris  cpu 363.1 ms  3D 320x180 (low)"
    image = np.asarray(draw_hud(HudState(stats=stats), (640, 360)))
    band = image[:30, :, 3] > 0
    columns = np.flatnonzero(band.any(axis=0))
    assert columns.max() <= 640 - 6 and columns.min() > 640 // 4  # whole, at the top right
    rows = np.flatnonzero(band.any(axis=1))
    assert rows.max() - rows.min() >= 8  # a readable font, not shrunk to nothing
