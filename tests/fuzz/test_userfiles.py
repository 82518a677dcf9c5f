"""Mutated settings.toml and progress.json: the game never raises on them. It falls back to
defaults (keeping the bad file aside), and what it hands on is usable: the settings make
an input mapper and a menu, the progress starts a game."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from game.engine.settings import Settings, load_settings, save_settings
from game.gameplay.progress import Progress, load_progress, save_progress
from tests.fuzz.helpers import examples, mutate_text, mutate_tree, within

EXTRA_TOML = [
    "x = " + "[" * 3000 + "]" * 3000,
    "[video]\nresolution = [" + "9" * 5000 + ", 1]",
    "[audio]\nmaster = inf",
    "[audio]\nmusic = nan",
    "[video]\nresolution = [1e999, 1]",
    "[controls]\njump = [" + ", ".join(['"SPACE"'] * 500) + "]",
]


@examples(20)
@given(data=st.data())
def test_any_settings_file_gives_usable_settings(data) -> None:
    from game.gameplay.flow import GameFlow

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "settings.toml"
        save_settings(Settings(), path)
        text = path.read_text(encoding="utf-8")
        if data.draw(st.booleans(), label="append"):
            text += "\n" + data.draw(st.sampled_from(EXTRA_TOML), label="extra")
        path.write_bytes(mutate_text(data, text).encode("utf-8", "surrogateescape"))
        with within():
            settings = load_settings(path)
            settings.controls.mapper()
            flow = GameFlow(folder)
            flow.settings = settings
            flow.screen = "settings"
            assert flow.menu_items()
            save_settings(settings, path)
            assert load_settings(path) == settings


@examples(20)
@given(data=st.data())
def test_any_progress_file_gives_a_usable_start(data) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "progress.json"
        good = Progress(level="hangar", checkpoint=(3.0, 1.5), lives=2, levels_completed=["cellblock"])
        save_progress(good, path)
        if data.draw(st.booleans(), label="as text"):
            path.write_bytes(mutate_text(data, path.read_text()).encode("utf-8", "surrogateescape"))
        else:
            path.write_text(json.dumps(mutate_tree(data, json.loads(path.read_text()))))
        with within():
            progress = load_progress(path)
            assert isinstance(progress, Progress)
            save_progress(progress, path)
