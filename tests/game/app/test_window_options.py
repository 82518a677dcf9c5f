"""The game's window as a player meets it (issue 17 items 14-16), in a real pyglet window
under Xvfb with real key events: Settings take effect at once, the stats line fits a
small window and shows the frame rate, the key list is complete, Continue is dimmed
without a save, a --size larger than the screen fits it, and a software renderer picks
the low quality tier and says so in one line. Scripts act on frame counts, not seconds.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [
    pytest.mark.gui,
    pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run not installed"),
]
REPO = Path(__file__).resolve().parents[3]

PRELUDE = """
import json, sys, pyglet
from pathlib import Path
from pyglet.window import key
from game.app.session import GameOptions
from game.app.window import WindowApp

def keys(app, steps, finish):
    '''Run steps (key symbol or callable) one every 3 drawn frames, then finish().'''
    state = {"next": 0, "frame": 0}
    def drive(dt):
        frames = len(app.frame_times)
        if frames < state["frame"] + 3:
            return
        state["frame"] = frames
        if state["next"] == len(steps):
            finish()
            app.on_close()
            pyglet.app.exit()
            return
        step = steps[state["next"]]
        state["next"] += 1
        if callable(step):
            step()
        else:
            app.window.dispatch_event("on_key_press", step, 0)
            app.window.dispatch_event("on_key_release", step, 0)
    pyglet.clock.schedule_interval(drive, 0.02)
    app.run()
"""

SETTINGS_SCRIPT = (
    PRELUDE
    + """
app = WindowApp(GameOptions(assets=Path(sys.argv[1]), size=(640, 360), level="cellblock"))
app.session.flow.world.intro_done = True
seen = {}
def look():
    seen["screen"] = app.session.flow.screen
    seen["stats"] = app.session.hud.state.stats
    image = app.session.hud.image
    band = image[: image.shape[0] // 10]  # the top tenth: the stats line
    xs = [int(x) for x in (band[..., 3] > 0).any(axis=0).nonzero()[0]]
    seen["stats_x"] = [xs[0], xs[-1]] if xs else None
    seen["width"] = int(image.shape[1])
def menu():
    seen["menu"] = list(app.session.flow.menu_items())
    seen["show_stats"] = app.session.show_stats
# pause, Settings, Show stats (row 6), toggle it; back to pause, back to play
steps = [key.ESCAPE, key.DOWN, key.DOWN, key.RETURN] + [key.DOWN] * 5 + [key.RETURN, menu, key.ESCAPE, key.ESCAPE]
steps += [lambda: None, lambda: None, look]
def finish():
    print(json.dumps(seen))
keys(app, steps, finish)
"""
)

TITLE_SCRIPT = (
    PRELUDE
    + """
app = WindowApp(GameOptions(assets=Path(sys.argv[1]), size=(320, 180)))
flow = app.session.flow
seen = []
note = lambda: seen.append((flow.screen, flow.menu_index, list(app.session.hud.state.disabled)))
steps = [note, key.DOWN, note, key.UP, note, key.UP, key.UP, note]
def finish():
    print(json.dumps(seen))
keys(app, steps, finish)
"""
)

SCREEN_SCRIPT = (
    PRELUDE
    + """
app = WindowApp(GameOptions(assets=Path(sys.argv[1]), size=(1920, 1080), level="cellblock", quality=sys.argv[2]))
seen = {}
def look():
    seen["window"] = list(app.window.get_size())
    seen["framebuffer"] = list(app.window.get_framebuffer_size())
    seen["hud"] = list(app.session.hud.size)
    seen["target"] = list(app.target.size)
    seen["quality"] = app.quality.name
    seen["output"] = None if app.output is None else list(app.output.size)
    frame = (app.output or app.target).read()
    seen["frame_std"] = float(frame[..., :3].std())
def finish():
    print(json.dumps(seen))
keys(app, [lambda: None, look], finish)
"""
)


def _run(script: str, *args: str, screen: str = "640x480x24") -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO), "SWEETWATER_AUDIO": "silent"}
    return subprocess.run(
        ["xvfb-run", "-a", "-s", f"-screen 0 {screen}", sys.executable, "-c", script, *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=240,
        env=env,
    )


def test_settings_show_stats_at_once_and_the_key_list_is_complete(built_assets):
    """Show stats takes effect without a restart; at 640x360 the stats line is whole,
    inside the window, and starts with the frame rate; pause, debug view and screenshot
    are in the key list."""
    result = _run(SETTINGS_SCRIPT, str(built_assets))
    assert result.returncode == 0, result.stderr[-3000:]
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert seen["show_stats"] is True and seen["screen"] == "playing"
    assert seen["stats"].split()[1] == "fps", seen["stats"]
    left, right = seen["stats_x"]
    assert right <= seen["width"] - 4 and left >= seen["width"] // 4, seen
    for row in ("Pause: ESCAPE / P", "Debug view: F3", "Screenshot: F12"):
        assert row in seen["menu"], seen["menu"]


def test_continue_is_dimmed_and_skipped_without_a_save(built_assets):
    result = _run(TITLE_SCRIPT, str(built_assets))
    assert result.returncode == 0, result.stderr[-3000:]
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    # New game (0), Down skips Continue (1) to Settings (2), Up skips it back, Up twice wraps
    assert seen == [["title", 0, [1]], ["title", 2, [1]], ["title", 0, [1]], ["title", 2, [1]]], seen


def test_a_size_larger_than_the_screen_fits_it_and_llvmpipe_picks_low_quality(built_assets):
    result = _run(SCREEN_SCRIPT, str(built_assets), "auto", screen="1600x1000x24")
    assert result.returncode == 0, result.stderr[-3000:]
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert seen["window"] == [1600, 900] and seen["hud"] == [1600, 900], seen  # the whole HUD on screen
    assert "--size 1920x1080 does not fit the 1600x1000 screen: the window is 1600x900" in result.stderr
    # Xvfb's GL is Mesa llvmpipe: the low tier, said in one line
    assert seen["quality"] == "low" and seen["output"] == [1600, 900], seen
    assert seen["target"][0] * seen["target"][1] <= 400 * 225 + 500 and seen["target"][0] < 1600
    assert seen["frame_std"] > 5, "the frame shows the level"
    lines = [line for line in result.stderr.splitlines() if "quality low" in line]
    assert len(lines) == 1 and "software renderer llvmpipe" in lines[0], result.stderr[-2000:]


def test_quality_full_is_there_when_asked(built_assets):
    result = _run(SCREEN_SCRIPT, str(built_assets), "full", screen="1024x768x24")
    assert result.returncode == 0, result.stderr[-3000:]
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert seen["quality"] == "full" and seen["output"] is None and seen["target"] == seen["framebuffer"], seen
    assert seen["window"] == [1024, 576]  # fitted to a 1024x768 screen too
