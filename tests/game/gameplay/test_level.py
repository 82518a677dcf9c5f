"""Runtime levels: one mmap, zero-copy batches, checked ranges, collision queries, a render."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from game.assets.level import load_level
from game.assets.pack import PackError, open_pack, write_pack
from game.gameplay.level import entity_matrix, render_lights

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def build(tmp_path_factory) -> Path:
    """The shipped levels and their textures baked into a temporary asset root."""
    from tools.asset_compiler.errors import BuildWarnings
    from tools.asset_compiler.jobs import bake_job, discover_kind

    out = tmp_path_factory.mktemp("assets")
    for kind in ("texture", "level"):
        for job in discover_kind(kind, REPO / "assets_src"):
            meta, arrays = bake_job(job, BuildWarnings())
            target = out / job.output
            target.parent.mkdir(parents=True, exist_ok=True)
            write_pack(target, meta, arrays)
    return out


def test_level_loads_geometry_as_views_of_one_mapping(build: Path) -> None:
    level = load_level(build / "levels" / "cellblock.swpak")
    assert level.name == "cellblock" and len(level.batches) >= 5
    whole = level.pack["vertex.position"]
    for batch in level.batches:
        assert np.shares_memory(batch.positions, whole)
        assert not batch.positions.flags.writeable
        assert batch.indices.max() < len(batch.positions)
        assert batch.tangents.shape == (len(batch.positions), 4)
        assert level.materials[batch.material]["name"]
    assert sum(b.triangle_count for b in level.batches) == level.meta["stats"]["triangles"]
    assert all(t.startswith("textures/") and (build / t).is_file() for t in level.textures)
    level.close()


def test_entities_lights_cameras(build: Path) -> None:
    level = load_level(build / "levels" / "hangar.swpak")
    (start,) = level.entities_of("player_start")
    assert start.position == (2.0, 0.0, 0.0)
    door = next(e for e in level.entities_of("door") if e.properties["key"] == "blue")
    assert door.bounds is not None and door.bounds[1][1] == pytest.approx(4.2)
    ship = level.entities_of("exit")[0]
    assert any(b.entity == level.entities.index(ship) for b in level.batches)
    assert np.allclose(entity_matrix(ship)[:3, 3], ship.position)
    lights = render_lights(level)
    assert len(lights) == len(level.lights) and any(getattr(light, "shadow", False) for light in lights)
    assert {c["type"] for c in level.cameras} == {"perspective", "orthographic"}


def test_collision_queries(build: Path) -> None:
    level = load_level(build / "levels" / "cellblock.swpak")
    c = level.collision
    assert c.plane_z == 0.0 and len(c.polygons) == level.meta["collision"]["polygons"]
    assert c.solid_at(10.0, -0.25)  # inside the floor slab
    assert not c.solid_at(10.0, 1.5)  # the corridor
    assert c.solid_at(30.0, 3.8)  # the upper walkway
    assert not c.solid_at(-500.0, 0.0)  # outside the grid
    assert c.chains == ()


def test_level_loads_within_the_budget(build: Path) -> None:
    for name in ("cellblock", "hangar"):
        times = []
        for _ in range(5):
            t = time.perf_counter()
            load_level(build / "levels" / f"{name}.swpak").close()
            times.append(time.perf_counter() - t)
        assert min(times) < 0.050, f"{name}: {min(times) * 1000:.1f} ms"


def test_bad_level_packs_raise_pack_error(build: Path, tmp_path: Path) -> None:
    texture = next((build / "textures").glob("*.swpak"))
    with pytest.raises(PackError, match="not a level pack"):
        load_level(texture)
    with open_pack(build / "levels" / "cellblock.swpak") as pack:
        meta = dict(pack.meta)
        arrays = {name: np.array(pack[name]) for name in pack}
    arrays["batches"][0, 1] = 10**8
    write_pack(tmp_path / "bad.swpak", meta, arrays)
    with pytest.raises(PackError, match="out of bounds"):
        load_level(tmp_path / "bad.swpak")
    del arrays["collision.grid"]
    write_pack(tmp_path / "short.swpak", meta, arrays)
    with pytest.raises(PackError, match="lacks section collision.grid"):
        load_level(tmp_path / "short.swpak")


def test_headless_screenshot_of_each_level(build: Path, tmp_path: Path) -> None:
    pytest.importorskip("moderngl")
    from game.gameplay.level import screenshot
    from game.render.context import RenderUnavailable

    for name in ("cellblock", "hangar"):
        level = load_level(build / "levels" / f"{name}.swpak")
        try:
            image = screenshot(level, build, size=(320, 180))
        except RenderUnavailable as exc:
            pytest.skip(str(exc))
        assert image.shape == (180, 320, 4)
        rgb = image[..., :3].astype(float)
        # the level fills the middle of the frame, lit and textured (not flat colour)
        middle = rgb[60:120, 40:280]
        assert middle.mean() > 25 and middle.std() > 10, name
