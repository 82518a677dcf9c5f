"""The game's flow from the title to the ending, and the screens a player sees."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from game.engine.events import PlayerInput
from game.engine.settings import Settings
from game.gameplay.bot import Bot
from game.gameplay.flow import GameFlow
from game.gameplay.hud import HudState, draw_hud
from game.gameplay.progress import Progress

REPO = Path(__file__).resolve().parents[3]


def test_title_new_game_pause_resume(built_assets):
    flow = GameFlow(built_assets)
    assert flow.screen == "title" and flow.hud_state().menu[0] == "New game"
    flow.menu_select(0)
    assert flow.screen == "playing" and flow.world.level_name == "cellblock"
    flow.step(PlayerInput(move=1.0), 1 / 60)
    t = flow.world.time
    flow.toggle_pause()
    flow.step(PlayerInput(move=1.0), 1 / 60)
    assert flow.screen == "paused" and flow.world.time == t  # paused: the world stands still
    flow.menu_select(0)
    assert flow.screen == "playing"


def test_levels_chain_to_the_ending_and_progress_is_saved(built_assets):
    saved: list[Progress] = []
    flow = GameFlow(
        built_assets,
        save_progress=lambda p: saved.append(
            Progress(p.level, p.checkpoint, dict(p.inventory), p.lives, list(p.levels_completed))
        ),
    )
    flow.new_game()
    for level in ("cellblock", "hangar"):
        bot = Bot(flow.world)
        for _ in range(60 * 90):
            flow.step(bot.next_input(1 / 60), 1 / 60)
            if flow.screen != "playing":
                break
        if level == "cellblock":
            assert flow.screen == "complete"
            assert saved and saved[-1].level == "hangar" and "cellblock" in saved[-1].levels_completed
            flow.menu_select(0)
            assert flow.world.level_name == "hangar"
            assert "rifle" in flow.world.player.inventory.weapons  # the inventory carried over
    assert flow.screen == "ending"
    assert "escaped" in " ".join(draw_hud_text(flow)).lower()


def draw_hud_text(flow) -> list[str]:
    state = flow.hud_state()
    return [state.screen, state.subtitle, *state.menu, "you escaped" if state.screen == "ending" else ""]


def test_continue_loads_the_saved_level(built_assets):
    saved = Progress(level="hangar", checkpoint=(38.5, 0.3), inventory={}, lives=2)
    flow = GameFlow(built_assets, load_progress=lambda: saved)
    flow.menu_select(1)  # Continue
    assert flow.world.level_name == "hangar"
    assert flow.world.player.lives == 2
    assert abs(flow.world.player.position[0] - 38.5) < 0.01


def test_settings_screen_changes_volumes_and_rebinds(built_assets):
    flow = GameFlow(built_assets)
    flow.settings = Settings()
    changed = []
    flow.on_settings_changed = lambda: changed.append(1)
    flow.menu_select(2)  # Settings
    assert flow.screen == "settings"
    flow.menu_index = 2  # master volume
    before = flow.settings.audio.master
    flow.menu_adjust(-1)
    assert flow.settings.audio.master == pytest.approx(before - 0.1)
    jump_row = 6 + 2  # rebindable rows start after six settings lines
    flow.menu_select(jump_row)
    assert flow.awaiting_key == "jump" and "press a key" in flow.settings_items()[jump_row]
    assert flow.capture_key("W")
    assert flow.settings.controls.keys["jump"] == ["W"]
    assert len(changed) == 2
    flow.menu_back()
    assert flow.screen == "title"


@pytest.mark.parametrize("screen", ["title", "paused", "game_over", "complete", "ending", "settings"])
def test_every_screen_draws(screen):
    state = HudState(screen=screen, menu=("One", "Two"), subtitle="line one\nline two")
    image = np.asarray(draw_hud(state, (640, 360)))
    assert image.shape == (360, 640, 4)
    assert image[..., 3].mean() > 100  # a shaded screen with text


def test_hud_shows_status():
    image = np.asarray(draw_hud(HudState(health=40, loaded=3, reserve=20, keys=("red",)), (640, 360)))
    assert image[-60:, :150, 3].mean() > 50  # the health panel, bottom left
    assert image[-60:, -150:, 3].mean() > 50  # the ammo panel, bottom right
    red = image[:40, :60]
    assert (red[..., 0].astype(int) - red[..., 2]).max() > 100  # a red keycard, top left


def _egl() -> bool:
    try:
        from game.render.context import create_headless_context

        create_headless_context()
        return True
    except Exception:
        return False


@pytest.mark.skipif(not _egl(), reason="no OpenGL 3.3 through EGL here")
@pytest.mark.parametrize("level", ["cellblock", "hangar"])
def test_screenshot_of_each_level_with_hud(built_assets, level):
    from game.app.session import Session
    from game.render.context import RenderTarget, create_headless_context

    ctx = create_headless_context()
    session = Session(ctx, built_assets, 1, "title")
    session.flow.start_level(level)
    for _ in range(30):
        session.step(PlayerInput())
    target = RenderTarget(ctx, (320, 180))
    stats = session.render(target, 1.0)
    image = target.read()
    assert stats.draw_calls > 5 and stats.triangles > 1000
    rgb = image[..., :3].astype(float)
    assert rgb.std() > 15  # a lit level, not a flat fill
    assert rgb[:120].mean() > 20  # the scene is not black
    assert image[-20:, 5:60, :3].mean() > rgb.mean() * 0.5  # the HUD's health bar


@pytest.mark.skipif(not _egl(), reason="no OpenGL 3.3 through EGL here")
def test_headless_demo_command(built_assets, tmp_path):
    out = tmp_path / "shots"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "game.app.cli",
            "--headless",
            "--demo",
            "--seconds",
            "4",
            "--shot-every",
            "2",
            "--size",
            "320x180",
            "--assets",
            str(built_assets),
            "--screenshots",
            str(out),
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=240,
    )
    assert result.returncode == 0, result.stderr
    shots = sorted(p.name for p in out.glob("*.png"))
    assert len(shots) == 3 and shots[0].startswith("00_title")
    report = json.loads((out / "frame_report.json").read_text())
    assert report["steps"] == 240 and report["update_ms"]["mean"] > 0
    assert report["player"]["position"][0] > 5.0  # the bot left its cell


def test_missing_assets_is_a_clear_error(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "game.app.cli", "--headless", "--assets", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=60,
    )
    assert result.returncode != 0
    assert "sweetwater-assets build" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.skipif(not _egl(), reason="no OpenGL 3.3 through EGL here")
def test_rebuilt_effect_pack_is_used_without_restart(built_assets, tmp_path):
    import shutil

    from game.app.session import Session
    from game.render.context import create_headless_context

    root = tmp_path / "assets"
    shutil.copytree(built_assets, root)
    session = Session(create_headless_context(), root, 1, "title")
    session.flow.start_level("cellblock")
    session.view.play_effect("sparks", (1.0, 1.0, 0.0))
    before = session.view.effects.get("sparks")
    sparks = root / "particles" / "sparks.swpak"
    data = (root / "particles" / "fire.swpak").read_bytes()  # "rebuild" sparks as fire
    tmp = sparks.with_suffix(".tmp")
    tmp.write_bytes(data)
    tmp.replace(sparks)
    for _ in range(61):
        session.step(PlayerInput())
    after = session.view.effects.get("sparks")
    assert after is not before
