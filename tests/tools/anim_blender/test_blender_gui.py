"""The real animation blender under Xvfb: frames, clicks as a user makes them, edits,
undo/redo, save and reload, the unsaved-changes prompt, a bad folder, shortcuts, the
camera, and a frame-buffer screenshot that shows the soldier.

The session runs in a child process: an EGL context made earlier in the test process
(render tests) and Dear PyGui's GLX context do not mix in one process.
"""

from __future__ import annotations

import inspect
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.gui
ROOT = Path(__file__).resolve().parents[3]
MODELS = ROOT / "assets_src" / "models"
UPPER = {
    "spine_2",
    "neck",
    "head",
    "l_shoulder",
    "l_upper_arm",
    "l_lower_arm",
    "l_hand",
    "r_shoulder",
    "r_upper_arm",
    "r_lower_arm",
    "r_hand",
    "weapon",
}


def test_blender_session(display, tmp_path: Path) -> None:
    env = dict(os.environ, DISPLAY=display)
    result = subprocess.run(
        [sys.executable, "-m", "tests.tools.anim_blender.test_blender_gui", str(tmp_path)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=150,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    print(result.stdout.strip().splitlines()[-1])  # the measured frame rate


def click(tag: str, app_data=None) -> None:
    """Call an item's callback as Dear PyGui would on a click (set_value fires none)."""
    import dearpygui.dearpygui as dpg

    callback = dpg.get_item_configuration(tag)["callback"]
    user_data = dpg.get_item_user_data(tag)
    count = len(inspect.signature(callback).parameters)
    callback(*(tag, app_data, user_data)[:count])


def session(tmp_path: Path) -> None:
    """The scripted editing session (asserts as it goes)."""
    import time

    import dearpygui.dearpygui as dpg
    from PIL import Image

    from game.anim.animator import Animator
    from game.anim.model import load_model
    from tools.anim_blender.app import AnimBlender

    soldier = tmp_path / "models" / "soldier"
    guard = tmp_path / "models" / "guard"
    shutil.copytree(MODELS / "soldier", soldier)
    shutil.copytree(MODELS / "guard", guard)
    out = tmp_path / "out"
    editor = AnimBlender(out, preview_size=(512, 512))
    editor.build()
    editor.show()
    try:
        assert editor.load(soldier), editor.status
        for _ in range(4):
            editor.frame()
        assert editor.viewport.error is None, editor.viewport.error
        assert editor.viewport.renders > 0
        doc, names = editor.doc, editor.doc.joint_names

        # run + fire in the mix (idle was put in on opening)
        click("mix:idle", False)
        click("mix:run", True)
        click("mix:fire", True)
        assert dpg.is_item_shown("track:fire") and not dpg.is_item_shown("track:idle")
        editor.mix.advance(0.05)  # half through fire's fade-in: the cross-fade
        assert 0.3 < editor.mix.weight("fire") < 0.7
        editor.mix.advance(0.1)
        driven = {names[j] for j, d in enumerate(editor.mix.drivers()) if d == "fire"}
        assert driven == UPPER

        # the artist's edit: fire overrides nothing, then the upper body again, by clicks
        click("sel:fire", True)
        click("joints_none")
        assert doc.settings["fire"].prioritized == frozenset()
        editor.frame()
        assert set(editor.mix.drivers()) == {"run"}
        click(f"subtree:{names.index('spine_2')}")
        assert {names[j] for j in doc.settings["fire"].prioritized} == UPPER
        click(f"joint:{names.index('head')}", False)
        assert names.index("head") not in doc.settings["fire"].prioritized
        click("prio:fire", 2)
        click("loop:fire", True)
        click("fade:fire", 0.2)
        click("fade:fire", 0.3)  # one drag: one undo step
        assert (doc.settings["fire"].priority, doc.settings["fire"].loop, doc.settings["fire"].fade) == (2, True, 0.3)
        editor.frame()
        assert editor.mix.animator.clips["fire"].priority == 2
        # undo / redo through the menu and the shortcut keys
        click("menu_undo")
        assert doc.settings["fire"].fade == 0.1 and abs(dpg.get_value("fade:fire") - 0.1) < 1e-6
        editor._ctrl_down = lambda: True
        click("key_y")
        assert doc.settings["fire"].fade == 0.3
        click("key_z")
        click("key_z")
        assert doc.settings["fire"].loop is False and dpg.get_value("loop:fire") is False
        click("key_y")
        click("key_y")
        assert doc.settings["fire"].loop is True and doc.settings["fire"].fade == 0.3
        click(f"joint:{names.index('head')}", True)  # back to the whole upper body
        editor._ctrl_down = lambda: False
        assert doc.dirty and dpg.get_value(f"joint:{names.index('head')}") is True
        # a refused value shows its line and changes nothing
        click("prio:fire", 7)
        assert "0..4" in editor.status and editor.status_is_error and doc.settings["fire"].priority == 2

        # filter box
        click("joint_filter", "ARM")
        shown = [n for j, n in enumerate(names) if dpg.is_item_shown(f"jrow:{j}")]
        assert shown == ["l_upper_arm", "l_lower_arm", "r_upper_arm", "r_lower_arm"]
        click("joint_filter", "")

        # transport: per-animation pause, speed, scrub; Space and R
        click("play:run")
        t_run = editor.mix.time("run")
        editor.mix.advance(0.1)
        assert editor.mix.time("run") == t_run
        click("play:run")
        click("speed:run", 2.0)
        click("time:run", 0.25)
        assert abs(editor.mix.time("run") - 0.25) < 1e-9
        click("key_space")
        assert not editor.mix.playing and dpg.get_item_configuration("play_all")["label"] == "play"
        click("key_space")
        assert editor.mix.playing
        click("key_r")
        assert editor.mix.time("run") == 0.0 and editor.mix.time("fire") == 0.0
        # camera: orbit and pan (drags that started on the preview), zoom
        cam = editor.viewport.camera
        yaw, target = cam.yaw, cam.target
        editor._drag_mode, editor._drag_last = "orbit", (0.0, 0.0)
        click("drag_left", [0, 50.0, 20.0])
        editor.end_drag()
        assert abs(cam.yaw - (yaw - 20.0)) < 1e-9
        editor._drag_mode, editor._drag_last = "pan", (0.0, 0.0)
        click("drag_right", [1, 30.0, 0.0])
        editor.end_drag()
        assert cam.target != target
        distance = cam.distance
        cam.zoom(2)
        assert cam.distance < distance
        click("reset_view")

        # save (Ctrl+S): comments kept, the pack rebuilt, and it plays the same mix
        toml = soldier / "soldier.anim.toml"
        comments = [line for line in toml.read_text().splitlines() if line.lstrip().startswith("#")]
        del editor._ctrl_down  # the real check: no Ctrl held, S does nothing
        click("key_s")
        assert doc.dirty
        editor._ctrl_down = lambda: True
        click("key_s")
        editor._ctrl_down = lambda: False
        assert not doc.dirty and "saved" in editor.status, editor.status
        text = toml.read_text()
        assert all(line in text for line in comments)
        assert tomllib.loads(text)["animations"]["fire"] == {
            "priority": 2,
            "loop": True,
            "prioritized": ["spine_2/**"],
            "fade": 0.3,
        }
        baked = load_model(out / "models" / "soldier.swpak")
        for name, s in doc.settings.items():
            clip = baked.clips[name]
            assert (clip.priority, clip.loop, clip.fade) == (s.priority, s.loop, s.fade)
            assert frozenset(np.flatnonzero(clip.prioritized).tolist()) == s.prioritized
        for _ in range(6):
            editor.frame()
        game = Animator.from_model(baked)
        for inst in editor.mix.animator.layers():
            game.play(inst.name, time=inst.time).age = inst.age
        assert np.allclose(game.model_matrices(), editor.mix.model_matrices(), atol=1e-6)

        # a screenshot of the window that shows the model, its floor and its shadow
        editor.viewport.show_shadows = True
        for _ in range(20):
            editor.frame()
        shot = tmp_path / "blender.png"
        dpg.output_frame_buffer(file=str(shot))
        for _ in range(3):
            editor.frame()
        window = np.asarray(Image.open(shot).convert("RGB")).astype(int)
        assert window.shape[0] > 600 and window.std() > 10
        preview = editor.viewport.image()[..., :3].astype(int)
        clear = np.array([0.11, 0.12, 0.14]) ** (1 / 2.2) * 255
        differs = np.abs(preview - clear).max(axis=2) > 30
        assert differs.mean() > 0.2, "the preview should show the model and its floor"
        centre = preview[128:384, 192:320]
        assert centre.std() > 15, "the soldier stands in the middle of the preview"
        if os.environ.get("SWEETWATER_BLENDER_SHOT"):
            shutil.copy(shot, os.environ["SWEETWATER_BLENDER_SHOT"])

        # frame rate while run + fire play (printed for the report; the load varies)
        frames_before, t0 = editor._frames, time.perf_counter()
        renders_before = editor.viewport.renders
        while time.perf_counter() - t0 < 2.0:
            editor.frame()
        seconds = time.perf_counter() - t0
        fps = (editor._frames - frames_before) / seconds
        preview_fps = (editor.viewport.renders - renders_before) / seconds
        assert editor.viewport.renders > renders_before  # within the frame budget (budget.py)

        # unsaved changes: opening another model asks first
        click("prio:run", 1)
        click("menu_open")  # O / File > Open shows the folder dialog
        assert dpg.is_item_shown("open_dialog")
        dpg.hide_item("open_dialog")
        editor.open_model(guard)
        assert dpg.is_item_shown("discard_prompt") and editor.doc is doc
        click("prompt_cancel")
        assert not dpg.is_item_shown("discard_prompt") and editor.doc is doc and doc.dirty
        editor.open_model(guard)
        click("prompt_discard")
        assert editor.doc.name == "guard" and "aim" in editor.doc.clips
        assert tomllib.loads(toml.read_text())["animations"]["run"]["priority"] == 0
        for _ in range(3):
            editor.frame()
        # closing with unsaved changes asks too
        click("prio:aim", 4)
        editor.request_quit()
        assert dpg.is_item_shown("discard_prompt")
        click("prompt_cancel")
        assert dpg.is_dearpygui_running()

        # a bad folder: an error line in the window, the editor keeps its model
        bad = tmp_path / "models" / "broken"
        shutil.copytree(MODELS / "soldier", bad)
        (bad / "soldier.anim.toml").rename(bad / "broken.anim.toml")
        (bad / "soldier.md5mesh").rename(bad / "broken.md5mesh")
        (bad / "broken.anim.toml").write_text("[animations.fire]\npriority = 3\nloop = maybe\n")
        assert editor.load(bad) is False
        assert "broken.anim.toml:3:" in editor.status and editor.status_is_error
        assert editor.doc.name == "guard"
        for _ in range(2):
            editor.frame()
        print(
            f"editor {fps:.1f} frames/s, preview {preview_fps:.1f} renders/s at 512x512 "
            f"(last preview {editor.viewport.render_ms:.1f} ms)"
        )
    finally:
        dpg.destroy_context()


if __name__ == "__main__":
    session(Path(sys.argv[1]))
