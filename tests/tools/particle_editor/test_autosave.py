"""Crash recovery never mixes up files: two effects named alike in two folders, each
autosave offered for its own file only, restored into that file only."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tools.particle_editor import autosave as autosave_module
from tools.particle_editor.autosave import AutosaveStore, ago, changes, content_hash, summary
from tools.particle_editor.document import EffectDocument


@pytest.fixture(autouse=True)
def cache(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache" / "sweetwater" / "particle_editor"


@pytest.fixture
def twins(tmp_path: Path) -> tuple[Path, Path]:
    """``a/fire.particle.json`` and ``b/fire.particle.json``: the same effect, two folders."""
    paths = []
    for folder in ("a", "b"):
        path = tmp_path / folder / "fire.particle.json"
        path.parent.mkdir()
        EffectDocument.from_preset("fire").save(path)
        paths.append(path)
    return paths[0], paths[1]


def crash_after_edit(path: Path, field: str, value, store: AutosaveStore | None = None) -> Path:
    """Open, edit, autosave, then drop the document without saving (the editor died)."""
    doc = EffectDocument.open(path, store=store)
    doc.set("emitters[0]", field, value)
    written = doc.autosave()
    assert written is not None and written.exists()
    return written


def test_same_named_files_get_their_own_autosaves(twins, cache: Path) -> None:
    a, b = twins
    store = AutosaveStore()
    assert store.key_path(a) != store.key_path(b)
    assert store.key_path(a).name.startswith("fire.particle.json.")
    assert store.key_path(a).parent == cache
    # the same file however it is spelled: relative, through "..", through a symlink
    link = a.parent.parent / "link"
    link.symlink_to(a.parent)
    assert store.key_path(link / "fire.particle.json") == store.key_path(a)
    assert store.key_path(a.parent / ".." / "a" / "fire.particle.json") == store.key_path(a)
    cwd = os.getcwd()
    try:
        os.chdir(a.parent)
        assert store.key_path(Path("fire.particle.json")) == store.key_path(a)
    finally:
        os.chdir(cwd)


def test_edits_of_a_are_never_offered_for_b(twins) -> None:
    a, b = twins
    b_before = b.read_bytes()
    crash_after_edit(a, "emission.rate", 50.0)
    assert EffectDocument.open(b).recovery() is None
    recovery = EffectDocument.open(a).recovery()
    assert recovery is not None and recovery.source == a.resolve()
    assert recovery.document["emitters"][0]["emission"]["rate"] == [[0.0, 50.0]]
    assert recovery.changed == ["emitters[0].emission.rate: 90 -> 50"]
    assert not recovery.stale and not recovery.owner_running
    assert b.read_bytes() == b_before


def test_restore_writes_into_the_right_file_only(twins) -> None:
    a, b = twins
    b_before = b.read_bytes()
    crash_after_edit(a, "emission.rate", 50.0)
    crash_after_edit(b, "shape.radius", 0.5)  # both crashed with edits of their own
    doc_a = EffectDocument.open(a)
    recovery = doc_a.recovery()
    assert recovery is not None and recovery.changed == ["emitters[0].emission.rate: 90 -> 50"]
    doc_a.restore(recovery)
    assert doc_a.dirty and doc_a.path == a
    doc_a.save()
    assert EffectDocument.open(a).effect.emitters[0].emission.rate.keys == [(0.0, 50.0)]
    assert EffectDocument.open(a).recovery() is None  # a successful save removes the autosave
    assert b.read_bytes() == b_before  # b untouched, and its own edits still recoverable
    b_recovery = EffectDocument.open(b).recovery()
    assert b_recovery is not None and b_recovery.changed == ["emitters[0].shape.radius: 0.22 -> 0.5"]


def test_an_autosave_stored_for_another_path_is_never_offered(twins) -> None:
    a, b = twins
    store = AutosaveStore()
    written = crash_after_edit(a, "emission.rate", 50.0)
    store.key_path(b).write_bytes(written.read_bytes())  # a's autosave under b's key
    assert EffectDocument.open(b).recovery() is None
    # and the autosaves of the old editor (no path stored) are never offered
    legacy = store.directory / "fire.particle.json.autosave.json"
    record = json.loads(written.read_text())
    legacy.write_text(json.dumps(record["document"]))
    store.key_path(b).write_text(json.dumps(record["document"]))
    assert EffectDocument.open(b).recovery() is None


def test_the_autosave_records_path_time_and_source_hash(twins, monkeypatch) -> None:
    a, _ = twins
    writes = []
    real = autosave_module.atomic_write_bytes
    monkeypatch.setattr(autosave_module, "atomic_write_bytes", lambda p, d: writes.append(p) or real(p, d))
    before = time.time()
    written = crash_after_edit(a, "emission.rate", 50.0)
    assert writes == [written]  # atomically
    record = json.loads(written.read_text())
    assert record["source"] == str(a.resolve())
    assert record["source_hash"] == content_hash(a.read_bytes())
    assert before <= record["edited_at"] <= time.time()
    assert record["pid"] == os.getpid() and record["document"]["emitters"][0]["emission"]["rate"] == [[0.0, 50.0]]
    assert [p.name for p in written.parent.iterdir()] == [written.name]  # no temporary left


def test_autosave_only_when_unsaved_and_changed(twins) -> None:
    a, _ = twins
    doc = EffectDocument.open(a)
    assert doc.autosave() is None
    doc.set("emitters[0]", "emission.rate", 50.0)
    first = doc.autosave()
    stamp = first.stat().st_mtime_ns
    time.sleep(0.01)
    assert doc.autosave() == first and first.stat().st_mtime_ns == stamp  # nothing new: not rewritten
    doc.save()
    assert not first.exists()


def test_a_file_changed_since_the_edits_is_flagged(twins) -> None:
    a, _ = twins
    crash_after_edit(a, "emission.rate", 50.0, store=AutosaveStore(session="crashed"))
    time.sleep(0.02)
    other = EffectDocument.open(a)  # another editor saves a meanwhile (its save keeps that autosave)
    other.set("emitters[0]", "shape.radius", 0.4)
    other.save()
    recovery = EffectDocument.open(a).recovery()
    assert recovery is not None and recovery.stale
    assert "after these edits" in recovery.warnings()[0]
    # what Restore would change, against the file as it is now
    assert sorted(recovery.changed) == ["emitters[0].emission.rate: 90 -> 50", "emitters[0].shape.radius: 0.4 -> 0.22"]


def test_discarded_and_restored_autosaves_are_not_offered_again(twins) -> None:
    a, b = twins
    crash_after_edit(a, "emission.rate", 50.0)
    crash_after_edit(b, "emission.rate", 60.0)
    doc_a = EffectDocument.open(a)
    doc_a.discard(doc_a.recovery())
    assert EffectDocument.open(a).recovery() is None
    doc_b = EffectDocument.open(b)
    doc_b.restore(doc_b.recovery())
    # replaced by doc_b's own autosave at once (a second crash loses nothing); it starts
    # from the file as it is, so it is not flagged
    again = EffectDocument.open(b).recovery()
    assert again is not None and not again.stale and again.changed == ["emitters[0].emission.rate: 90 -> 60"]
    doc_b.save()
    assert EffectDocument.open(b).recovery() is None


def test_an_autosave_equal_to_the_file_is_dropped(twins) -> None:
    a, _ = twins
    doc = EffectDocument.open(a)
    doc.set("emitters[0]", "emission.rate", 50.0)
    doc.undo()  # back to the file, still marked unsaved
    written = doc.autosave()
    assert EffectDocument.open(a).recovery() is None and not written.exists()


def test_untitled_documents_are_offered_on_the_next_start(cache: Path) -> None:
    first = AutosaveStore(session="first")
    doc = EffectDocument.from_preset("fire", store=first)
    doc.set("emitters[0]", "emission.rate", 50.0)
    written = doc.autosave()
    assert written.name.startswith("untitled.first-")
    untouched = EffectDocument.from_preset("smoke", store=first)
    untouched.autosave()  # a new document nobody edited
    assert first.untitled() == []  # this session's own: not leftovers

    second = AutosaveStore(session="second")
    found = second.untitled(base_of=lambda name: EffectDocument.from_preset(name).doc)
    assert [r.label for r in found] == ["new_fire"]
    recovery = found[0]
    assert recovery.source is None and recovery.preset == "fire"
    assert recovery.title() == 'Unsaved effect "new_fire" (never saved)'
    assert recovery.changed == ["emitters[0].emission.rate: 90 -> 50"]
    assert not untouched.autosave_path().exists()  # dropped: nothing to recover

    restored = EffectDocument.from_recovery(recovery, store=second)
    assert restored.path is None and restored.dirty and not restored.pristine
    assert restored.effect.emitters[0].emission.rate.keys == [(0.0, 50.0)]
    assert not written.exists() and restored.autosave_path().exists()
    assert restored.autosave_path().name.startswith("untitled.second-")
    assert AutosaveStore(session="third").untitled()[0].label == "new_fire"
    restored.save(cache.parent / "saved.particle.json")  # save as: the untitled autosave goes
    assert AutosaveStore(session="third").untitled() == []


def test_a_running_editors_untitled_document_is_not_taken_over(cache: Path) -> None:
    running = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        doc = EffectDocument.from_preset("fire", store=AutosaveStore(session="busy"))
        doc.set("emitters[0]", "emission.rate", 50.0)
        written = doc.autosave()
        record = json.loads(written.read_text())
        record["pid"] = running.pid  # as if that process wrote it
        written.write_text(json.dumps(record))
        assert AutosaveStore(session="other").untitled() == []
    finally:
        running.kill()
        running.wait()
    assert [r.label for r in AutosaveStore(session="other").untitled()] == ["new_fire"]


def test_changes_read_as_an_artist_would() -> None:
    old = EffectDocument.from_preset("explosion").doc
    doc = EffectDocument.from_preset("explosion")
    doc.set("emitters[0]", "emission.rate", 20.0)
    doc.set("emitters[1]", "render.blend", "alpha")
    assert changes(old, doc.doc) == [
        "emitters[0].emission.rate: 0 -> 20",
        'emitters[1].render.blend: "additive" -> "alpha"',
    ]
    doc.remove_emitter("emitters[2]")  # smoke: the others are matched by name
    assert changes(old, doc.doc)[2:] == ['emitters: removed "smoke"']
    doc.add_emitter()
    doc.add_emitter()
    assert changes(old, doc.doc)[2:] == [
        'emitters[3]: added "emitter"',
        'emitters[4]: added "emitter_2"',
        'emitters: removed "smoke"',
    ]
    moved = EffectDocument.from_preset("explosion")
    moved.move_emitter("emitters[0]", 1)
    assert changes(old, moved.doc) == [
        "emitters: order flash, fireball, smoke, debris -> fireball, flash, smoke, debris"
    ]
    assert changes({"x": 0.30000001192092896}, {"x": 0.5}) == ["x: 0.3 -> 0.5"]
    assert changes({"x": [[0.0, 1.0]]}, {"x": [[0.0, 1.0], [1.0, 2.0]]}) == ["x: 1 -> [[0, 1], [1, 2]]"]
    assert summary([str(i) for i in range(20)], limit=5)[-1] == "... and 16 more changes"
    assert ago(2) == "just now" and ago(40) == "40 s ago" and ago(185) == "3 min ago" and ago(7300) == "2 h ago"


def test_broken_autosaves_are_ignored(twins) -> None:
    a, _ = twins
    store = AutosaveStore()
    store.directory.mkdir(parents=True)
    target = store.key_path(a)
    good = json.loads(store.write(EffectDocument.open(a).doc, a).read_text())
    for text in (
        "{",
        "[" * 5000 + "]" * 5000,
        "\xff not json",
        json.dumps(dict(good, document={"version": 1, "emitters": [{"shape": {"type": "blob"}}]})),
        json.dumps(dict(good, version=99)),
    ):
        target.write_text(text, encoding="utf-8", errors="surrogateescape")
        assert EffectDocument.open(a).recovery() is None
        untitled = store.key_path(None, "dead-1")
        untitled.write_text(text, encoding="utf-8", errors="surrogateescape")
        assert AutosaveStore(session="next").untitled() == []
