"""The editors' preview texture under Xvfb: drawn straight into Dear PyGui's own texture
(or, when that cannot be found, read back into a raw one), shown the right way up."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.gui
ROOT = Path(__file__).resolve().parents[2]
SIZE = (64, 32)
TOP, BOTTOM = (0.0, 1.0, 0.0), (0.5, 0.2, 0.0)  # linear colours of the two halves


@pytest.mark.parametrize("mode", ["direct", "fallback"])
def test_preview_texture_shows_the_frame(display, tmp_path, mode):
    result = subprocess.run(
        [sys.executable, "-m", "tests.tools.test_preview_texture", mode, str(tmp_path)],
        cwd=ROOT,
        env=dict(os.environ, DISPLAY=display),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert f"direct={mode == 'direct'}" in result.stdout


def session(mode: str, out: Path) -> None:
    import dearpygui.dearpygui as dpg
    from PIL import Image

    import tools.preview_texture as preview_texture
    from game.render.context import try_wrap_window_context

    if mode == "fallback":
        preview_texture.find_texture_name = lambda *a: None
    dpg.create_context()
    dpg.create_viewport(width=320, height=200)
    with dpg.texture_registry() as registry:
        texture = preview_texture.PreviewTexture(dpg, "tex", SIZE, registry, shown_by=("img",))
    with dpg.window(tag="main", pos=(0, 0), width=320, height=200, no_title_bar=True):
        dpg.add_image("tex", tag="img", uv_min=preview_texture.UV_MIN, uv_max=preview_texture.UV_MAX)
    dpg.setup_dearpygui()
    dpg.show_viewport()
    dpg.render_dearpygui_frame()
    ctx, error = try_wrap_window_context()
    assert ctx is not None, error
    texture.attach(ctx)
    target = texture.target
    target.begin()
    target.scene_fbo.use()
    target.scene_fbo.clear(*BOTTOM, 1.0, depth=1.0)
    ctx.scissor = (0, SIZE[1] // 2, SIZE[0], SIZE[1] // 2)  # GL rows count up: the top half
    target.scene_fbo.clear(*TOP, 1.0, depth=1.0)
    ctx.scissor = None
    target.end()
    texture.present()
    for _ in range(3):
        dpg.render_dearpygui_frame()
    image = texture.image()
    assert tuple(image[0, 0]) == (0, 255, 0, 255), image[0, 0]  # top row first
    assert tuple(image[-1, 0]) == (188, 124, 0, 255), image[-1, 0]  # sRGB-encoded
    shot = out / "window.png"
    dpg.output_frame_buffer(file=str(shot))
    dpg.render_dearpygui_frame()
    dpg.destroy_context()
    window = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    ys, xs = np.nonzero(np.abs(window - (0, 255, 0)).max(axis=2) < 8)
    assert len(ys) > SIZE[0] * SIZE[1] // 4, "the window shows the green half"
    below = window[ys.max() + 2 : ys.max() + 6, xs.min() + 2]
    assert (np.abs(below - (188, 124, 0)).max(axis=1) < 8).all(), "orange under green: right way up"
    print(f"ok direct={texture.direct}")


if __name__ == "__main__":
    session(sys.argv[1], Path(sys.argv[2]))
