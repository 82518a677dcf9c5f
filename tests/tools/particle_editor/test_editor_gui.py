"""The editor under Xvfb: drive frames, click as a user would, edit, undo, save, reopen,
and a screenshot that shows particles.

The session runs in a child process: a headless EGL context made earlier in the test
process (the render tests) and Dear PyGui's GLX context do not mix in one process.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.gui


def click(tag: str, app_data=None) -> None:
    import dearpygui.dearpygui as dpg

    callback = dpg.get_item_configuration(tag)["callback"]
    user_data = dpg.get_item_user_data(tag)
    import inspect

    count = len(inspect.signature(callback).parameters)  # Dear PyGui passes as many as taken
    callback(*(tag, app_data, user_data)[:count])


def wait_for_preview(editor, frames: int = 2, timeout: float = 60.0) -> None:
    """Run the editor until the preview has shown ``frames`` new frames of the current
    document (the preview paces itself to the UI, so under load that takes a while)."""
    import time

    for _ in range(3):
        editor.frame()
    editor.preview.settle()
    shown, deadline = editor.preview.frames_shown, time.monotonic() + timeout
    while editor.preview.frames_shown < shown + frames:
        p = editor.preview
        assert time.monotonic() < deadline, (
            f"the preview showed no frame: stage {p._stage}, player {p.player is not None}, ctx {p.ctx is not None}, "
            f"surface {p._surface is not None}, enabled {p.enabled}, next {p._next is not None}, "
            f"interval {p._interval:.2f}, playing {p.playing}, catching up {p.catching_up}, size {p.size}"
        )
        editor.frame()


def test_editor_session(display, tmp_path: Path) -> None:
    env = dict(
        os.environ,
        DISPLAY=display,
        XDG_CACHE_HOME=str(tmp_path / "cache"),
        SWEETWATER_CONFIG_DIR=str(tmp_path / "config"),  # recent files
    )
    root = Path(__file__).resolve().parents[3]
    result = subprocess.run(
        [sys.executable, "-m", "tests.tools.particle_editor.test_editor_gui", str(tmp_path)],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]


def session(tmp_path: Path) -> None:
    """The scripted editing session (asserts as it goes)."""
    import dearpygui.dearpygui as dpg

    from tools.particle_editor.app import ParticleEditor
    from tools.particle_editor.document import EffectDocument

    editor = ParticleEditor(EffectDocument.from_preset("fire"), preview_size=(320, 240))
    editor.build()
    editor.show()
    try:
        for _ in range(5):
            editor.frame()
        editor.preview.settle()
        assert editor.preview.error is None, editor.preview.error
        assert editor.preview.player.system.count > 0
        # inspector edit, as a drag would report it
        click("f:shape.radius", 0.5)
        assert editor.doc.effect.emitters[0].shape.radius == 0.5
        click("f:emission.looping", False)
        assert editor.doc.effect.emitters[0].emission.looping is False
        editor.undo()
        assert editor.doc.effect.emitters[0].emission.looping is True
        # a refused value shows the loader's message, the editor goes on
        click("f:emission.duration", -1.0)
        assert "must be > 0" in editor.status and editor.doc.effect.emitters[0].emission.duration == 1.0
        # curves and gradients
        n_keys = len(editor.doc.effect.emitters[0].over_lifetime.size.keys)
        click("f:over_lifetime.size.add")
        assert len(editor.doc.effect.emitters[0].over_lifetime.size.keys) == n_keys + 1
        dpg.set_value("f:over_lifetime.size.k0", (0.0, 0.9))
        click("f:over_lifetime.size.k0")
        assert editor.doc.effect.emitters[0].over_lifetime.size.keys[0] == (0.0, 0.9)
        n_stops = len(editor.doc.effect.emitters[0].over_lifetime.color.stops)
        click("f:over_lifetime.color.add")
        assert len(editor.doc.effect.emitters[0].over_lifetime.color.stops) == n_stops + 1
        click("f:over_lifetime.color.c0", [255.0, 0.0, 0.0, 255.0])
        assert editor.doc.effect.emitters[0].over_lifetime.color.stops[0][1] == (1.0, 0.0, 0.0, 1.0)
        # the tree
        click("tree_dup")
        assert [n for _, _, n in editor.doc.emitter_paths()][:2] == ["flames", "flames_copy"]
        click("tree_remove")
        assert len(editor.doc.emitter_paths()) == 2
        # timeline scrubbing equals playing
        click("timeline", 0.5)
        editor.preview.settle()  # seeks run on the preview's own thread
        assert not editor.preview.playing and abs(editor.preview.player.time - 0.5) < 1e-9
        for _ in range(3):
            editor.frame()
        # orbit: a drag that started on the preview turns the camera
        editor._drag_from = (0.0, 12.0)
        editor._on_drag("orbit_drag", [0, 50.0, 20.0])
        editor._end_drag()
        assert (editor.preview.yaw, editor.preview.pitch) == (-20.0, 18.0)
        # save, reopen
        out = tmp_path / "campfire.particle.json"
        assert editor.save(out) and not editor.doc.dirty
        assert editor.open_file(out)
        assert editor.doc.effect.emitters[0].shape.radius == 0.5
        # the file dialog's answer opens (or saves) what was picked
        click("menu_open")
        assert dpg.is_item_shown("file_dialog")
        click("file_dialog", {"file_path_name": str(out)})
        assert editor.doc.path == out and not editor.doc.dirty
        dpg.hide_item("file_dialog")
        # a bad file: an error line, the editor keeps its document
        bad = tmp_path / "bad.particle.json"
        bad.write_text("{")
        assert not editor.open_file(bad) and "invalid JSON" in editor.status
        assert editor.doc.path == out
        # discard prompt
        click("f:shape.radius", 0.3)
        click("new_smoke")
        assert dpg.is_item_shown("discard_prompt") and editor.doc.path == out
        click("prompt_discard")
        assert editor.doc.effect.name == "new_smoke"
        # screenshot shows particles
        click("play")
        shot = tmp_path / "editor.png"
        wait_for_preview(editor, frames=3)
        dpg.output_frame_buffer(file=str(shot))
        for _ in range(3):
            editor.frame()
        from PIL import Image

        image = np.asarray(Image.open(shot).convert("RGB")).astype(int)
        pixels = editor.preview.image()
        assert pixels.shape == (*editor.preview.size[::-1], 4)
        assert (pixels[..., :3].max(axis=2) > 0.3 * 255).sum() > 100, "the preview should show smoke"
        assert image.shape[0] > 400 and image.std() > 10
        if os.environ.get("SWEETWATER_EDITOR_SHOT"):
            shutil.copy(shot, os.environ["SWEETWATER_EDITOR_SHOT"])
    finally:
        dpg.destroy_context()


if __name__ == "__main__":
    session(Path(sys.argv[1]))
