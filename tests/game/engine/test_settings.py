"""Settings: defaults, round trips, and every kind of bad file falling back with a backup."""

from __future__ import annotations

import logging
import tomllib
from pathlib import Path

import pytest

from game.engine.events import Action
from game.engine.settings import (
    AudioSettings,
    Settings,
    load_settings,
    parse_settings,
    read_settings,
    save_settings,
    settings_path,
    validate,
)
from game.engine.userfiles import user_dir


@pytest.fixture
def path(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("SWEETWATER_CONFIG_DIR", str(tmp_path / "cfg"))
    return tmp_path / "cfg" / "settings.toml"


def backups(path: Path) -> list[Path]:
    return sorted(path.parent.glob("settings.toml.bak-*"))


def test_missing_file_gives_defaults_and_writes_nothing(path):
    result = read_settings()
    assert result.settings == Settings() and result.problems == [] and result.backup is None
    assert not path.exists()


def test_round_trip(path):
    s = Settings()
    s.video.resolution = (1920, 1080)
    s.video.fullscreen = True
    s.audio = AudioSettings(master=0.5, music=0.0, effects=1.0)
    s.controls.keys["jump"] = ["K"]
    s.controls.gamepad["fire"] = ["PAD_B"]
    s.controls.gamepad["menu_back"] = ["PAD_X"]
    s.gameplay.difficulty = "hard"
    s.gameplay.show_fps = True
    assert save_settings(s) == path == settings_path()
    result = read_settings()
    assert result.problems == [] and result.settings == s
    assert [p.name for p in path.parent.iterdir()] == ["settings.toml"]  # no temp file left


def test_saved_file_is_commented_toml(path):
    save_settings(Settings())
    text = path.read_text()
    assert text.startswith("#") and 'resolution = "1280x720"' in text
    assert tomllib.loads(text)["controls"]["keys"]["jump"] == ["SPACE", "W", "UP"]


def test_unparsable_file_gives_defaults_keeps_backup_and_repairs(path, caplog):
    path.parent.mkdir(parents=True)
    bad = b"[video\nresolution = = 12\n\xff"
    path.write_bytes(bad)
    with caplog.at_level(logging.WARNING, logger="game.engine.settings"):
        s = load_settings()
    assert s == Settings()
    assert "not valid TOML" in caplog.text and "bak-1" in caplog.text
    assert [b.read_bytes() for b in backups(path)] == [bad]
    assert read_settings().problems == []  # the repaired file loads cleanly
    assert len(backups(path)) == 1


def test_wrong_types_fall_back_per_field(path):
    path.parent.mkdir(parents=True)
    path.write_text(
        '[video]\nresolution = 1280\nfullscreen = "yes"\nvsync = false\n'
        "[audio]\nmaster = true\nmusic = 0.25\n"
        "[gameplay]\ndifficulty = 3\nshow_fps = true\n"
    )
    result = read_settings()
    s = result.settings
    assert s.video.resolution == (1280, 720) and s.video.fullscreen is False and s.video.vsync is False
    assert s.audio.master == 0.8 and s.audio.music == 0.25
    assert s.gameplay.difficulty == "normal" and s.gameplay.show_fps is True
    joined = "\n".join(result.problems)
    for field in ("video.resolution", "video.fullscreen", "audio.master", "gameplay.difficulty"):
        assert field in joined
    assert len(result.problems) == 4
    assert result.backup == backups(path)[0]
    assert "resolution = 1280\n" in result.backup.read_text()


def test_out_of_range_values_use_defaults(path):
    path.parent.mkdir(parents=True)
    path.write_text('[video]\nresolution = "100x100"\n[audio]\nmaster = 1.5\neffects = -0.1\nmusic = nan\n')
    result = read_settings()
    assert result.settings.video.resolution == (1280, 720)
    assert (result.settings.audio.master, result.settings.audio.effects, result.settings.audio.music) == (0.8, 1.0, 0.6)
    assert len(result.problems) == 4 and any("outside 0..1" in p for p in result.problems)


def test_each_bad_load_keeps_another_backup(path):
    path.parent.mkdir(parents=True)
    for n in range(2):
        path.write_text(f"[audio]\nmaster = {n + 5}\n")
        read_settings()
    assert [b.read_text() for b in backups(path)] == ["[audio]\nmaster = 5\n", "[audio]\nmaster = 6\n"]


def test_unknown_sections_keys_and_actions(path):
    path.parent.mkdir(parents=True)
    path.write_text('colour = "red"\n[video]\nfulscreen = true\n[controls.keys]\nteleport = ["T"]\n')
    result = read_settings()
    assert result.settings == Settings()
    assert len(result.problems) == 3
    assert any("fulscreen" in p for p in result.problems) and any("teleport" in p for p in result.problems)


def test_bad_key_names_are_dropped_and_others_kept(path):
    path.parent.mkdir(parents=True)
    path.write_text(
        '[controls.keys]\njump = ["K", "NOPE", 5, "PAD_A"]\nfire = "return"\n[controls.gamepad]\nreload = ["X"]\n'
    )
    result = read_settings()
    c = result.settings.controls
    assert c.keys["jump"] == ["K"] and c.keys["fire"] == ["ENTER"]
    assert c.gamepad["reload"] == []  # a keyboard name in the gamepad table
    assert len(result.problems) == 4


def test_conflicts_take_the_key_from_the_action_the_file_did_not_set(path):
    path.parent.mkdir(parents=True)
    path.write_text('[controls.keys]\nreload = ["SPACE"]\n')  # jump keeps its default SPACE
    result = read_settings()
    keys = result.settings.controls.keys
    assert keys["reload"] == ["SPACE"] and "SPACE" not in keys["jump"] and keys["jump"] == ["W", "UP"]
    assert len(result.problems) == 1 and "removed from jump" in result.problems[0]
    mapper = result.settings.controls.mapper()
    mapper.press("SPACE")
    assert mapper.step().was_pressed(Action.RELOAD)


def test_conflicts_between_two_set_actions_resolve_to_the_first(path):
    path.parent.mkdir(parents=True)
    path.write_text('[controls.keys]\njump = ["G"]\nfire = ["G"]\n')
    keys = read_settings().settings.controls.keys
    assert keys["jump"] == ["G"] and keys["fire"] == []


def test_table_of_the_wrong_type(path):
    path.parent.mkdir(parents=True)
    path.write_text('video = 3\n[controls]\nkeys = "wasd"\n')
    result = read_settings()
    assert result.settings == Settings() and len(result.problems) == 2


def test_saving_invalid_settings_raises_and_writes_nothing(path):
    s = Settings()
    s.audio.master = 2.0
    assert validate(s)
    with pytest.raises(ValueError, match="audio.master"):
        save_settings(s)
    assert not path.exists()


def test_parse_is_pure():
    settings, problems = parse_settings({"audio": {"music": 0}})
    assert settings.audio.music == 0.0 and problems == []


def test_user_dirs_follow_xdg_and_overrides(monkeypatch, tmp_path):
    for var in ("SWEETWATER_CONFIG_DIR", "SWEETWATER_STATE_DIR", "SWEETWATER_DATA_DIR"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "x"))
    monkeypatch.setenv("XDG_STATE_HOME", "relative/ignored")  # XDG says: ignore relative paths
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.delenv("XDG_DATA_HOME", raising=False)
    assert user_dir("config") == tmp_path / "x" / "sweetwater"
    assert user_dir("state") == tmp_path / "home" / ".local/state/sweetwater"
    assert user_dir("data") == tmp_path / "home" / ".local/share/sweetwater"
    monkeypatch.setenv("SWEETWATER_DATA_DIR", str(tmp_path / "d"))
    assert user_dir("data") == tmp_path / "d"


def test_unreadable_file_is_a_warning(path, monkeypatch):
    path.parent.mkdir(parents=True)
    path.mkdir()  # a folder where the file should be
    result = read_settings()
    assert result.settings == Settings() and "cannot be read" in result.problems[0]


HOSTILE_SETTINGS = {
    "deep nesting": b"a = " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "huge integer": b"[audio]\nmaster = " + b"9" * 5000 + b"\n",
    "huge integer in a table": b"[video]\nresolution = " + b"1" * 5000 + b"\n",
    "infinity": b"[audio]\nmaster = inf\nmusic = nan\n",
    "oversized": b"# " + b"x" * (2 << 20) + b"\n",
}


@pytest.mark.parametrize("name", sorted(HOSTILE_SETTINGS))
def test_hostile_settings_fall_back_to_defaults_and_keep_the_file(path, caplog, name):
    path.parent.mkdir(parents=True)
    path.write_bytes(HOSTILE_SETTINGS[name])
    with caplog.at_level(logging.WARNING, logger="game.engine.settings"):
        s = load_settings()  # never raises
    assert s.audio == Settings().audio and s.video == Settings().video
    assert "bak-1" in caplog.text
    assert [b.read_bytes() for b in backups(path)] == [HOSTILE_SETTINGS[name]]
    assert read_settings().problems == []  # repaired
