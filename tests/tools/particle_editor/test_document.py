"""The editor's document: validated edits, tree operations, undo/redo, save, autosave, recovery."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from game.particles.effect import load_effect
from tools.particle_editor.document import EditError, EffectDocument


@pytest.fixture(autouse=True)
def cache(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_edit_undo_redo_save_reopen(tmp_path: Path) -> None:
    doc = EffectDocument.from_preset("fire")
    assert doc.dirty and doc.path is None
    doc.set("emitters[0]", "shape.radius", 0.4)
    doc.set("emitters[0]", "over_lifetime.size", [[0.0, 0.2], [1.0, 1.5]])
    assert doc.effect.emitters[0].shape.radius == 0.4
    assert doc.undo() == "set over_lifetime.size" and doc.effect.emitters[0].over_lifetime.size.keys[-1][1] != 1.5
    assert doc.redo() == "set over_lifetime.size"
    with pytest.raises(EditError, match="no file name yet"):
        doc.save()
    out = doc.save(tmp_path / "campfire.particle.json")
    assert not doc.dirty
    again = EffectDocument.open(out)
    assert again.effect == doc.effect == load_effect(out)
    assert again.effect.emitters[0].shape.radius == 0.4


def test_bad_values_are_refused_and_leave_the_document_alone() -> None:
    doc = EffectDocument.from_preset("smoke")
    before = doc.text()
    with pytest.raises(EditError, match=r"emitters\[0\]\.shape\.radius: must be >= 0"):
        doc.set("emitters[0]", "shape.radius", -1.0)
    assert doc.text() == before and doc.undo_stack == []


def test_tree_operations() -> None:
    doc = EffectDocument.from_preset("explosion")
    names = lambda: [n for _, _, n in doc.emitter_paths()]  # noqa: E731
    assert names() == ["flash", "fireball", "smoke", "debris", "debris_puff"]
    path = doc.add_emitter()
    assert path == "emitters[4]" and names()[-1] == "emitter"
    child = doc.add_emitter("emitters[1]", trigger="birth")
    assert child == "emitters[1].children[0].emitter"
    assert doc.effect.emitters[1].children[0].trigger == "birth"
    twin = doc.duplicate_emitter("emitters[3]")
    assert twin == "emitters[4]" and names()[6:8] == ["debris_copy", "debris_puff_copy"]
    assert doc.move_emitter("emitters[4]", -4) == "emitters[0]" and names()[0] == "debris_copy"
    doc.rename_emitter("emitters[0]", "rubble")
    with pytest.raises(EditError, match="duplicate emitter name 'flash'"):
        doc.rename_emitter("emitters[0]", "flash")
    doc.remove_emitter("emitters[0]")
    assert "rubble" not in names()
    while doc.undo():
        pass
    assert names() == ["flash", "fireball", "smoke", "debris", "debris_puff"]


def test_autosave_and_recovery(tmp_path: Path, cache: Path) -> None:
    src = tmp_path / "steam.particle.json"
    doc = EffectDocument.from_preset("steam")
    doc.save(src)
    assert doc.autosave() is None  # nothing unsaved
    doc.set("emitters[0]", "emission.rate", 99.0)
    saved = doc.autosave()
    assert saved is not None and saved.parent.is_relative_to(cache) and saved.exists()
    reopened = EffectDocument.open(src)  # after a crash
    recovery = reopened.recovery()
    assert recovery is not None and recovery.document["emitters"][0]["emission"]["rate"] == [[0.0, 99.0]]
    reopened.restore(recovery)
    assert reopened.dirty and reopened.effect.emitters[0].emission.rate.keys == [(0.0, 99.0)]
    reopened.save()
    assert not saved.exists() and EffectDocument.open(src).recovery() is None


def test_open_bad_file_reports_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.particle.json"
    bad.write_text(json.dumps({"version": 1, "emitters": [{"shape": {"type": "blob"}}]}))
    from game.particles.errors import EffectError

    with pytest.raises(EffectError, match=r"emitters\[0\]\.shape\.type: must be one of"):
        EffectDocument.open(bad)
    with pytest.raises(EditError, match="unknown preset"):
        EffectDocument.from_preset("rainbow")


def test_compiled_preview_has_textures() -> None:
    doc = EffectDocument.from_preset("fire")
    compiled = doc.compiled()
    assert set(compiled.textures) == {"textures/flame_sheet.png", "textures/glow.png"}


def test_one_drag_is_one_undo_step() -> None:
    doc = EffectDocument.from_preset("sparks")
    for value in (0.1, 0.2, 0.3):
        doc.set("emitters[0]", "shape.radius", value, merge="radius-drag")
    doc.set("emitters[0]", "shape.radius", 0.9)
    assert len(doc.undo_stack) == 2
    doc.undo()
    assert doc.effect.emitters[0].shape.radius == 0.3
    doc.undo()
    assert doc.effect.emitters[0].shape.radius == 0.05
