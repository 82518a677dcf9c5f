"""Packs from an untrusted mod (issue 11, items 9, 10 and 14): every kind's reader checks what
the game relies on (the skeleton a forest in order, index dtypes, the metadata's schema),
references between packs are names resolved inside the asset root only, and no hostile
value escapes as a Python exception."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from game.assets import level as level_format
from game.assets import model as model_format
from game.assets import texture as texture_format
from game.assets.pack import Pack, encode_pack, load_pack_bytes, write_pack
from game.errors import PackError
from tests.game.assets.test_kinds import two_joint_model
from tests.game.assets.test_level import tiny_level


def packed(meta: dict, arrays: dict) -> Pack:
    return load_pack_bytes(encode_pack(meta, arrays), name="mem.swpak")


def model_with(**changes: Any) -> tuple[dict, dict]:
    meta, arrays = model_format.model_pack(two_joint_model(), "test")
    for key, value in changes.items():
        if key in arrays or "." in key:
            arrays[key] = value
        else:
            meta[key] = value
    return meta, arrays


# ---------------------------------------------------------------- model


@pytest.mark.parametrize(
    "parents,message",
    [
        ([-1, 1], "joint 1's parent is 1"),  # its own parent
        ([1, 0], "joint 0's parent is 1"),  # a cycle: 0 -> 1 -> 0
        ([-1, 7], "joint 1's parent is 7"),  # out of range
        ([-1, -2], "joint 1's parent is -2"),
        ([0, -1], "joint 0's parent is 0"),
    ],
)
def test_the_skeleton_must_be_a_forest_in_topological_order(parents: list[int], message: str) -> None:
    meta, arrays = model_with(**{model_format.SKELETON_PARENTS: np.array(parents, np.int32)})
    with pytest.raises(PackError, match=message):
        model_format.read_model(packed(meta, arrays))


@pytest.mark.parametrize(
    "section,array,message",
    [
        ("mesh.triangles", np.array([[0, 1, -1], [0, 2, 3]], np.int32), "'mesh.triangles' is int32, must be uint32"),
        ("mesh.skin_joints", np.full((4, 4), -1, np.int16), "'mesh.skin_joints' is int16, must be uint16"),
        ("mesh.weight_start", np.array([0, 1, 2, -3], np.int64), "'mesh.weight_start' is int64, must be uint32"),
        ("skeleton.parents", np.array([-1, 0], np.int64), "'skeleton.parents' is int64, must be int32"),
        ("mesh.positions", np.full((4, 3), np.nan, np.float32), "'mesh.positions' holds NaN"),
        ("anim.quat", np.full((3, 2, 4), np.inf, np.float32), "'anim.quat' holds NaN or infinite"),
    ],
)
def test_index_sections_are_unsigned_and_numbers_finite(section: str, array: np.ndarray, message: str) -> None:
    meta, arrays = model_with(**{section: array})
    with pytest.raises(PackError, match=message):
        model_format.read_model(packed(meta, arrays))


def _edit_meta(path: tuple, value: Any) -> tuple[dict, dict]:
    meta, arrays = model_with()
    target = meta
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return meta, arrays


MODEL_META = {
    "frames not an integer": (("animations", 0, "frames"), "3", r"animations\[0\]\.frames: must be an integer"),
    "frames huge": (("animations", 0, "frames"), 10**15, r"animations\[0\]\.frames: 1000000000000000 is out"),
    "frame rate missing": (("animations", 0, "frame_rate"), KeyError, r"animations\[0\]\.frame_rate: missing"),
    "fade a list": (("animations", 0, "fade"), [1], r"animations\[0\]\.fade: must be a number"),
    "prioritized not a list": (("animations", 0, "prioritized"), 1, r"prioritized: must be a list"),
    "prioritized out of range": (("animations", 0, "prioritized"), [9], r"prioritized\[0\]: 9 is out of range"),
    "loop a string": (("animations", 0, "loop"), "yes", r"animations\[0\]\.loop: must be true or false"),
    "joint name not a string": (("joints", 1), 5, r"joints\[1\]: must be a string"),
    "no joints": (("joints",), [], "0 joints"),
    "influences zero": (("meshes", 0, "influences"), 0, r"meshes\[0\]\.influences: 0 is out of range"),
    "first vertex negative": (("meshes", 0, "first_vertex"), -4, r"meshes\[0\]\.first_vertex: -4 is out of range"),
    "mesh name missing": (("meshes", 0, "name"), KeyError, r"meshes\[0\]\.name: missing"),
    "visible a number": (("meshes", 0, "visible"), 1, r"meshes\[0\]\.visible: must be true or false"),
    "textures slot unknown": (("meshes", 0, "textures"), {"gloss": "x.png"}, r"meshes\[0\]\.textures: must be one of"),
    "bounds short": (("bounds",), [[0, 0, 0]], r"bounds: must be"),
    "scale zero": (("source", "scale"), 0, r"source\.scale: must be above 0"),
    "meshes an object": (("meshes",), {}, r"meshes: must be a list"),
}


@pytest.mark.parametrize("case", sorted(MODEL_META))
def test_the_model_metadata_schema_is_checked(case: str) -> None:
    path, value, message = MODEL_META[case]
    with pytest.raises(PackError, match=message):
        model_format.read_model(packed(*_edit_meta(path, value)))


def test_two_animations_of_one_name_are_refused() -> None:
    meta, arrays = model_with()
    meta["animations"].append(dict(meta["animations"][0]))
    with pytest.raises(PackError, match="two animations are named 'wave'"):
        model_format.read_model(packed(meta, arrays))


# ---------------------------------------------------------------- level


def level_with(edit: Any) -> tuple[dict, dict]:
    meta, arrays = tiny_level()
    edit(meta, arrays)
    return meta, arrays


def _light(**fields: Any) -> dict:
    light = {"name": "sun", "type": "directional", "color": [1, 1, 1], "intensity": 3.0}
    light.update(position=[0, 0, 0], direction=[0, -1, 0], range=None, shadow=True)
    light.update(fields)
    return {k: v for k, v in light.items() if v is not KeyError}


BAD_LEVEL_META = {
    "light without a colour": (
        lambda m, a: m.update(lights=[_light(color=KeyError)]),
        r"lights\[0\]\.color: missing",
    ),
    "light of an unknown type": (lambda m, a: m.update(lights=[_light(type="laser")]), r"lights\[0\]\.type"),
    "spot cone a string": (lambda m, a: m.update(lights=[_light(type="spot", outer_cone="wide")]), "outer_cone"),
    "entity of an unknown type": (lambda m, a: m["entities"][0].update(type="dragon"), r"entities\[0\]\.type"),
    "entity without a position": (lambda m, a: m["entities"][0].pop("position"), r"entities\[0\]\.position: missing"),
    "door key unknown": (lambda m, a: m["entities"][0]["properties"].update(key="green"), "properties.key: expected"),
    "door property unknown": (lambda m, a: m["entities"][0]["properties"].update(travel=3), "has no property 'travel'"),
    "pickup without an item": (
        lambda m, a: m["entities"][0].update(type="pickup", properties={}),
        "a pickup needs 'item'",
    ),
    "pickup amount a string": (
        lambda m, a: m["entities"][0].update(type="pickup", properties={"item": "ammo", "amount": "many"}),
        "properties.amount: expected a whole number",
    ),
    "elevator speed huge": (
        lambda m, a: m["entities"][0].update(type="elevator", properties={"travel": 1.0, "speed": 1e300}),
        "properties.speed: expected",
    ),
    "material colour short": (lambda m, a: m["materials"][0].update(base_color=[1, 1]), "base_color: must be a list"),
    "material texture not listed": (
        lambda m, a: m["materials"][0].update(base_color_texture="textures/x.swpak"),
        "'textures/x.swpak' is not among the level's textures",
    ),
    "texture name climbs out": (
        lambda m, a: m.update(textures=["textures/../../../home/user/secret.swpak"]),
        r"textures\[0\]: .* has an empty, '\.' or '\.\.' component",
    ),
    "texture name absolute": (lambda m, a: m.update(textures=["/etc/passwd.swpak"]), "is an absolute path"),
    "collision cell zero": (lambda m, a: m["collision"].update(cell=0), "collision.cell: must be above 0"),
    "grid origin short": (lambda m, a: m["collision"].update(grid_origin=[0]), "collision.grid_origin"),
    "index signed": (
        lambda m, a: a.update({level_format.INDEX: np.array([0, 1, -2], np.int32)}),
        "'index' is int32, must be uint32",
    ),
    "collision NaN": (
        lambda m, a: a.update({level_format.COLLISION_POLYGON_POINTS: np.full((4, 2), np.nan, np.float32)}),
        "holds NaN",
    ),
    "batch of 2 indices": (
        lambda m, a: a.update({level_format.BATCHES: np.array([[0, 2, 0, 3, 0, -1]], np.int32)}),
        "out of bounds",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_LEVEL_META))
def test_a_level_the_game_could_not_use_is_refused(case: str, tmp_path: Path) -> None:
    edit, message = BAD_LEVEL_META[case]
    write_pack(tmp_path / "bad.swpak", *level_with(edit))
    with pytest.raises(PackError, match=message) as err:
        level_format.load_level(tmp_path / "bad.swpak")
    assert str(err.value).startswith(str(tmp_path / "bad.swpak")) and "\n" not in str(err.value)


def test_a_level_reads_back_with_every_material_field_checked(tmp_path: Path) -> None:
    write_pack(tmp_path / "tiny.swpak", *tiny_level())
    level = level_format.load_level(tmp_path / "tiny.swpak")
    try:
        (material,) = level.materials
        assert material["base_color"] == [1.0, 1.0, 1.0, 1.0] and material["base_color_texture"] is None
    finally:
        level.close()


# ---------------------------------------------------------------- texture


def texture_with(levels: list, arrays: dict | None = None) -> Pack:
    meta, base = texture_format.texture_pack(
        "t",
        "rgba8",
        "color",
        True,
        "color",
        True,
        [np.zeros((2, 2, 4), np.uint8), np.zeros((1, 1, 4), np.uint8)],
        [(2, 2), (1, 1)],
    )
    meta["levels"] = levels
    return packed(meta, arrays or base)


@pytest.mark.parametrize(
    "levels,message",
    [
        ([[2, 2], [2, 2]], r"levels\[1\]: 2x2 does not follow 2x2"),
        ([[0, 0]], r"levels\[0\]\[0\]: 0 is out of range"),
        ([[2, "2"]], r"levels\[0\]\[1\]: must be an integer"),
        ([[2, 2, 2]], r"levels\[0\]: must be \[width, height\]"),
        ([[1, 1]] * 20, "20 levels"),
    ],
)
def test_texture_levels_follow_the_mip_rule(levels: list, message: str) -> None:
    with pytest.raises(PackError, match=message):
        texture_format.read_texture(texture_with(levels))


def test_a_texture_level_of_the_wrong_dtype_is_refused() -> None:
    arrays = {"mip.0": np.zeros((2, 2, 4), np.int8), "mip.1": np.zeros((1, 1, 4), np.uint8)}
    with pytest.raises(PackError, match="mip.0 is int8"):
        texture_format.read_texture(texture_with([[2, 2], [1, 1]], arrays))


# ---------------------------------------------------------------- names


def test_pack_names_resolve_inside_the_asset_root_only(tmp_path: Path) -> None:
    from game.assets.names import resolve_pack

    root = tmp_path / "assets"
    (root / "textures").mkdir(parents=True)
    (tmp_path / "secret.swpak").write_bytes(b"x")
    assert resolve_pack(root, "textures/a.swpak") == (root / "textures" / "a.swpak").resolve()
    for name in ("../secret.swpak", "/etc/passwd.swpak", "textures//a.swpak", "textures\\a.swpak", "a\x00.swpak"):
        with pytest.raises(PackError):
            resolve_pack(root, name)
    os.symlink(tmp_path / "secret.swpak", root / "textures" / "link.swpak")  # a link out of the root
    with pytest.raises(PackError, match="resolves outside the asset root"):
        resolve_pack(root, "textures/link.swpak")
