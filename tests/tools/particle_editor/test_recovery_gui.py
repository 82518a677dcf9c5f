"""Crash recovery in the real editor under Xvfb: an editor edits ``a/fire.particle.json``
and is killed (SIGKILL, no clean exit); a new editor opening ``b/fire.particle.json``
offers nothing, opening ``a`` offers a's edits with a's path, and Restore writes them
into a only. And a never-saved effect is offered, by its name, on the next start.

Each editor runs in a child process of its own, as in test_editor_gui.py.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.gui

MODULE = "tests.tools.particle_editor.test_recovery_gui"


def _editor(display: str, cache: Path, *args: str) -> subprocess.CompletedProcess:
    env = dict(
        os.environ, DISPLAY=display, XDG_CACHE_HOME=str(cache), SWEETWATER_CONFIG_DIR=str(cache.parent / "config")
    )
    root = Path(__file__).resolve().parents[3]
    return subprocess.run(
        [sys.executable, "-m", MODULE, *args], cwd=root, env=env, capture_output=True, text=True, timeout=120
    )


def _crashed(result: subprocess.CompletedProcess) -> None:
    assert result.returncode == -signal.SIGKILL, result.stdout[-3000:] + result.stderr[-3000:]


def _dead_pid() -> int:
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


def _ok(result: subprocess.CompletedProcess) -> None:
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]


def test_recovery_never_offers_one_files_edits_for_another(display, tmp_path: Path) -> None:
    from tools.particle_editor.document import EffectDocument

    a, b = tmp_path / "a" / "fire.particle.json", tmp_path / "b" / "fire.particle.json"
    for path in (a, b):
        path.parent.mkdir()
        EffectDocument.from_preset("fire").save(path)
    a_before, b_before = a.read_bytes(), b.read_bytes()
    cache = tmp_path / "cache"
    _crashed(_editor(display, cache, "edit-and-crash", str(a)))
    assert a.read_bytes() == a_before  # the edit was never saved
    _ok(_editor(display, cache, "recover", str(a), str(b)))
    assert b.read_bytes() == b_before
    assert EffectDocument.open(a).effect.emitters[0].shape.radius == 0.5


def test_an_unsaved_new_effect_is_offered_on_the_next_start(display, tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    _crashed(_editor(display, cache, "new-and-crash"))
    _ok(_editor(display, cache, "recover-new"))


def test_a_files_autosave_and_an_unsaved_effect_are_offered_in_turn(display, tmp_path: Path) -> None:
    from tools.particle_editor.autosave import AutosaveStore
    from tools.particle_editor.document import EffectDocument

    a = tmp_path / "a" / "fire.particle.json"
    a.parent.mkdir()
    EffectDocument.from_preset("fire").save(a)
    cache = tmp_path / "cache"
    os.environ["XDG_CACHE_HOME"] = str(cache)  # the autosaves a dead editor left
    try:
        dead = AutosaveStore(session="dead")
        doc = EffectDocument.open(a, store=dead)
        doc.set("emitters[0]", "shape.radius", 0.5)
        doc.autosave()
        new = EffectDocument.from_preset("sparks", store=dead)
        new.set("emitters[0]", "shape.radius", 0.7)
        for written in (doc.autosave(), new.autosave()):  # as if a process that is gone wrote them
            record = json.loads(written.read_text())
            record["pid"] = _dead_pid()
            written.write_text(json.dumps(record))
        time.sleep(0.05)
        other = EffectDocument.open(a, store=AutosaveStore(session="other"))  # a saved since
        other.set("emitters[0]", "emission.rate", 10.0)
        other.save()
    finally:
        del os.environ["XDG_CACHE_HOME"]
    _ok(_editor(display, cache, "in-turn", str(a)))


# ----------------------------------------------------------------------------- the sessions


def _start(document):
    """A built, shown editor with a few frames drawn."""
    from tools.particle_editor.app import ParticleEditor

    editor = ParticleEditor(document, preview_size=(320, 240))
    editor.build()
    editor.show()
    for _ in range(3):
        editor.frame()
    return editor


def _edit_until_autosaved(editor, field: str, value) -> None:
    """Edit as the inspector would, and let the frame loop autosave (its timer shortened)."""
    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor import app

    app.AUTOSAVE_SECONDS = 0.2
    click(f"f:{field}", value)
    target = editor.doc.autosave_path()
    deadline = time.monotonic() + 30
    while not (target.exists() and editor.doc._autosaved_revision == editor.doc.revision):  # with the edit
        assert time.monotonic() < deadline, "the editor never autosaved"
        editor.frame()


def _kill_self() -> None:
    sys.stdout.flush()
    os.kill(os.getpid(), signal.SIGKILL)


def edit_and_crash(a: Path) -> None:
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.open(a))
    _edit_until_autosaved(editor, "shape.radius", 0.5)
    _kill_self()


def recover(a: Path, b: Path) -> None:
    import dearpygui.dearpygui as dpg

    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.open(b))
    try:
        assert not dpg.is_item_shown("recover_prompt"), "an autosave (a's) was offered for b"
        # File > Open a, through the file dialog's answer
        click("menu_open")
        click("file_dialog", {"file_path_name": str(a)})
        dpg.hide_item("file_dialog")
        assert editor.doc.path == a
        assert dpg.is_item_shown("recover_prompt"), "a's own autosave was not offered"
        for _ in range(3):
            editor.frame()
        assert dpg.get_value("recover_source") == str(a.resolve())
        age = dpg.get_value("recover_age")
        assert re.match(r"Last edited (just now|\d+ s ago) \(\d{4}-\d\d-\d\d \d\d:\d\d\)$", age), age
        assert "emitters[0].shape.radius: 0.22 -> 0.5" in dpg.get_value("recover_changes")
        assert not dpg.is_item_shown("recover_warning")
        if os.environ.get("SWEETWATER_RECOVERY_SHOT"):
            dpg.output_frame_buffer(file=os.environ["SWEETWATER_RECOVERY_SHOT"])
            for _ in range(3):
                editor.frame()
        click("recover_restore")
        assert not dpg.is_item_shown("recover_prompt")
        assert editor.doc.path == a and editor.doc.dirty and editor.doc.effect.emitters[0].shape.radius == 0.5
        assert editor.save()
        assert not editor.doc.dirty and list(editor.doc.store.directory.iterdir()) == []
    finally:
        dpg.destroy_context()


def new_and_crash() -> None:
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.from_preset("sparks"))
    _edit_until_autosaved(editor, "shape.radius", 0.5)
    _kill_self()


def recover_new() -> None:
    import dearpygui.dearpygui as dpg

    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.from_preset("fire"))  # a fresh start
    try:
        assert dpg.is_item_shown("recover_prompt"), "the unsaved effect was not offered"
        assert dpg.get_value("recover_source") == 'Unsaved effect "new_sparks" (never saved)'
        assert "Changes from the preset sparks:" in dpg.get_value("recover_changes")
        assert "emitters[0].shape.radius: 0.05 -> 0.5" in dpg.get_value("recover_changes")
        click("recover_restore")
        assert not dpg.is_item_shown("recover_prompt") and not dpg.is_item_shown("discard_prompt")
        assert editor.doc.path is None and editor.doc.effect.name == "new_sparks"
        assert editor.doc.effect.emitters[0].shape.radius == 0.5
        saved = editor.doc.store.directory.parent / "sparks.particle.json"
        assert editor.save(saved) and list(editor.doc.store.directory.iterdir()) == []
    finally:
        dpg.destroy_context()


def in_turn(a: Path) -> None:
    import dearpygui.dearpygui as dpg

    from tests.tools.particle_editor.test_editor_gui import click
    from tools.particle_editor.document import EffectDocument

    editor = _start(EffectDocument.open(a))
    try:
        assert dpg.is_item_shown("recover_prompt") and dpg.get_value("recover_source") == str(a.resolve())
        assert dpg.is_item_shown("recover_warning") and "after these edits" in dpg.get_value("recover_warning")
        assert "emitters[0].emission.rate: 10 -> 90" in dpg.get_value("recover_changes")  # what Restore changes
        click("recover_restore")
        assert editor.doc.path == a and editor.doc.effect.emitters[0].shape.radius == 0.5
        # then the unsaved effect: taking it replaces the restored, unsaved a, so it asks first
        assert dpg.is_item_shown("recover_prompt")
        assert dpg.get_value("recover_source") == 'Unsaved effect "new_sparks" (never saved)'
        click("recover_restore")
        assert dpg.is_item_shown("discard_prompt") and not dpg.is_item_shown("recover_prompt")
        click("prompt_save")  # save a with its restored edits, then take the unsaved effect
        assert EffectDocument.open(a).effect.emitters[0].shape.radius == 0.5
        assert editor.doc.path is None and editor.doc.effect.name == "new_sparks"
        assert editor.doc.effect.emitters[0].shape.radius == 0.7 and editor.doc.dirty
        assert not dpg.is_item_shown("recover_prompt") and not dpg.is_item_shown("discard_prompt")
        # what is left in the cache: the recovered effect's autosave, now this editor's own
        assert [p.name for p in editor.doc.store.directory.iterdir()] == [editor.doc.autosave_path().name]
    finally:
        dpg.destroy_context()


if __name__ == "__main__":
    command, *paths = sys.argv[1:]
    sessions = {
        "edit-and-crash": edit_and_crash,
        "recover": recover,
        "new-and-crash": new_and_crash,
        "recover-new": recover_new,
        "in-turn": in_turn,
    }
    sessions[command](*(Path(p) for p in paths))
