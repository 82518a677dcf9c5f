"""The same drawing code in a window context (pyglet under Xvfb)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.gui
ROOT = Path(__file__).resolve().parents[3]
SCRIPT = """
import pyglet
config = pyglet.gl.Config(major_version=3, minor_version=3, forward_compatible=True, double_buffer=True)
win = pyglet.window.Window(64, 64, visible=False, config=config)
from game.render.context import wrap_window_context, RenderTarget
from game.render.renderer import Renderer
from game.render.camera import Camera
ctx = wrap_window_context()
target = RenderTarget(ctx, (32, 32))
Renderer(ctx, shadow_resolution=64).render(target, Camera(), [], [], clear_colour=(0.5, 0.0, 0.0, 1.0))
target.present()  # copy to the window's framebuffer
print(tuple(int(v) for v in target.read()[0, 0]))
"""


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run not installed")
def test_window_context_renders_like_headless():
    result = subprocess.run(
        ["xvfb-run", "-a", sys.executable, "-c", SCRIPT], cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    if result.returncode != 0 and "pyglet" in result.stderr and "NoSuchDisplay" in result.stderr:
        pytest.skip("no X display under xvfb-run")
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip().splitlines()[-1] == "(188, 0, 0, 255)"
