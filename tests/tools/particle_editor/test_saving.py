"""Saving writes what the artist set (issue 17 item 5): every shipped effect opens and
saves back byte for byte, one edit is a one-line diff, no default is filled in, numbers
keep their shortest form and the key order never changes."""

from __future__ import annotations

import difflib
import json
import shutil
from pathlib import Path

import pytest

from game.assets.jsontext import parse_json
from game.particles.effect import effect_from_dict, load_effect
from tools.particle_editor.document import PRESETS_DIR, EffectDocument

SOURCES = sorted(PRESETS_DIR.glob("*.particle.json"))


@pytest.fixture(autouse=True)
def cache(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _copy(src: Path, tmp_path: Path) -> Path:
    out = tmp_path / src.name
    shutil.copy(src, out)
    return out


def _changed_lines(before: str, after: str) -> list[str]:
    return [
        line
        for line in difflib.unified_diff(before.splitlines(), after.splitlines(), lineterm="", n=0)
        if line[:1] in "+-" and not line.startswith(("---", "+++"))
    ]


def _a_number_in(data: dict) -> tuple[str, float]:
    """A float field the first emitter's source spells out (every effect has one)."""
    emitter = data["emitters"][0]
    for section, key in (("shape", "radius"), ("emission", "duration"), ("forces", "drag"), ("start", "spread")):
        value = emitter.get(section, {}).get(key)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return f"{section}.{key}", float(value)
    raise AssertionError("no plain number to edit")


def test_there_are_sources_to_round_trip() -> None:
    assert len(SOURCES) >= 7


@pytest.mark.parametrize("src", SOURCES, ids=lambda p: p.name)
def test_open_and_save_unchanged_is_byte_identical(src: Path, tmp_path: Path) -> None:
    path = _copy(src, tmp_path)
    doc = EffectDocument.open(path)
    assert doc.text() == src.read_text(encoding="utf-8")
    doc.save()
    assert path.read_bytes() == src.read_bytes()
    doc.save()  # and again: stable
    assert path.read_bytes() == src.read_bytes()


@pytest.mark.parametrize("src", SOURCES, ids=lambda p: p.name)
def test_one_edit_is_a_one_line_diff(src: Path, tmp_path: Path) -> None:
    path = _copy(src, tmp_path)
    doc = EffectDocument.open(path)
    field, value = _a_number_in(json.loads(src.read_text()))
    doc.set("emitters[0]", field, value + 0.25)
    doc.save()
    changed = _changed_lines(src.read_text(), path.read_text())
    assert len(changed) == 2 and changed[0][0] == "-" and changed[1][0] == "+", changed
    assert repr(value + 0.25) in changed[1] or str(value + 0.25) in changed[1]
    assert load_effect(path) == doc.effect


@pytest.mark.parametrize("src", SOURCES, ids=lambda p: p.name)
def test_a_field_set_for_the_first_time_is_added_beside_its_neighbours(src: Path, tmp_path: Path) -> None:
    """A field the source leaves out goes into its section (in the schema's order), and
    the defaults around it stay out."""
    path = _copy(src, tmp_path)
    doc = EffectDocument.open(path)
    doc.set("emitters[0]", "start.angular_velocity", {"min": -7.5, "max": 7.5})
    doc.save()
    text = path.read_text()
    changed = _changed_lines(src.read_text(), text)
    assert len([c for c in changed if c[0] == "+"]) <= 2 and len([c for c in changed if c[0] == "-"]) <= 1, changed
    assert '"angular_velocity": {"min": -7.5, "max": 7.5}' in text
    assert load_effect(path) == doc.effect
    assert len(text) < len(src.read_text()) + 80  # nothing else was written


def test_no_defaults_are_filled_in(tmp_path: Path) -> None:
    src = PRESETS_DIR / "fire.particle.json"
    doc = EffectDocument.open(_copy(src, tmp_path))
    doc.set("emitters[0]", "shape.radius", 0.3)
    doc.save()
    text = (tmp_path / src.name).read_text()
    for default in ('"collision"', '"attractors"', '"vortex"', '"bursts"', '"start_delay"', '"sort"'):
        assert default not in text
    assert abs(len(text) - len(src.read_text())) < 4  # 1.9 KB stays 1.9 KB (it was 6.5 KB)


def test_floats_are_written_in_their_shortest_form(tmp_path: Path) -> None:
    from tools.particle_editor.app import f32

    doc = EffectDocument.open(_copy(PRESETS_DIR / "smoke.particle.json", tmp_path))
    doc.set("emitters[0]", "forces.drag", f32(0.30000001192092896))  # as Dear PyGui hands a float over
    text = doc.text()
    assert '"drag": 0.3,' in text and "0.3000000" not in text
    assert f32(0.1) == 0.1 and f32(1 / 3) == 1 / 3  # doubles that did not come from float32 stay as they are


def test_undo_to_the_file_gives_the_file_back(tmp_path: Path) -> None:
    src = PRESETS_DIR / "explosion.particle.json"
    doc = EffectDocument.open(_copy(src, tmp_path))
    doc.set("emitters[1]", "shape.radius", 0.9)
    doc.add_emitter()
    doc.remove_emitter("emitters[0]")
    while doc.undo():
        pass
    assert doc.text() == src.read_text()


def test_tree_edits_keep_the_other_emitters_text(tmp_path: Path) -> None:
    src = PRESETS_DIR / "explosion.particle.json"
    before = src.read_text()
    for edit in (
        lambda d: d.move_emitter("emitters[3]", -1),
        lambda d: d.duplicate_emitter("emitters[1]"),
        lambda d: d.remove_emitter("emitters[2]"),
    ):
        doc = EffectDocument.open(_copy(src, tmp_path))
        edit(doc)
        text = doc.text()
        assert effect_from_dict(parse_json(text)) == doc.effect
        removed = [c for c in _changed_lines(before, text) if c[0] == "-"]
        added = [c[1:] for c in _changed_lines(before, text) if c[0] == "+"]
        # lines only move (a moved or duplicated emitter keeps its layout): nothing is rewritten
        assert all(line[1:] in added or line[1:] in before for line in removed)
        assert all(line in before or "_copy" in line or line.strip() in ("},", "{") for line in added), added


def test_a_document_without_a_source_is_written_without_defaults() -> None:
    from tools.particle_editor.document import fresh_text

    doc = EffectDocument.from_preset("fire")
    doc.source = None
    text = fresh_text(doc.doc)
    assert effect_from_dict(parse_json(text)) == doc.effect
    assert '"collision"' not in text and '"bursts"' not in text and '"name": "flames"' in text
    assert len(text) < 2 * len((PRESETS_DIR / "fire.particle.json").read_text())


def test_a_new_effect_from_a_preset_saves_in_the_presets_layout(tmp_path: Path) -> None:
    doc = EffectDocument.from_preset("steam")
    doc.set("emitters[0]", "emission.rate", 55.0)
    out = doc.save(tmp_path / "vent.particle.json")
    changed = _changed_lines((PRESETS_DIR / "steam.particle.json").read_text(), out.read_text())
    assert len(changed) == 4, changed  # the name and the rate
    assert '"name": "new_steam"' in changed[1] and '"rate": 55' in changed[3]
