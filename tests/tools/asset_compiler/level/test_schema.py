"""The one level schema: docs/levels.md is generated from it, and the build applies its
entity and level-wide rules with one line naming the node."""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

import pytest

from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.level import bake as level_bake
from tools.asset_compiler.level import schema

REPO = Path(__file__).resolve().parents[4]


def test_docs_tables_are_generated_from_the_schema() -> None:
    text = (REPO / "docs" / "levels.md").read_text(encoding="utf-8")
    assert schema.update_doc(text) == text, "run: python -m tools.asset_compiler.level.schema docs/levels.md"


def test_schema_module_imports_only_the_standard_library() -> None:
    """Blender's Python runs the add-on's copy of it: no numpy, no project imports."""
    tree = ast.parse((REPO / "tools" / "asset_compiler" / "level" / "schema.py").read_text())
    names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert names <= {"__future__", "dataclasses", "typing", "sys", "pathlib"}


def test_entity_defaults_and_problems() -> None:
    entity, problems = schema.entity_from_extras({"entity": "guard", "patrol": 3})
    assert problems == [] and entity == {
        "type": "guard",
        "properties": {"patrol": 3.0, "facing": "left", "weapon": "rifle"},
    }
    _, problems = schema.entity_from_extras({"entity": "pickup", "amount": 0, "colour": "red", "collision": False})
    assert problems == [
        "pickup amount = 0: expected a whole number > 0 and <= 999",
        "pickup has no property 'colour' (allowed: item, amount)",
        "pickup needs 'item'",
    ]
    assert schema.entity_from_extras({"name": "no entity key"}) == (None, [])


def _level(tmp_path: Path, edit=None) -> Path:
    """A small level written like the shipped ones: a floor, a start, a door and its key."""
    spec = importlib.util.spec_from_file_location("generate_levels", REPO / "assets_src" / "generate_levels.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    lv = gen.GltfLevel("small")
    lv.block("Floor", (-1.0, -1.0, -2.0), (20.0, 0.0, 2.0), "Concrete")
    lv.entity("PlayerStart", (1.0, 0.0, 0.0), {"entity": "player_start"})
    lv.entity("Key", (4.0, 0.5, 0.0), {"entity": "pickup", "item": "keycard_red"})
    gen.door(lv, "Door", 8.0, 0.0, "red", "DoorRed")
    if edit:
        edit(lv)
    folder = tmp_path / "src" / "levels" / "small"
    lv.write(folder)
    if not (tmp_path / "src" / "textures").exists():
        (tmp_path / "src" / "textures").symlink_to(REPO / "assets_src" / "textures")
    return folder / "small.gltf"


def _bake(path: Path) -> dict:
    meta, _ = level_bake.bake_file(path, BuildWarnings(), check_level=True)
    return meta


def test_a_level_that_meets_the_rules_bakes(tmp_path: Path) -> None:
    meta = _bake(_level(tmp_path))
    assert [e["type"] for e in meta["entities"]] == ["player_start", "pickup", "door"]


@pytest.mark.parametrize(
    "edit,message",
    [
        (lambda lv: lv.nodes.__setitem__(1, {"name": "PlayerStart"}), "no player_start: a level needs exactly one"),
        (
            lambda lv: lv.entity("PlayerStart2", (3.0, 0.0, 0.0), {"entity": "player_start"}),
            "node PlayerStart2: a second player_start (the first is PlayerStart); a level needs exactly one",
        ),
        (
            lambda lv: lv.nodes[2]["extras"].update(item="keycard_blue"),
            "node Door: door key 'red': no pickup gives keycard_red, so it never opens",
        ),
        (
            lambda lv: lv.entity("Guard", (5.0, 0.0, 0.5), {"entity": "guard"}),
            "node Guard: off the play plane by +0.5 m (entities stand at the game's z = 0, Blender's Y = 0)",
        ),
        (
            lambda lv: lv.entity("Guard", (5.0, 0.0, 0.0), {"entity": "guard", "patroll": 2}),
            "node Guard: guard has no property 'patroll' (allowed: patrol, facing, weapon)",
        ),
        (
            lambda lv: lv.nodes[0].update(translation=[10.0, -0.5, -5.0]),
            "no collision geometry crosses the play plane z = 0 (Blender's Y = 0): nothing to stand on",
        ),
    ],
    ids=["no_start", "two_starts", "key_nobody_gives", "off_plane", "unknown_property", "nothing_at_z0"],
)
def test_each_level_rule_is_one_line(tmp_path: Path, edit, message: str) -> None:
    path = _level(tmp_path, edit)
    with pytest.raises(SourceError) as err:
        _bake(path)
    assert str(err.value).startswith(f"{path}: {message}")


def test_gameplay_camera_is_the_games_follow_camera() -> None:
    from game.gameplay import view

    camera = view.FollowCamera(x=0.0, y=0.0).camera()
    expected = {
        "distance": view.CAMERA_DISTANCE,
        "height": view.CAMERA_HEIGHT,
        "aim": view.CAMERA_AIM,
        "fov_y": view.FOV_Y,
        "near": camera.near,
        "far": camera.far,
    }
    assert expected == schema.GAMEPLAY_CAMERA
