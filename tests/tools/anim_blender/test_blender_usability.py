"""The animation blender as a new user meets it (issue 17 items 7-11), under Xvfb with
real X input (tests/tools/xinput.py) and screen grabs of what the window shows.

Each case runs in a child process of its own (Dear PyGui's GLX context and an EGL
context of other tests do not mix in one process) and acts on frame counts, not seconds:
the machine is loaded.
"""

from __future__ import annotations

import inspect
import os
import shlex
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
CASES = ("placeholder", "open_dialog", "renamed_folder", "undo_keys", "smaller", "budget")


@pytest.mark.parametrize("case", CASES)
def test_blender(case: str, display, tmp_path: Path) -> None:
    env = dict(os.environ, DISPLAY=display, SWEETWATER_STATE_DIR=str(tmp_path / "state"))
    result = subprocess.run(
        [sys.executable, "-m", "tests.tools.anim_blender.test_blender_usability", case, str(tmp_path)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    lines = result.stdout.strip().splitlines()
    if lines:
        print(lines[-1])


# ---------------------------------------------------------------------- helpers (child side)
def click(tag: str, app_data=None) -> None:
    """Call an item's callback as Dear PyGui would on a click (set_value fires none)."""
    import dearpygui.dearpygui as dpg

    callback = dpg.get_item_configuration(tag)["callback"]
    user_data = dpg.get_item_user_data(tag)
    count = len(inspect.signature(callback).parameters)
    callback(*(tag, app_data, user_data)[:count])


def frames(editor, n: int = 3) -> None:
    for _ in range(n):
        editor.frame()


def screen_rect(tag: str) -> tuple[int, int, int, int]:
    """An item's rectangle in screen pixels (the viewport sits at its position, no decorations)."""
    import dearpygui.dearpygui as dpg

    vx, vy = dpg.get_viewport_pos()
    (x, y), (w, h) = dpg.get_item_rect_min(tag), dpg.get_item_rect_size(tag)
    return int(vx + x), int(vy + y), int(w), int(h)


def grab(tag: str) -> np.ndarray:
    """What the screen shows of an item: (H, W, 3) int."""
    from PIL import ImageGrab

    x, y, w, h = screen_rect(tag)
    shot = ImageGrab.grab(bbox=(x, y, x + w, y + h), xdisplay=os.environ["DISPLAY"])
    return np.asarray(shot.convert("RGB")).astype(int)


def background() -> np.ndarray:
    from game.color import linear_to_srgb
    from tools.anim_blender.viewport import CLEAR

    return np.round(linear_to_srgb(CLEAR[:3]) * 255).astype(int)


def assert_plain(region: np.ndarray, what: str) -> None:
    """A region of one colour, the preview's background (no noise)."""
    spread = region.std(axis=(0, 1)).max()
    assert spread < 2.0 and np.abs(region.mean(axis=(0, 1)) - background()).max() < 4, (
        f"{what}: std {spread:.1f}, mean {region.mean(axis=(0, 1))}"
    )


def type_text(x, editor, text: str) -> None:
    """Type as a user does: a frame between keys (Dear PyGui takes one key event a frame)."""
    for ch in text:
        x.key(ch)
        editor.frame()


def chord(x, editor, combo: str) -> None:
    """Press a combination as a hand does, a frame between each change: Ctrl down, Z down,
    Z up, Ctrl up."""
    *mods, key = combo.split("+")
    for mod in mods:
        x.key(mod, down=True)
        editor.frame()
    x.key(key, down=True)
    editor.frame()
    x.key(key, down=False)
    editor.frame()
    for mod in reversed(mods):
        x.key(mod, down=False)
        editor.frame()


def point(tag: str, fx: float = 0.5, fy: float = 0.5) -> tuple[int, int]:
    x, y, w, h = screen_rect(tag)
    return int(x + w * fx), int(y + h * fy)


def make_editor(tmp: Path, size: int = 256):
    from tools.anim_blender.app import AnimBlender

    editor = AnimBlender(tmp / "out", preview_size=(size, size))
    editor.build()
    editor.show()
    return editor


def copy_models(tmp: Path) -> tuple[Path, Path]:
    soldier, guard = tmp / "models" / "soldier", tmp / "models" / "guard"
    if not soldier.exists():
        shutil.copytree(MODELS / "soldier", soldier)
        shutil.copytree(MODELS / "guard", guard)
    return soldier, guard


# ---------------------------------------------------------------------- the cases
def case_placeholder(tmp: Path) -> None:
    """Item 8: no noise in the preview, a "no model" placeholder, no squashed table."""
    import dearpygui.dearpygui as dpg

    soldier, _ = copy_models(tmp)
    editor = make_editor(tmp)
    frames(editor, 3)
    shot = grab("preview_image")  # no model: the background with a line of text
    h, w = shot.shape[:2]
    for corner in (shot[: h // 4, : w // 4], shot[-h // 4 :, -w // 4 :], shot[: h // 4, -w // 4 :]):
        assert_plain(corner, "no model, a corner")
    assert shot[h // 3 : 2 * h // 3].std() > 5, "the placeholder says there is no model"
    assert editor.load(tmp / "models" / "missing") is False
    frames(editor, 2)
    assert_plain(grab("preview_image")[: h // 4, : w // 4], "after a failed open")

    assert editor.load(soldier), editor.status
    editor.frame()  # the first frame after opening: the panels, and no preview yet
    shot = grab("preview_image")
    assert_plain(shot[: h // 4, : w // 4], "loading, a corner")
    x_name, x_prio = dpg.get_item_rect_min("sel:idle")[0], dpg.get_item_rect_min("prio:idle")[0]
    assert x_prio - x_name >= 100, f"the animation column is squashed ({x_prio - x_name} px)"
    assert dpg.get_item_state("sel:idle")["content_region_avail"][0] >= 100
    for _ in range(60):
        editor.frame()
        if editor.viewport.renders:
            break
    frames(editor, 2)
    assert editor.viewport.renders and editor.viewport.error is None, editor.viewport.error
    shot = grab("preview_image")
    assert np.abs(shot - background()).max(axis=2).mean() > 20, "the preview shows the model and its floor"
    dpg.destroy_context()


def case_open_dialog(tmp: Path) -> None:
    """Item 7: a typed absolute path is used as typed; the dialog starts in the model's folder."""
    import dearpygui.dearpygui as dpg

    from tests.tools.xinput import XInput

    soldier, guard = copy_models(tmp)
    editor = make_editor(tmp)
    assert editor.load(soldier)
    frames(editor, 3)
    click("menu_open")
    frames(editor, 3)
    assert dpg.is_item_shown("open_dialog")
    assert Path(dpg.get_value("open_dialog:path")) == soldier.resolve()  # starts in the model's folder
    # type an absolute path into the field with the keyboard, then Enter
    x = XInput()
    x.move(*point("open_dialog:path"))
    x.button(True)
    x.button(False)
    frames(editor, 3)
    x.key("ctrl+a")
    frames(editor, 2)
    type_text(x, editor, str(guard.resolve()))
    for _ in range(120):  # the window takes the queued keys a few a frame
        if dpg.get_value("open_dialog:path") == str(guard.resolve()):
            break
        editor.frame()
    assert dpg.get_value("open_dialog:path") == str(guard.resolve()), dpg.get_value("open_dialog:path")
    x.key("return")
    frames(editor, 4)
    assert editor.doc is not None and editor.doc.name == "guard", editor.status
    assert not dpg.is_item_shown("open_dialog")
    # a path that is not there: its own line, the dialog stays up
    click("menu_open")
    dpg.set_value("open_dialog:path", "/no/such/models/soldier")
    click("open_dialog:ok")
    frames(editor, 2)
    assert dpg.is_item_shown("open_dialog")
    assert dpg.get_value("open_dialog:error") == "/no/such/models/soldier: not a folder"
    # click through the list: up, then the sibling model folder
    dpg.set_value("open_dialog:path", str(guard))
    click("open_dialog:refresh")
    click("open_dialog:up")
    assert Path(dpg.get_value("open_dialog:path")) == guard.parent
    assert "model" in dpg.get_item_configuration("open_dialog:dir:soldier")["label"]
    click("open_dialog:dir:soldier")
    click("open_dialog:ok")
    frames(editor, 2)
    assert editor.doc.name == "soldier" and not dpg.is_item_shown("open_dialog")
    # relative paths are relative to the working folder, like the command line's
    click("menu_open")
    dpg.set_value("open_dialog:path", os.path.relpath(guard, Path.cwd()))
    click("open_dialog:ok")
    assert editor.doc.name == "guard", editor.status
    x.close()
    dpg.destroy_context()


def case_renamed_folder(tmp: Path) -> None:
    """Item 10: a copy of a model under another folder name opens, edits and saves."""
    import dearpygui.dearpygui as dpg

    copy = tmp / "models" / "soldier_src"
    shutil.copytree(MODELS / "soldier", copy)
    editor = make_editor(tmp)
    assert editor.load(copy), editor.status
    assert editor.doc.toml_path == copy / "soldier.anim.toml"
    click("prio:run", 2)
    editor._ctrl_down = lambda: True
    click("key_s")
    assert not editor.doc.dirty, editor.status
    assert tomllib.loads((copy / "soldier.anim.toml").read_text())["animations"]["run"]["priority"] == 2
    assert (tmp / "out" / "models" / "soldier_src.swpak").exists()
    # a misnamed anim.toml: the line says what to rename
    bad = tmp / "models" / "hero"
    shutil.copytree(MODELS / "soldier", bad)
    (bad / "soldier.anim.toml").rename(bad / "settings.anim.toml")
    assert editor.load(bad) is False
    assert "rename settings.anim.toml to soldier.anim.toml" in editor.status, editor.status
    dpg.destroy_context()


def case_undo_keys(tmp: Path) -> None:
    """Item 9: Ctrl+Z / Ctrl+Y undo and redo one step per press, also while the field
    just typed into still has the keyboard."""
    import dearpygui.dearpygui as dpg

    from tests.tools.xinput import XInput

    soldier, _ = copy_models(tmp)
    editor = make_editor(tmp)
    assert editor.load(soldier)
    frames(editor, 4)
    doc = editor.doc
    start = doc.settings["fire"]
    click("loop:fire", True)  # step 1
    click("fade:fire", 0.4)  # step 2
    x = XInput()
    x.move(*point("prio:fire", 0.25))  # step 3: typed into the priority field
    x.button(True)
    x.button(False)
    frames(editor, 3)
    assert dpg.is_item_active("prio:fire")
    for value in "12":  # steps 3 and 4: two values typed in one go, the field keeps the keyboard
        x.key("backspace")
        editor.frame()
        x.key(value)
        frames(editor, 3)
    assert doc.settings["fire"].priority == 2, doc.settings["fire"]
    assert dpg.is_item_active("prio:fire")
    seen = []
    for _ in range(4):
        chord(x, editor, "ctrl+z")
        frames(editor, 3)
        s = doc.settings["fire"]
        seen.append((s.priority, s.fade, s.loop, dpg.get_value("prio:fire")))
    p0 = start.priority
    assert seen == [
        (1, 0.4, True, 1),
        (p0, 0.4, True, p0),
        (p0, start.fade, True, p0),
        (p0, start.fade, start.loop, p0),
    ], seen
    for _ in range(4):
        chord(x, editor, "ctrl+y")
        frames(editor, 3)
    s = doc.settings["fire"]
    assert (s.priority, s.fade, s.loop) == (2, 0.4, True) and dpg.get_value("prio:fire") == 2
    x.close()
    dpg.destroy_context()


def case_smaller(tmp: Path) -> None:
    """Item 11: the command box and its copy button, the stats line when paused, Save As,
    Revert, and the mix remembered per model."""
    import dearpygui.dearpygui as dpg

    from tools.anim_blender.app import AnimBlender
    from tools.anim_blender.mix_memory import MixMemory

    soldier, guard = copy_models(tmp)
    deep = tmp / "a_rather_long_folder_name" / "with_more_of_it_below" / "and_more" / "out"
    editor = make_editor(tmp)
    editor.out_root = deep
    assert editor.load(soldier)
    click("mix:idle", False)
    click("mix:run", True)
    click("mix:fire", True)
    frames(editor, 4)
    assert "2 playing" in dpg.get_value("stats")
    click("play_all")  # paused: the command's times stay put while it is read
    frames(editor, 2)
    assert "playing" not in dpg.get_value("stats") and "all paused" in dpg.get_value("stats")
    # the command: every line fits the box, and it is exactly the copied command
    text = dpg.get_value("cli_command")
    box = dpg.get_item_rect_size("cli_command")[0]
    for line in text.splitlines():
        assert dpg.get_text_size(line)[0] <= box - 8, (line, box)
    click("cli_copy")
    copied = shlex.split(dpg.get_clipboard_text())
    assert copied == shlex.split(text.replace("\\\n", "")) == editor.command_args()
    assert copied[2] == str((deep / "models" / "soldier.swpak").resolve())
    assert copied.count("--anim") == 2
    click("play_all")
    click("play:run")
    frames(editor, 2)
    assert "1 playing, 1 paused" in dpg.get_value("stats"), dpg.get_value("stats")
    click("play:run")
    # revert: back to the saved settings, and Ctrl+Z brings the edit back
    before = editor.doc.settings["fire"].priority
    click("prio:fire", 1)
    click("menu_revert")
    assert editor.doc.settings["fire"].priority == before and not editor.doc.dirty
    assert dpg.get_value("prio:fire") == before
    editor.undo()
    assert editor.doc.settings["fire"].priority == 1 and editor.doc.dirty
    # save as: a new model folder with the edit; the original is left as saved
    original_toml = (soldier / "soldier.anim.toml").read_text()
    click("menu_save_as")
    assert Path(dpg.get_value("save_as_dialog:path")) == soldier.resolve().with_name("soldier_copy")
    click("save_as_dialog:ok")
    frames(editor, 2)
    copy = soldier.resolve().with_name("soldier_copy")
    assert not dpg.is_item_shown("save_as_dialog"), dpg.get_value("save_as_dialog:error")
    assert editor.doc.folder == copy and not editor.doc.dirty, editor.status
    assert tomllib.loads((copy / "soldier.anim.toml").read_text())["animations"]["fire"]["priority"] == 1
    assert (soldier / "soldier.anim.toml").read_text() == original_toml
    assert (deep / "models" / "soldier_copy.swpak").exists()
    assert {p.name for p in copy.glob("*.md5anim")} == {p.name for p in soldier.glob("*.md5anim")}
    click("menu_save_as")
    dpg.set_value("save_as_dialog:path", str(copy))
    click("save_as_dialog:ok")
    assert "already exists" in dpg.get_value("save_as_dialog:error")
    click("save_as_dialog:cancel")
    # the mix is remembered per model: across opens, and in a later session
    assert editor.load(soldier)
    frames(editor, 2)
    assert editor.mix_choice().active == ["run", "fire"]
    click("speed:fire", 0.5)
    assert editor.load(guard)
    assert editor.mix_choice().active == ["idle"]
    assert editor.load(soldier)
    assert editor.mix_choice().active == ["run", "fire"] and editor.mix.tracks["fire"].speed == 0.5
    assert not editor.mix.tracks["idle"].active and dpg.get_value("mix:run") is True
    editor.request_quit()  # remembers the mix on the way out
    dpg.destroy_context()
    later = AnimBlender(tmp / "out", preview_size=(128, 128), memory=MixMemory())
    later.build()
    later.show()
    assert later.load(soldier)
    assert later.mix_choice().active == ["run", "fire"]
    dpg.destroy_context()


def case_budget(tmp: Path) -> None:
    """Item 11 (the responsiveness rule): a slow preview draws less often and at fewer
    pixels, so the window keeps most of the frame rate it has without the preview."""
    import time

    import dearpygui.dearpygui as dpg

    soldier, _ = copy_models(tmp)
    editor = make_editor(tmp, size=512)
    assert editor.load(soldier)
    frames(editor, 10)

    def rate(n: int) -> tuple[float, int]:
        t0, renders = time.perf_counter(), editor.viewport.renders
        for _ in range(n):
            editor.frame()
        return n / (time.perf_counter() - t0), editor.viewport.renders - renders

    real_fps, real_renders = rate(60)  # the idle mix as it is (printed for the notes)
    editor.mix.playing = False
    ui_fps, _ = rate(40)  # nothing to draw: the window alone
    editor.mix.playing = True
    render = editor.viewport._render

    def slow_render(mix):  # a preview that takes 150 ms at 512x512 (as llvmpipe under load), by pixels
        time.sleep(0.15 * editor.viewport.scale**2)
        return render(mix)

    editor.viewport._render = slow_render
    rate(40)  # the budget finds the cost
    slow_fps, slow_renders = rate(60)
    assert slow_renders >= 3, "the preview still plays"
    assert editor.budget.scale < 1.0, "fewer pixels when slow"
    assert slow_fps >= 0.55 * ui_fps, (slow_fps, ui_fps)
    print(
        f"blender: {real_fps:.1f} frames/s with the idle mix ({real_renders / 60 * real_fps:.1f} previews/s), "
        f"{ui_fps:.1f} without drawing; a 150 ms preview: {slow_fps:.1f} frames/s at scale {editor.budget.scale}"
    )
    dpg.destroy_context()


if __name__ == "__main__":
    globals()[f"case_{sys.argv[1]}"](Path(sys.argv[2]))
