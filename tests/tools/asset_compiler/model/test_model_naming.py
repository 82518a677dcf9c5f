"""A model folder may be named otherwise than its model (issue 17 item 10): the anim.toml
is found by the .md5mesh's name, and a misnamed one says exactly what to rename."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from tools.asset_compiler.build import build
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.model.anim_toml import anim_toml_path
from tools.asset_compiler.model.bake import bake_folder

REPO = Path(__file__).resolve().parents[4]
SOLDIER = REPO / "assets_src" / "models" / "soldier"


def _clip(meta: dict, name: str) -> dict:
    return next(a for a in meta["animations"] if a["name"] == name)


def test_a_copy_under_another_name_bakes_with_its_settings(tmp_path: Path) -> None:
    copy = tmp_path / "models" / "soldier_src"
    shutil.copytree(SOLDIER, copy)
    original, _ = bake_folder(SOLDIER)
    meta, arrays = bake_folder(copy)  # failed: "anim.toml must be named soldier_src.anim.toml"
    for name in ("fire", "run", "hit"):
        assert {k: _clip(meta, name)[k] for k in ("priority", "loop", "fade", "prioritized")} == {
            k: _clip(original, name)[k] for k in ("priority", "loop", "fade", "prioritized")
        }
    assert _clip(meta, "fire")["priority"] > 0  # the toml was read, not skipped
    report = build(tmp_path, tmp_path / "out", jobs=1)
    assert report.ok, [r.error for r in report.results if r.error]
    assert (tmp_path / "out" / "models" / "soldier_src.swpak").exists()  # the pack keeps the folder's name
    assert np.array_equal(arrays["skeleton.parents"], bake_folder(SOLDIER)[1]["skeleton.parents"])


def test_a_toml_named_after_the_folder_still_reads(tmp_path: Path) -> None:
    folder = tmp_path / "hero"
    shutil.copytree(SOLDIER, folder)
    (folder / "soldier.anim.toml").rename(folder / "hero.anim.toml")
    assert anim_toml_path(folder, folder / "soldier.md5mesh") == folder / "hero.anim.toml"
    meta, _ = bake_folder(folder)
    assert _clip(meta, "fire")["priority"] > 0


def test_a_misnamed_toml_says_what_to_rename(tmp_path: Path) -> None:
    folder = tmp_path / "hero"
    shutil.copytree(SOLDIER, folder)
    (folder / "soldier.anim.toml").rename(folder / "settings.anim.toml")
    with pytest.raises(SourceError) as caught:
        bake_folder(folder)
    assert str(caught.value).endswith("rename settings.anim.toml to soldier.anim.toml, after soldier.md5mesh")
    assert "settings.anim.toml" in str(caught.value).split(":")[0]  # the file is the one blamed


def test_two_tomls_for_one_model_are_refused(tmp_path: Path) -> None:
    folder = tmp_path / "hero"
    shutil.copytree(SOLDIER, folder)
    shutil.copy(folder / "soldier.anim.toml", folder / "hero.anim.toml")
    with pytest.raises(SourceError, match="keep one of hero.anim.toml and soldier.anim.toml"):
        bake_folder(folder)
    (folder / "hero.anim.toml").rename(folder / "old.anim.toml")
    with pytest.raises(SourceError, match="settings are in soldier.anim.toml; remove old.anim.toml"):
        bake_folder(folder)


def test_a_new_toml_goes_beside_the_mesh_under_its_name(tmp_path: Path) -> None:
    folder = tmp_path / "copy"
    folder.mkdir()
    (folder / "soldier.md5mesh").write_text("")
    assert anim_toml_path(folder, folder / "soldier.md5mesh") == folder / "soldier.anim.toml"
