"""Progress saves: round trip, fresh starts, and corrupt saves kept as backups."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import pytest

from game.gameplay.inventory import Inventory
from game.gameplay.progress import (
    FORMAT_VERSION,
    Progress,
    ProgressError,
    clear_progress,
    load_progress,
    progress_path,
    read_progress,
    save_progress,
)


@pytest.fixture
def path(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("SWEETWATER_DATA_DIR", str(tmp_path / "data"))
    return tmp_path / "data" / "progress.json"


def sample() -> Progress:
    inv = Inventory.starting()
    inv.add_weapon("rifle")
    inv.keys.add("red")
    inv.health_packs = 2
    inv.weapon.loaded -= 5
    return Progress(
        level="hangar", checkpoint=(12.5, 3.0), inventory=inv.to_dict(), lives=2, levels_completed=["cellblock"]
    )


def test_round_trip(path):
    p = sample()
    assert save_progress(p) == path == progress_path()
    result = read_progress()
    assert result.found and result.problem is None and result.progress == p
    inv = result.progress.make_inventory()
    assert inv.current == "rifle" and inv.weapon.loaded == 25 and inv.keys == {"red"} and inv.health_packs == 2
    assert [f.name for f in path.parent.iterdir()] == ["progress.json"]


def test_no_save_is_a_fresh_start(path):
    result = read_progress()
    assert not result.found and result.problem is None and result.progress == Progress()
    assert result.progress.make_inventory().order == ["pistol"]


@pytest.mark.parametrize(
    "content, problem",
    [
        (b"{not json", "not valid JSON"),
        (b"\xff\xfe", "not valid JSON"),
        (b"[1, 2]", "expected a JSON object"),
        (json.dumps({"version": 99, "level": "x", "lives": 1}).encode(), "format version 99"),
        (json.dumps({"version": FORMAT_VERSION, "level": "", "lives": 1}).encode(), "level"),
        (json.dumps({"version": FORMAT_VERSION, "level": "hangar", "lives": -1}).encode(), "lives"),
        (json.dumps({"version": FORMAT_VERSION, "level": "hangar", "lives": True}).encode(), "lives"),
        (
            json.dumps({"version": FORMAT_VERSION, "level": "hangar", "lives": 1, "checkpoint": [1, "a"]}).encode(),
            "checkpoint",
        ),
        (
            json.dumps(
                {
                    "version": FORMAT_VERSION,
                    "level": "hangar",
                    "lives": 1,
                    "inventory": {"weapons": {"bfg": [1, 1]}, "order": ["bfg"]},
                }
            ).encode(),
            "unknown or missing weapon",
        ),
        (
            json.dumps(
                {
                    "version": FORMAT_VERSION,
                    "level": "hangar",
                    "lives": 1,
                    "inventory": {"weapons": {"pistol": [1]}, "order": ["pistol"]},
                }
            ).encode(),
            "ammo",
        ),
        (json.dumps({"version": FORMAT_VERSION, "level": "hangar", "lives": 1, "cheat": 1}).encode(), "unknown fields"),
    ],
)
def test_corrupt_save_starts_fresh_and_is_kept(path, caplog, content, problem):
    path.parent.mkdir(parents=True)
    path.write_bytes(content)
    with caplog.at_level(logging.WARNING, logger="game.gameplay.progress"):
        progress = load_progress()
    assert progress == Progress()
    assert problem in caplog.text and "starting fresh" in caplog.text and "bak-1" in caplog.text
    assert not path.exists()
    assert (path.parent / "progress.json.bak-1").read_bytes() == content


def test_nan_checkpoint_cannot_be_saved(path):
    p = sample()
    p.checkpoint = (float("nan"), 0.0)
    with pytest.raises(ProgressError, match="checkpoint"):
        save_progress(p)
    assert not path.exists()


def test_new_save_replaces_old_and_clear_forgets(path):
    save_progress(sample())
    fresh = Progress(level="cellblock")
    save_progress(fresh)
    assert read_progress().progress == fresh
    clear_progress()
    assert not path.exists()
    clear_progress()  # nothing to clear is fine


HOSTILE_SAVES = {
    "deep nesting": b"[" * 100000 + b"]" * 100000,
    "huge integer": b'{"version": ' + b"9" * 5000 + b"}",
    "huge lives": b'{"version": 1, "level": "hangar", "lives": ' + b"7" * 5000 + b"}",
    "infinity": b'{"version": 1, "level": "hangar", "checkpoint": [Infinity, NaN]}',
    "oversized": b'{"pad": "' + b"x" * (2 << 20) + b'"}',
}


@pytest.mark.parametrize("name", sorted(HOSTILE_SAVES))
def test_hostile_saves_start_fresh_and_keep_the_file(path, caplog, name):
    path.parent.mkdir(parents=True)
    path.write_bytes(HOSTILE_SAVES[name])
    with caplog.at_level(logging.WARNING, logger="game.gameplay.progress"):
        progress = load_progress()  # never raises
    assert progress == Progress()
    assert "starting fresh" in caplog.text and "bak-1" in caplog.text
    assert not path.exists()
    assert (path.parent / "progress.json.bak-1").read_bytes() == HOSTILE_SAVES[name]
