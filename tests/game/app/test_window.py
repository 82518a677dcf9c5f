"""The game in a real pyglet window under Xvfb: it starts, draws, takes keys, quits."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.gui
REPO = Path(__file__).resolve().parents[3]
SCRIPT = """
import json, sys, pyglet
from pathlib import Path
from game.app.session import GameOptions
from game.app.window import WindowApp
app = WindowApp(GameOptions(assets=Path(sys.argv[1]), size=(320, 180), level="cellblock"))
app.session.flow.world.intro_done = True          # keep the cell shut: a fixed start
start = app.session.flow.world.player.position[0]
done = set()
def drive(dt):
    # by frames, not seconds: a loaded machine draws slowly (and frames may pass between calls)
    frames = len(app.frame_times)
    if frames >= 2 and "run" not in done:
        done.add("run")
        app.mapper.press("D")
    elif frames >= 30 and "pause" not in done:
        done.add("pause")
        app.mapper.press("ESCAPE")
    elif frames >= 34 and "pause" in done:
        flow = app.session.flow
        print(json.dumps({"frames": frames, "moved": flow.world.player.position[0] - start,
                          "screen": flow.screen, "size": list((app.output or app.target).size)}))
        app.on_close()
        pyglet.app.exit()
pyglet.clock.schedule_interval(drive, 0.01)
app.run()
"""


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run not installed")
def test_window_plays_and_pauses(built_assets):
    env = {**os.environ, "PYTHONPATH": str(REPO), "SWEETWATER_AUDIO": "silent"}
    result = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 640x480x24", sys.executable, "-c", SCRIPT, str(built_assets)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=180,
        env=env,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["frames"] >= 2 and report["size"] == [320, 180]
    assert report["moved"] > 0.2  # D ran the player right (inside the cell)
    assert report["screen"] == "paused"  # Escape paused the game


KEYS_SCRIPT = """
import json, sys, pyglet
from pathlib import Path
from pyglet.window import key
from game.app.session import GameOptions
from game.app.window import WindowApp
app = WindowApp(GameOptions(assets=Path(sys.argv[1]), size=(320, 180), level="cellblock"))
flow = app.session.flow
seen = []
def tap(symbol, times=1):
    def go(dt):
        for _ in range(times):  # several presses inside one frame: each must count
            app.window.dispatch_event("on_key_press", symbol, 0)
            app.window.dispatch_event("on_key_release", symbol, 0)
    return go
def note(label):
    return lambda dt: seen.append((label, flow.screen, flow.menu_index))
steps = [(tap(key.ESCAPE), "esc"), (tap(key.ESCAPE), "esc again"), (tap(key.ESCAPE), "esc third"),
         (tap(key.DOWN, 3), "down x3")]
state = {"next": 0, "frame": 0, "pending": None}
def drive(dt):
    # act on frames, not seconds: a loaded machine draws slowly, and a press counts once it is stepped
    frames = len(app.frame_times)
    if frames < state["frame"] + 3:
        return
    if state["pending"] is not None:
        note(state["pending"])(0)
        state["pending"] = None
    if state["next"] == len(steps):
        finish(0)
        return
    action, label = steps[state["next"]]
    action(0)
    state["next"] += 1
    state["pending"], state["frame"] = label, frames
def finish(dt):
    print(json.dumps({"seen": seen, "open": not app.window.has_exit}))
    app.on_close()
    pyglet.app.exit()
pyglet.clock.schedule_interval(drive, 0.05)
app.run()
"""


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run not installed")
def test_real_key_events_pause_resume_and_every_press_counts(built_assets):
    """Esc pauses a freshly started game (the window's own handler used to swallow it), and
    three Down presses within one frame move three rows."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "SWEETWATER_AUDIO": "silent"}
    result = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 640x480x24", sys.executable, "-c", KEYS_SCRIPT, str(built_assets)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=180,
        env=env,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    report = json.loads(result.stdout.strip().splitlines()[-1])
    screens = [(label, screen) for label, screen, _ in report["seen"]]
    assert screens == [("esc", "paused"), ("esc again", "playing"), ("esc third", "paused"), ("down x3", "paused")]
    assert report["seen"][-1][2] == 3  # Resume -> Restart -> Settings -> Quit to title
    assert report["open"]  # Esc never closed the window
