"""The particle editor as artists use it (issue 17 items 2-6), each driven through the real
program under Xvfb: real key strokes and mouse drags (XTEST, tests/tools/x11_input.py)
where the behaviour is about input, the Dear PyGui API elsewhere.

Each session runs in a child process of its own (a headless EGL context made earlier in
the test process and Dear PyGui's GLX context do not mix in one process).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.gui

MODULE = "tests.tools.particle_editor.test_artist_gui"
ROOT = Path(__file__).resolve().parents[3]


def _session(display: str, tmp_path: Path, name: str, *args: str, timeout: float = 300) -> None:
    env = dict(
        os.environ,
        DISPLAY=display,
        XDG_CACHE_HOME=str(tmp_path / "cache"),
        SWEETWATER_CONFIG_DIR=str(tmp_path / "config"),
    )
    result = subprocess.run(
        [sys.executable, "-m", MODULE, name, str(tmp_path), *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-4000:]


def test_typed_values_are_one_edit_when_the_field_is_left(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "typing")


def test_an_edit_after_600_s_of_preview_costs_what_it_costs_at_1_s(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "late-edit")


def test_the_ui_keeps_its_frame_rate_while_a_heavy_preview_runs(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "pacing")


def test_real_input_at_a_human_pace_lands_while_a_heavy_preview_runs(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "input-under-load")


def test_the_preview_fills_its_pane_with_a_resolution_control(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "fill")


def test_saving_from_the_editor_writes_what_was_set(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "save")


def test_status_title_reload_and_recent_files(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "files")
    _session(display, tmp_path, "recent-again")  # a second start remembers them


def test_a_failed_open_from_the_command_line_leaves_nothing_unsaved(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "failed-open")


def test_the_shape_gizmo_resizes_the_shape_by_dragging(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "gizmo")


def test_sprite_textures_reload_when_their_files_change(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "textures")


def test_the_preview_stays_undimmed_while_a_colour_picker_is_open(display, tmp_path: Path) -> None:
    _session(display, tmp_path, "picker")


# ----------------------------------------------------------------------------- helpers


def _start(document=None, threaded: bool = True):
    """A built, shown editor at the screen's corner (so real input can reach all of it)."""
    import dearpygui.dearpygui as dpg

    from tools.particle_editor.app import ParticleEditor

    editor = ParticleEditor(document) if threaded else ParticleEditor(document, threaded=False)
    editor.build()
    editor.show()
    dpg.set_viewport_pos([0, 0])
    for _ in range(5):
        editor.frame()
    return editor


def _stop(editor) -> None:
    import dearpygui.dearpygui as dpg

    close = getattr(editor.preview, "close", None)  # the preview's simulation thread
    if close is not None:
        close()
    dpg.destroy_context()


def _until(editor, condition, what: str, timeout: float = 90.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        editor.frame()


class _Input:
    """Real X input aimed at Dear PyGui items of this editor."""

    def __init__(self, editor) -> None:
        from tests.tools.x11_input import XInput

        self.editor = editor
        self.x = XInput(os.environ["DISPLAY"])

    def pump(self, frames: int = 2) -> None:
        for _ in range(frames):
            time.sleep(0.01)
            self.editor.frame()

    def at(self, tag: str, dx: float = 10, dy: float = 8) -> tuple[float, float]:
        import dearpygui.dearpygui as dpg

        x0, y0 = dpg.get_item_rect_min(tag)
        vx, vy = dpg.get_viewport_pos()
        return vx + x0 + dx, vy + y0 + dy

    def click(self, x: float, y: float, ctrl: bool = False) -> None:
        self.x.move(x, y)
        self.pump(2)
        if ctrl:
            self.x.key("Control_L", True)
            self.pump(1)
        self.x.button(True)
        self.pump(2)
        self.x.button(False)
        self.pump(2)
        if ctrl:
            self.x.key("Control_L", False)
            self.pump(2)

    def key(self, key: str, ctrl: bool = False) -> None:
        if ctrl:
            self.x.key("Control_L", True)
        self.x.key(key, True)
        self.pump(1)
        self.x.key(key, False)
        if ctrl:
            self.x.key("Control_L", False)
        self.pump(2)

    def drag(self, start: tuple[float, float], end: tuple[float, float], steps: int = 8) -> None:
        self.x.move(*start)
        self.pump(2)
        self.x.button(True)
        self.pump(2)
        for i in range(1, steps + 1):
            f = i / steps
            self.x.move(start[0] + (end[0] - start[0]) * f, start[1] + (end[1] - start[1]) * f)
            self.pump(1)
        self.pump(2)
        self.x.button(False)
        self.pump(3)


def _colour(tag: str) -> list[int]:
    """An item's text colour as 0..255 RGB (Dear PyGui keeps it as 0..1 floats)."""
    import dearpygui.dearpygui as dpg

    colour = dpg.get_item_configuration(tag)["color"][:3]
    scale = 255.0 if max(colour) <= 1.0 else 1.0
    return [round(c * scale) for c in colour]


def _copy_preset(tmp_path: Path, name: str) -> Path:
    import shutil

    from tools.particle_editor.document import PRESETS_DIR

    folder = tmp_path / "effects"
    folder.mkdir(exist_ok=True)
    out = folder / f"{name}.particle.json"
    shutil.copy(PRESETS_DIR / f"{name}.particle.json", out)
    shutil.copytree(PRESETS_DIR / "textures", folder / "textures", dirs_exist_ok=True)
    return out


# ----------------------------------------------------------------------------- sessions


def typing(tmp_path: Path) -> None:
    """Typing into a slider, a colour picker's hex field and a text field: no edit and no
    undo step per key; one of each when the field is left (Enter, or a click elsewhere)."""

    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.from_preset("fire"))
    ui = _Input(editor)
    try:
        doc = editor.doc
        # a number typed into a slider (Ctrl+click turns it into a text field)
        ui.click(*ui.at("f:emission.duration"), ctrl=True)
        ui.key("a", ctrl=True)
        revision, steps = doc.revision, len(doc.undo_stack)
        for key in ("2", "period", "5"):
            ui.key(key)
            assert doc.effect.emitters[0].emission.duration == 1.0, "a key stroke became an edit"
            assert doc.revision == revision and len(doc.undo_stack) == steps
        ui.key("Return")
        assert doc.effect.emitters[0].emission.duration == 2.5, doc.effect.emitters[0].emission.duration
        assert doc.revision == revision + 1 and len(doc.undo_stack) == steps + 1
        # a hex colour typed into the colour picker
        editor.preview.playing = False
        before = _screenshot(ui)
        ui.click(*ui.at("f:start.color.min", 190, 8))  # the swatch opens the picker
        ui.click(*_picker_hex(before, _screenshot(ui)))
        ui.key("a", ctrl=True)
        revision, steps = doc.revision, len(doc.undo_stack)
        for key in "ff0000ff":
            ui.key(key)
            assert doc.revision == revision, "a key stroke in the hex field became an edit"
        ui.key("Return")
        colour = doc.get("emitters[0]", "start.color")["min"]
        assert colour == [1.0, 0.0, 0.0, 1.0], (colour, doc.revision - revision)
        assert doc.revision == revision + 1 and len(doc.undo_stack) == steps + 1
        ui.click(*ui.at("child_trigger", 10, 120))  # a click outside closes the picker
        # a text field left by clicking elsewhere
        ui.click(*ui.at("rename", 150, 8))
        ui.key("End")
        revision = doc.revision
        for key in "xy":
            ui.key(key)
            assert doc.effect.emitters[0].name == "flames" and doc.revision == revision
        ui.click(*ui.at("child_trigger", 10, 120))  # empty panel space below the tree's controls
        assert doc.effect.emitters[0].name == "flamesxy" and doc.revision == revision + 1, (
            doc.revision - revision,
            doc.undo_stack[-3:],
        )
    finally:
        _stop(editor)


def _screenshot(ui) -> np.ndarray:
    """The window as the user sees it, (H, W) grey levels."""
    import dearpygui.dearpygui as dpg
    from PIL import Image

    shot = Path(os.environ.get("TMPDIR", "/tmp")) / f"editor-{os.getpid()}.png"
    dpg.output_frame_buffer(file=str(shot))
    ui.pump(3)
    image = np.asarray(Image.open(shot).convert("L")).astype(int)
    shot.unlink()
    return image


def _picker_hex(before: np.ndarray, after: np.ndarray) -> tuple[float, float]:
    """Where the open colour picker's "#RRGGBBAA" field is: the picker is an ImGui popup
    with no item of its own, so find it as what appeared over the inspector (the preview
    panel, whose stats change every frame, is left out) and aim at its last row."""
    import dearpygui.dearpygui as dpg

    left = int(dpg.get_item_rect_min("section:Emission")[0])
    changed = np.abs(after[:, left:] - before[:, left:]) > 12
    rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
    assert len(rows) > 100 and len(cols) > 100, "no colour picker opened"
    top, bottom, x0 = rows[0], rows[-1], left + cols[0]
    assert bottom - top > 200, (top, bottom)
    vx, vy = dpg.get_viewport_pos()
    return vx + x0 + 60, vy + bottom - 14


def late_edit(tmp_path: Path) -> None:
    """After 600 s of preview an inspector edit shows within a bounded number of steps (the
    same as at 2 s), applied to the document at once while the preview catches up."""

    from game.particles.player import EffectPlayer
    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.from_preset("fire"))
    try:
        _until(editor, lambda: editor.preview.player is not None, "the preview")
        costs = []
        settle = getattr(editor.preview, "settle", lambda: None)
        for when in (2.0, 600.0):
            editor.preview.playing = False
            settle()
            editor.preview.player.system.step_index = round(when * 60)  # as if it had played that long
            counted = []
            step = EffectPlayer.step

            def counting(self, steps: int = 1, counted=counted, step=step) -> None:
                counted.append(steps)
                assert sum(counted) < 2000, "the edit replays the effect from 0"
                step(self, steps)

            EffectPlayer.step = counting
            try:
                click("f:shape.radius", 0.3 if when < 10 else 0.4)
                assert editor.doc.effect.emitters[0].shape.radius in (0.3, 0.4)  # the document has it at once
                frames = editor._frames
                _until(
                    editor,
                    lambda f=frames: not getattr(editor.preview, "catching_up", False) and editor._frames > f + 1,
                    "the catch-up",
                )
            finally:
                EffectPlayer.step = step
            shown = editor.preview.player
            assert shown.compiled.effect.emitters[0].shape.radius == editor.doc.effect.emitters[0].shape.radius
            assert abs(shown.time - when) % 1.0 < 1e-6 or abs(shown.time - when) % 1.0 > 1 - 1e-6  # its loop position
            costs.append(sum(counted))
        assert costs[1] <= costs[0] + 1, costs
    finally:
        _stop(editor)


def pacing(tmp_path: Path) -> None:
    """20,000 sparks: the UI runs at most of its own frame rate while the preview runs
    (measured in turns with the preview switched off, the machine being shared), and the
    preview, not the UI, gives way (fewer frames of its own, lower resolution)."""

    from tools.particle_editor.measure import dense

    editor = _start(dense("sparks", 20000))
    try:
        for _ in range(30):
            editor.frame()
        ratios = []
        for _ in range(3):
            running, base = _ui_rate(editor, 2.5), _ui_rate_alone(editor, 2.5)
            ratios.append(running / base)
            print(f"UI {running:.1f} frames/s with the preview, {base:.1f} alone")
        assert max(ratios) > 0.5, ratios
        assert editor.preview.frames_shown > 0
        assert editor.preview.side is not None, editor.preview.side_error  # drawn beside the UI
        # when the UI is slow the preview slows down first, then lowers its resolution
        from tools.particle_editor.preview import SCALES

        preview = editor.preview
        before = preview.effective_scale()
        for _ in range(40):
            preview.note_ui_frame(0.2)
            preview._pace_t0 = 0.0
        assert preview._interval > 0.2 and preview.sim.share < 0.2
        assert preview.effective_scale() < before or before == SCALES[-1]
    finally:
        _stop(editor)


def input_under_load(tmp_path: Path) -> None:
    """20,000 sparks playing; a drag on a field and a click on a section header sent at a
    person's pace (on X's clock, from a thread, while the editor runs its frames): the drag
    is one edit of the whole movement, the click opens the header it was aimed at."""
    import threading

    import dearpygui.dearpygui as dpg

    from tests.tools.x11_input import XInput
    from tools.particle_editor.measure import dense

    editor = _start(dense("sparks", 20000))
    try:
        _until(editor, lambda: editor.preview.player is not None, "the preview")
        for _ in range(30):
            editor.frame()
        doc, field = editor.doc, "emission.duration"
        before, steps = float(doc.get("emitters[0]", field)), len(doc.undo_stack)
        vx, vy = dpg.get_viewport_pos()
        fx, fy = dpg.get_item_rect_min(f"f:{field}")
        hx, hy = dpg.get_item_rect_min(_header("Shape"))
        assert not dpg.get_value(_header("Shape"))
        start, pixels = (vx + fx + 40, vy + fy + 8), 120  # speed 0.01 a pixel: + 1.2 s
        done = threading.Event()

        def person() -> None:  # what a hand does, on the wall clock, whatever the frame rate
            x = XInput(os.environ["DISPLAY"])
            try:
                x.move(*start)
                time.sleep(0.3)
                x.button(True)
                time.sleep(0.15)
                for i in range(1, 13):
                    x.move(start[0] + pixels * i / 12, start[1])
                    time.sleep(0.04)
                time.sleep(0.15)
                x.button(False)
                time.sleep(0.3)
                x.move(vx + hx + 60, vy + hy + 8)
                time.sleep(0.3)
                x.button(True)
                time.sleep(0.08)
                x.button(False)
            finally:
                x.close()
                done.set()

        hand = threading.Thread(target=person)
        frames = editor._frames
        hand.start()
        while not done.is_set():
            editor.frame()
        hand.join()
        for _ in range(10):  # the last events reach the program within a few frames
            editor.frame()
        after = float(doc.get("emitters[0]", field))
        print(f"{editor._frames - frames} UI frames during the input; duration {before} -> {after}")
        assert abs(after - before - pixels * 0.01) < 0.25, (before, after)  # the whole drag, none of it lost
        assert len(doc.undo_stack) == steps + 1, doc.undo_stack[-3:]  # one drag, one undo step
        assert dpg.get_value(_header("Shape")), "the click did not open the header it was aimed at"
    finally:
        _stop(editor)


def _header(title: str) -> int | str:
    """The inspector's section header of that title (found by its label: it is rebuilt)."""
    import dearpygui.dearpygui as dpg

    for item in dpg.get_item_children("inspector", 1):
        if dpg.get_item_label(item) == title:
            return item
    raise AssertionError(f"no section {title!r}")


def _ui_rate(editor, seconds: float) -> float:
    frames, t0 = editor._frames, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        editor.frame()
    return (editor._frames - frames) / (time.perf_counter() - t0)


def _ui_rate_alone(editor, seconds: float) -> float:
    """The UI's frame rate with the preview neither simulated nor drawn (the baseline)."""
    preview = editor.preview
    if hasattr(preview, "enabled"):
        preview.enabled = False
        try:
            with preview.sim.hold():
                return _ui_rate(editor, seconds)
        finally:
            preview.enabled = True
    render, advance = preview.render, preview.advance  # the editor before the pacing
    preview.render, preview.advance = (lambda finish=True: False), (lambda: None)
    try:
        return _ui_rate(editor, seconds)
    finally:
        preview.render, preview.advance = render, advance


def fill(tmp_path: Path) -> None:
    """The preview fills its pane above the controls, with square pixels (the render's
    aspect is the pane's), follows the window's size, and renders at the chosen scale."""
    import dearpygui.dearpygui as dpg

    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.from_preset("smoke"))
    try:

        def fills() -> tuple[float, float]:
            widget = "preview_draw" if dpg.does_item_exist("preview_draw") else "preview_image"
            pane_w, pane_h = dpg.get_item_rect_size("preview_panel")
            shown_w, shown_h = dpg.get_item_rect_size(widget)
            controls = dpg.get_item_rect_size("preview_controls")[1] if dpg.does_item_exist("preview_controls") else 0
            assert shown_w >= pane_w - 30 and shown_h + controls >= pane_h - 50, (pane_w, pane_h, shown_w, shown_h)
            return shown_w, shown_h

        def check(scale: float) -> None:
            shown_w, shown_h = fills()
            w, h = editor.preview.size
            assert abs(w / h - shown_w / shown_h) < 0.02, (w, h, shown_w, shown_h)  # no stretching
            assert abs(w - shown_w * scale) <= 2 and abs(h - shown_h * scale) <= 2, (w, h, shown_w, shown_h)
            assert editor.preview.image().shape == (h, w, 4)

        def rendering_at(scale: float) -> bool:
            w, h = editor.preview.display
            return editor.preview.size == (round(w * scale), round(h * scale))

        for _ in range(10):
            editor.frame()
        fills()
        click("resolution", "100%")
        _until(editor, lambda: rendering_at(1.0), "the full-resolution preview")
        check(1.0)
        click("resolution", "50%")
        _until(editor, lambda: rendering_at(0.5), "the half-resolution preview")
        check(0.5)
        dpg.set_viewport_width(1300)
        dpg.set_viewport_height(760)
        _until(editor, lambda: abs(dpg.get_item_rect_size("preview_panel")[1] - 740) < 40, "the resized window")
        for _ in range(5):
            editor.frame()
        _until(editor, lambda: rendering_at(0.5), "the new size")
        check(0.5)
    finally:
        _stop(editor)


def save(tmp_path: Path) -> None:
    """Ctrl+S on an unchanged file writes it back byte for byte; a value set with a slider
    (Dear PyGui's float32) saves as a one-line diff in its shortest form."""

    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor.document import EffectDocument

    path = _copy_preset(tmp_path, "smoke")
    original = path.read_bytes()
    editor = _start(EffectDocument.open(path))
    ui = _Input(editor)
    try:
        ui.x.move(*ui.at("tree", 20, 20))
        ui.key("s", ctrl=True)
        assert "saved" in editor.status and path.read_bytes() == original
        click("f:forces.drag", 0.30000001192092896)
        assert editor.save()
        before, after = original.decode().splitlines(), path.read_text().splitlines()
        changed = [(a, b) for a, b in zip(before, after, strict=True) if a != b]
        assert len(before) == len(after) and len(changed) == 1, changed
        assert '"drag": 0.3,' in changed[0][1]
    finally:
        _stop(editor)


def files(tmp_path: Path) -> None:
    """'saved ...' is not an error; the title shows the path; Reload reads the file again;
    opened and saved files are listed under File > Open recent."""
    import dearpygui.dearpygui as dpg

    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor.document import EffectDocument

    fire, smoke = _copy_preset(tmp_path, "fire"), _copy_preset(tmp_path, "smoke")
    editor = _start(EffectDocument.from_preset("fire"))
    try:
        assert editor.open_file(fire)
        assert dpg.get_viewport_title() == f"Sweet Water particles - {fire.resolve()}"
        click("f:shape.radius", 0.4)
        assert dpg.get_viewport_title().endswith(f"{fire.resolve()} *")
        assert editor.save()
        saved = _colour("status")
        assert editor.status.startswith("saved")
        bad = tmp_path / "bad.particle.json"
        bad.write_text("{")
        assert not editor.open_file(bad)
        error = _colour("status")
        assert "invalid JSON" in editor.status
        assert error[0] > 200 and error[1] < 150  # errors in red
        assert saved != error and not (saved[0] > 200 and saved[1] < 150), saved  # "saved ..." is not an error
        # Reload: the file changed on disk (another tool, a checkout)
        fire.write_text(fire.read_text().replace('"radius": 0.4', '"radius": 0.11'))
        click("menu_reload")
        assert editor.doc.effect.emitters[0].shape.radius == 0.11 and not editor.doc.dirty
        click("f:shape.radius", 0.5)
        click("menu_reload")  # unsaved edits: it asks first
        assert dpg.is_item_shown("discard_prompt")
        click("prompt_discard")
        assert editor.doc.effect.emitters[0].shape.radius == 0.11
        # recent files, most recent first
        assert editor.open_file(smoke)
        labels = [dpg.get_item_label(item) for item in dpg.get_item_children("menu_recent", 1)]
        assert labels[:2] == [str(smoke.resolve()), str(fire.resolve())], labels
        click("recent_1")
        assert editor.doc.path.resolve() == fire.resolve()
    finally:
        _stop(editor)


def recent_again(tmp_path: Path) -> None:
    import dearpygui.dearpygui as dpg

    editor = _start()
    try:
        labels = [dpg.get_item_label(item) for item in dpg.get_item_children("menu_recent", 1)]
        effects = tmp_path / "effects"
        assert labels[:2] == [
            str((effects / "fire.particle.json").resolve()),
            str((effects / "smoke.particle.json").resolve()),
        ]
    finally:
        _stop(editor)


def failed_open(tmp_path: Path) -> None:
    """``sweetwater-particles missing.particle.json``: the error is shown, and what is left
    is an untouched fire preset that is not marked unsaved (quitting asks nothing)."""
    import dearpygui.dearpygui as dpg

    from tools.particle_editor import app

    seen = {}

    def run(editor) -> None:
        editor.show()
        for _ in range(5):
            editor.frame()
        seen["title"] = dpg.get_viewport_title()
        seen["status"] = editor.status
        editor.guard(dpg.stop_dearpygui)  # File > Quit
        seen["asked"] = dpg.is_item_shown("discard_prompt")
        _stop(editor)

    app.ParticleEditor.run = run
    assert app.main([str(tmp_path / "missing.particle.json")]) == 0
    assert "missing.particle.json" in seen["status"]
    assert not seen["title"].endswith("*"), seen["title"]
    assert not seen["asked"], "quitting asked to save a document nobody edited"


def gizmo(tmp_path: Path) -> None:
    """The emission shape is drawn over the preview; dragging its radius handle with the
    mouse resizes it (one undo step) instead of turning the camera."""
    import dearpygui.dearpygui as dpg

    from tools.particle_editor import gizmo as gizmo_module
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.from_preset("smoke"))  # a sphere of radius 0.25
    ui = _Input(editor)
    try:
        _until(editor, lambda: len(dpg.get_item_children("gizmo_layer", 2)) > 3, "the gizmo")
        lines, handles = gizmo_module.outline(editor._emitter())
        projector = editor._projector()
        (hx, hy), _ = projector.screen(handles[0].point[None])[0][0], None
        x0, y0 = dpg.get_item_rect_min("preview_draw")
        vx, vy = dpg.get_viewport_pos()
        start = (vx + x0 + hx, vy + y0 + hy)
        along = projector.screen(np.array([[0.5, 0.0, 0.0]]))[0][0]  # where radius 0.5 lies on screen
        end = (vx + x0 + along[0], vy + y0 + along[1])
        yaw, steps = editor.preview.yaw, len(editor.doc.undo_stack)
        ui.drag(start, end)
        radius = editor.doc.effect.emitters[0].shape.radius
        assert abs(radius - 0.5) < 0.05, radius
        assert editor.preview.yaw == yaw, "the drag turned the camera"
        assert len(editor.doc.undo_stack) == steps + 1
        editor.undo()
        assert editor.doc.effect.emitters[0].shape.radius == 0.25
    finally:
        _stop(editor)


def textures(tmp_path: Path) -> None:
    """Re-exporting a sprite while the effect is open: the preview uses the new image."""
    from PIL import Image

    from tools.particle_editor.document import EffectDocument

    path = _copy_preset(tmp_path, "smoke")
    sheet = path.parent / "textures" / "smoke_sheet.png"
    editor = _start(EffectDocument.open(path))
    try:
        _until(editor, lambda: editor.preview.player is not None, "the preview")
        before = editor.preview.player.compiled.textures["textures/smoke_sheet.png"]
        red = np.zeros_like(before)
        red[..., 0], red[..., 3] = 255, 255
        time.sleep(0.05)
        Image.fromarray(red).save(sheet)
        _until(
            editor,
            lambda: np.array_equal(editor.preview.player.compiled.textures["textures/smoke_sheet.png"], red),
            "the reloaded sprite",
            timeout=30,
        )
        assert not editor.doc.dirty and editor.doc.undo_stack == []  # not an edit
    finally:
        _stop(editor)


def picker(tmp_path: Path) -> None:
    """With a colour picker open (a real click on a swatch), the preview is as bright as
    before and keeps playing."""
    import dearpygui.dearpygui as dpg
    from PIL import Image

    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.from_preset("fire"))
    ui = _Input(editor)
    try:
        for _ in range(20):
            editor.frame()

        def preview_pixels() -> np.ndarray:
            shot = tmp_path / "shot.png"
            dpg.output_frame_buffer(file=str(shot))
            ui.pump(3)
            image = np.asarray(Image.open(shot).convert("RGB")).astype(float)
            widget = "preview_draw" if dpg.does_item_exist("preview_draw") else "preview_image"
            x0, y0 = (int(v) for v in dpg.get_item_rect_min(widget))
            w, h = (int(v) for v in dpg.get_item_rect_size(widget))
            return image[y0 + h // 2 : y0 + h - 4, x0 + 4 : x0 + w - 4]  # the floor: steady, not the flames

        before = preview_pixels()
        ui.click(*ui.at("f:start.color.min", 190, 8))
        ui.pump(10)
        during = preview_pixels()
        assert abs(during.mean() - before.mean()) < 0.05 * before.mean() + 1, (before.mean(), during.mean())
        t = editor.preview.player.time
        _until(editor, lambda: editor.preview.player.time > t + 0.2, "the preview playing while the picker is open")
    finally:
        _stop(editor)


if __name__ == "__main__":
    name, tmp, *rest = sys.argv[1:]
    sessions = {
        "typing": typing,
        "late-edit": late_edit,
        "pacing": pacing,
        "input-under-load": input_under_load,
        "fill": fill,
        "save": save,
        "files": files,
        "recent-again": recent_again,
        "failed-open": failed_open,
        "gizmo": gizmo,
        "textures": textures,
        "picker": picker,
    }
    sessions[name](Path(tmp), *rest)
