"""Level packs (game/assets/level.py): the writer and the reader agree, bad packs are refused
and the pack is closed on every path that refuses it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from game.assets import level as level_format
from game.assets.level import Collision, LevelGeometry, level_pack, load_level
from game.assets.pack import PackError, write_pack


def tiny_level() -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One static triangle, one entity, a square collision polygon and a 2x2 grid."""
    geometry = LevelGeometry(
        positions=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4"),
        normals=np.tile(np.array([0, 0, 1], "<f4"), (3, 1)),
        tangents=np.tile(np.array([1, 0, 0, 1], "<f4"), (3, 1)),
        uvs=np.array([[0, 0], [1, 0], [0, 1]], "<f4"),
        indices=np.array([0, 1, 2], "<u4"),
        batches=np.array([[0, 3, 0, 3, 0, -1]], "<i4"),
    )
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], "<f4")
    collision = Collision(
        plane_z=0.0,
        segments=np.stack([square, np.roll(square, -1, axis=0)], axis=1),
        polygons=(square,),
        chains=(),
        grid=np.array([[1, 0], [0, 0]], "u1"),
        grid_origin=(0.0, 0.0),
        cell=0.5,
    )
    door = {
        "type": "door",
        "name": "door_1",
        "position": [1.0, 0.0, 0.0],
        "rotation": [0.0, 0.0, 0.0, 1.0],
        "scale": [1.0, 1.0, 1.0],
        "properties": {"key": "blue"},
        "bounds": None,
    }
    return level_pack(
        name="tiny",
        source="tiny.gltf",
        materials=[{"name": "grey"}],
        textures=[],
        lights=[],
        cameras=[],
        entities=[door],
        bounds=[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        geometry=geometry,
        collision=collision,
        weld=1e-4,
    )


def test_what_the_writer_lays_out_the_reader_hands_back(tmp_path: Path) -> None:
    meta, arrays = tiny_level()
    assert set(arrays) == set(level_format.LEVEL_SECTIONS)
    assert meta["stats"] == {"vertices": 3, "triangles": 1, "batches": 1}
    assert meta["collision"]["grid_size"] == [2, 2] and meta["collision"]["polygons"] == 1
    write_pack(tmp_path / "tiny.swpak", meta, arrays)
    level = load_level(tmp_path / "tiny.swpak")
    try:
        (batch,) = level.batches
        assert batch.entity == -1 and batch.triangle_count == 1
        assert np.shares_memory(batch.positions, level.pack[level_format.VERTEX_POSITION])
        assert np.array_equal(level.collision.polygons[0], arrays[level_format.COLLISION_POLYGON_POINTS])
        assert level.collision.chains == () and level.collision.solid_at(0.1, 0.1)
        (door,) = level.entities_of("door")
        assert door.properties == {"key": "blue"} and door.position == (1.0, 0.0, 0.0)
    finally:
        level.close()
    assert level.pack._mmap is None


def _short(arrays: dict[str, np.ndarray], name: str) -> dict[str, np.ndarray]:
    return {**arrays, name: arrays[name][:-1]}


BAD_LEVELS = {
    "wrong kind": (lambda m, a: ({**m, "kind": "model"}, a), "not a level pack"),
    "missing section": (
        lambda m, a: (m, {k: v for k, v in a.items() if k != level_format.COLLISION_GRID}),
        "lacks section collision.grid",
    ),
    "vertex lengths": (lambda m, a: (m, _short(a, level_format.VERTEX_UV)), "vertex sections differ"),
    "batch bounds": (
        lambda m, a: (m, {**a, level_format.BATCHES: np.array([[0, 6, 0, 3, 0, -1]], "<i4")}),
        "out of bounds",
    ),
    "batch indices": (
        lambda m, a: (m, {**a, level_format.INDEX: np.array([0, 1, 7], "<u4")}),
        "indexes past its vertices",
    ),
    "polygon range": (
        lambda m, a: (m, {**a, level_format.COLLISION_POLYGON_RANGES: np.array([[0, 9]], "<i4")}),
        "polygon range 0\\+9 out of bounds",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_LEVELS))
def test_a_refused_level_closes_its_pack(tmp_path: Path, monkeypatch, case: str) -> None:
    edit, message = BAD_LEVELS[case]
    meta, arrays = edit(*tiny_level())
    write_pack(tmp_path / "bad.swpak", meta, arrays)
    opened = []
    real_open = level_format.open_pack

    def spy(path: Any, *args: Any, **kwargs: Any) -> Any:
        opened.append(real_open(path, *args, **kwargs))
        return opened[-1]

    monkeypatch.setattr(level_format, "open_pack", spy)
    with pytest.raises(PackError, match=message):
        load_level(tmp_path / "bad.swpak")
    (pack,) = opened
    assert pack._mmap is None and pack._buffer is None


def test_malformed_entity_metadata_closes_the_pack_too(tmp_path: Path, monkeypatch) -> None:
    """Not only PackError: whatever leaves load_level, the pack is closed first."""
    meta, arrays = tiny_level()
    meta["entities"] = [{"name": "no type"}]
    write_pack(tmp_path / "bad.swpak", meta, arrays)
    opened = []
    real_open = level_format.open_pack
    monkeypatch.setattr(level_format, "open_pack", lambda *a, **k: opened.append(real_open(*a, **k)) or opened[-1])
    with pytest.raises((KeyError, PackError)):
        load_level(tmp_path / "bad.swpak")
    assert opened[0]._mmap is None
