"""The game and a bad pack (issue 11, item 9): it is refused in one line naming it, never
followed, and no PackError (or KeyError behind a pack that validated) escapes."""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

import pytest

from game.app.cli import main
from game.assets.pack import open_pack, write_pack
from game.gameplay.flow import GameFlow


def copy_assets(built_assets: Path, tmp_path: Path) -> Path:
    root = tmp_path / "assets"
    for folder in ("levels", "models"):
        shutil.copytree(built_assets / folder, root / folder)
    return root


def rewrite(path: Path, edit) -> None:
    """Re-encode a pack with its metadata edited (the checksums stay valid: the reader must look)."""
    with open_pack(path) as pack:
        meta, arrays = dict(pack.meta), {name: pack[name].copy() for name in pack}
    edit(meta)
    write_pack(path, meta, arrays)


def _no_player_start(meta: dict) -> None:
    meta["entities"] = [e for e in meta["entities"] if e["type"] != "player_start"]


def _light_without_colour(meta: dict) -> None:
    meta["lights"] = [{k: v for k, v in light.items() if k != "color"} for light in meta["lights"]]


def _pickup_amount_a_word(meta: dict) -> None:
    for entity in meta["entities"]:
        if entity["type"] == "pickup":
            entity["properties"]["amount"] = "plenty"


@pytest.mark.parametrize(
    "edit,needle",
    [
        (_light_without_colour, "color: missing"),
        (_pickup_amount_a_word, "properties.amount"),
        (_no_player_start, "no player_start"),
        (lambda meta: meta.update(kind="model"), "not a level pack"),
    ],
    ids=["light without colour", "pickup amount a word", "no player start", "wrong kind"],
)
def test_a_bad_level_is_refused_in_one_line_and_the_flow_goes_on(
    built_assets: Path, tmp_path: Path, caplog, edit, needle: str
) -> None:
    root = copy_assets(built_assets, tmp_path)
    rewrite(root / "levels" / "cellblock.swpak", edit)
    flow = GameFlow(root)
    with caplog.at_level(logging.ERROR, logger="game.gameplay.flow"):
        assert flow.new_game() is None
    assert flow.screen == "title" and flow.world is None
    assert needle in flow.problem and str(root / "levels" / "cellblock.swpak") in flow.problem
    (record,) = [r for r in caplog.records if r.levelno >= logging.ERROR]
    assert "\n" not in record.getMessage()
    assert any("could not be loaded" in text for text in flow.hud_state().messages)


def test_a_bad_model_is_not_drawn_and_the_level_still_starts(built_assets: Path, tmp_path: Path, caplog) -> None:
    root = copy_assets(built_assets, tmp_path)
    rewrite(root / "models" / "guard.swpak", lambda meta: meta["animations"][0].update(frames="many"))
    flow = GameFlow(root)
    with caplog.at_level(logging.WARNING, logger="game.gameplay.flow"):
        assert flow.new_game() is not None
    assert "guard" not in flow.models and "soldier" in flow.models
    assert any("guard.swpak" in r.getMessage() and "will not be drawn" in r.getMessage() for r in caplog.records)


def test_the_game_refuses_to_start_with_a_bad_pack(built_assets: Path, tmp_path: Path, capsys) -> None:
    root = copy_assets(built_assets, tmp_path)
    rewrite(root / "levels" / "hangar.swpak", _light_without_colour)
    assert main(["--assets", str(root), "--headless", "--seconds", "0.1"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(root / "levels" / "hangar.swpak") in err[0] and "internal error" not in err[0]


def test_a_bad_texture_pack_is_drawn_untextured(built_assets: Path, tmp_path: Path, caplog) -> None:
    """draw_items resolves each texture name inside the asset root and skips a bad pack."""
    from game.assets.level import load_level
    from game.gameplay import level as level_view

    root = copy_assets(built_assets, tmp_path)
    (root / "textures").mkdir()
    level = load_level(root / "levels" / "cellblock.swpak")
    try:
        uploaded: list[str] = []

        class FakeCtx:
            pass

        def fake_upload(ctx, texture):
            uploaded.append(texture.name)
            return texture

        def fake_mesh(*args, **kwargs):
            return None

        import game.assets.texture as texture_format
        import game.render.meshes as meshes

        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(texture_format, "upload_texture", fake_upload)
            patch.setattr(meshes, "upload_arrays", fake_mesh)
            with caplog.at_level(logging.WARNING, logger="game.gameplay.level"):
                items = level_view.draw_items(level, FakeCtx(), root)  # no texture pack exists at all
        assert len(items) == len(level.batches) and not uploaded
        assert any("drawn untextured" in r.getMessage() for r in caplog.records)
    finally:
        level.close()
