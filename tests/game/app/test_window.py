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
pyglet.clock.schedule_once(lambda dt: app.mapper.press("D"), 0.3)
pyglet.clock.schedule_once(lambda dt: app.mapper.press("ESCAPE"), 2.5)
def finish(dt):
    flow = app.session.flow
    print(json.dumps({"frames": len(app.frame_times), "moved": flow.world.player.position[0] - start,
                      "screen": flow.screen, "size": list(app.target.size)}))
    app.on_close()
    pyglet.app.exit()
pyglet.clock.schedule_once(finish, 3.0)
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
        timeout=120,
        env=env,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["frames"] >= 2 and report["size"] == [320, 180]
    assert report["moved"] > 0.2  # D ran the player right (inside the cell)
    assert report["screen"] == "paused"  # Escape paused the game
