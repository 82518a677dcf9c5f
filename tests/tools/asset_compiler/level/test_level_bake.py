"""Level bake: real Blender/third-party glTF files, the shipped levels, and bad input."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from game.assets.pack import encode_pack
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.level import bake as level_bake
from tools.asset_compiler.level import discover as level_discover
from tools.asset_compiler.level.collision import chain_segments, occupancy_grid, signed_area
from tools.asset_compiler.level.entities import ENTITY_TYPES
from tools.asset_compiler.tangents import vertex_tangents
from tools.asset_compiler.texture import discover as texture_discover

REPO = Path(__file__).resolve().parents[4]
REAL = Path("/work/shared/gltf_real")
if not REAL.is_dir():
    REAL = REPO.parent / "shared" / "gltf_real"
REAL_FILES = sorted(p for p in REAL.rglob("*") if p.suffix in (".gltf", ".glb"))
needs_real = pytest.mark.skipif(not REAL_FILES, reason="shared/gltf_real is not here")


def bake(path: Path) -> tuple[dict, dict, list[str]]:
    warnings = BuildWarnings()
    meta, arrays = level_bake.bake_file(path, warnings)
    return meta, arrays, warnings.lines


@pytest.fixture(scope="module")
def shipped() -> dict[str, tuple[dict, dict]]:
    jobs = level_discover.discover(REPO / "assets_src")
    return {job.name: level_bake.bake(job, BuildWarnings()) for job in jobs}


# ---------------------------------------------------------------- real files


@needs_real
@pytest.mark.parametrize("path", REAL_FILES, ids=lambda p: str(p.relative_to(REAL)))
def test_every_real_file_bakes(path: Path) -> None:
    if path.name == "24_animation_pointer.gltf":  # requires KHR_materials_unlit: refused by name
        with pytest.raises(SourceError, match="requires extension KHR_materials_unlit"):
            bake(path)
        return
    meta, arrays, _ = bake(path)
    assert meta["stats"]["triangles"] > 0
    n = len(arrays["vertex.position"])
    assert arrays["vertex.tangent"].shape == (n, 4) and arrays["vertex.uv"].shape == (n, 2)
    assert np.all(np.abs(np.linalg.norm(arrays["vertex.normal"], axis=1) - 1) < 1e-4)
    assert set(np.unique(arrays["vertex.tangent"][:, 3])) <= {-1.0, 1.0}
    for first, count, _first_vertex, vertex_count, material, _entity in arrays["batches"]:
        indices = arrays["index"][first : first + count]
        assert indices.max() < vertex_count and 0 <= material < len(meta["materials"])


@needs_real
def test_blender_level_lights_cameras_and_entities() -> None:
    meta, arrays, warnings = bake(REAL / "blender_level" / "level.gltf")
    assert warnings == []
    lights = {light["name"]: light for light in meta["lights"]}
    assert {light["type"] for light in lights.values()} == {"directional", "spot", "point"}
    spot = lights["Spot_Door"]
    assert spot["outer_cone"] == pytest.approx(0.392699, abs=1e-6)
    assert spot["inner_cone"] == pytest.approx(0.294524, abs=1e-6)
    assert spot["intensity"] == pytest.approx(43481.13, abs=0.01)
    assert lights["Sun"]["shadow"] is True and lights["Spot_Door"]["shadow"] is False
    # the spot node turns -Z by -55 degrees about X: it points down and towards -Z
    assert spot["direction"] == pytest.approx([0.0, -0.819152, -0.573576], abs=1e-5)
    (camera,) = meta["cameras"]
    assert camera["type"] == "perspective" and camera["position"] == [0.0, 5.0, 24.0]
    assert camera["yfov"] == pytest.approx(0.563197, abs=1e-6)
    entities = {e["name"]: e for e in meta["entities"]}
    assert entities["Guard"]["type"] == "guard" and entities["Guard"]["properties"]["patrol"] == 6.0
    assert entities["Door_Red"]["properties"]["key"] == "red"
    assert entities["Pickup_Ammo"]["properties"]["item"] == "ammo"
    # a child of the scaled Platform_Medium: world = parent T * S * child T
    assert entities["Pickup_Ammo"]["position"] == pytest.approx([-4.5, 4.25, 0.0])
    assert meta["textures"] == [
        "textures/levels/blender_level/brick_albedo.swpak",
        "textures/levels/blender_level/brick_normal.swpak",
    ]
    brick = next(m for m in meta["materials"] if m["name"] == "Brick")
    assert brick["normal_texture"].endswith("brick_normal.swpak")
    # floor and four platforms cut the play plane: five closed sections, nothing open
    assert meta["collision"]["polygons"] == 5 and meta["collision"]["open_chains"] == 0


@needs_real
def test_glb_and_gltf_of_one_scene_agree() -> None:
    a, arrays_a, _ = bake(REAL / "blender_level" / "level.gltf")
    b, arrays_b, warnings = bake(REAL / "blender_level_glb" / "level.glb")
    assert a["entities"] == b["entities"] and a["lights"] == b["lights"]
    assert a["cameras"] == b["cameras"] and a["stats"] == b["stats"]
    assert np.array_equal(arrays_a["collision.segments"], arrays_b["collision.segments"])
    assert any("embedded" in line for line in warnings)  # GLB images live in bufferViews


def _accessor(doc: dict, blob: bytes, index: int) -> np.ndarray:
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
    dtype = {5126: "<f4", 5123: "<u2", 5125: "<u4"}[acc["componentType"]]
    offset = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    return np.frombuffer(blob, dtype, acc["count"] * width, offset).reshape(-1, width).astype(float)


@needs_real
@pytest.mark.parametrize("name", ["blender_level/level.gltf", "blenderio_02_suzanne/02_suzanne.gltf"])
def test_tangents_match_blenders_exported_tangents(name: str) -> None:
    path = REAL / name
    doc = json.loads(path.read_text())
    blob = (path.parent / doc["buffers"][0]["uri"]).read_bytes()
    checked = 0
    for mesh in doc["meshes"]:
        for prim in mesh["primitives"]:
            attrs = prim["attributes"]
            p, n, t, uv = (_accessor(doc, blob, attrs[k]) for k in ("POSITION", "NORMAL", "TANGENT", "TEXCOORD_0"))
            faces = _accessor(doc, blob, prim["indices"]).astype(int).reshape(-1, 3)
            mine = vertex_tangents(p, n, uv, faces)
            assert np.median(np.einsum("ij,ij->i", mine[:, :3], t[:, :3])) > 0.999
            # glTF's bitangent points up the image, the packs' down it: w is negated
            assert np.mean(mine[:, 3] == -t[:, 3]) > 0.99
            checked += 1
    assert checked


@needs_real
def test_many_lights_and_cameras_of_animate_all_the_things(tmp_path: Path) -> None:
    # the file requires KHR_materials_unlit, which the bake refuses; as an optional
    # extension (its intended use) the materials fall back to their PBR values
    folder = tmp_path / "animate"
    shutil.copytree(REAL / "AnimateAllTheThings_UnityGLTF", folder)
    gltf = folder / "24_animation_pointer.gltf"
    gltf.chmod(0o644)
    doc = json.loads(gltf.read_text())
    doc["extensionsRequired"].remove("KHR_materials_unlit")
    gltf.write_text(json.dumps(doc))
    meta, _, _ = bake(gltf)
    assert sorted(light["type"] for light in meta["lights"]) == ["directional", "spot", "spot", "spot"]
    assert all(light["range"] for light in meta["lights"] if light["type"] == "spot")
    assert sorted(c["type"] for c in meta["cameras"]) == ["orthographic"] + ["perspective"] * 3


@needs_real
def test_cameras_without_a_scene_key_and_instanced_cameras() -> None:
    meta, _, _ = bake(REAL / "khronos_Cameras" / "Cameras.gltf")
    assert sorted(c["type"] for c in meta["cameras"]) == ["orthographic", "perspective"]
    ortho = next(c for c in meta["cameras"] if c["type"] == "orthographic")
    assert ortho["xmag"] > 0 and ortho["ymag"] > 0
    meta, _, _ = bake(REAL / "blenderio_21_scene_b341" / "21_scene.gltf")
    assert len(meta["cameras"]) == 8  # one camera used by eight nodes


@needs_real
def test_extras_without_an_entity_key_are_not_entities() -> None:
    meta, _, _ = bake(REAL / "bevy" / "gltf_extras.glb")
    assert meta["entities"] == []
    meta, _, _ = bake(REAL / "bevy" / "Cubes.glb")
    assert [light["type"] for light in meta["lights"]] == ["point"]


# ---------------------------------------------------------------- errors


def _edited_level(tmp_path: Path, edit) -> Path:
    folder = tmp_path / "src" / "levels" / "edited"
    shutil.copytree(REAL / "blender_level", folder)
    gltf = folder / "level.gltf"
    gltf.chmod(0o644)
    doc = json.loads(gltf.read_text())
    edit(doc)
    gltf.write_text(json.dumps(doc))
    return gltf


def _node(doc: dict, name: str) -> dict:
    return next(n for n in doc["nodes"] if n["name"] == name)


@needs_real
@pytest.mark.parametrize(
    "edit,message",
    [
        (
            lambda d: _node(d, "Guard").update(extras={"entity": "dragon"}),
            "node Guard: unknown entity type 'dragon'; known: " + ", ".join(ENTITY_TYPES),
        ),
        (
            lambda d: _node(d, "Guard").update(extras={"entity": "guard", "patrol": "far"}),
            "node Guard: guard patrol = 'far': expected a number of metres >= 0 and <= 1e+06",
        ),
        (
            lambda d: _node(d, "Guard").update(extras={"entity": "guard", "patroll": 3}),
            "node Guard: guard has no property 'patroll' (allowed: patrol, facing, weapon)",
        ),
        (lambda d: _node(d, "Exit").update(extras={"entity": 7}), "node Exit: extras 'entity' must be a string, got 7"),
        (
            lambda d: _node(d, "Door_Red").update(extras={"entity": "elevator"}),
            "node Door_Red: elevator needs 'travel'",
        ),
        (
            lambda d: d["images"][1].update(uri="missing_albedo.png"),
            "node Platform_Brick: material Brick: missing texture 'missing_albedo.png'",
        ),
    ],
)
def test_bad_levels_give_one_line_with_the_node(tmp_path: Path, edit, message: str) -> None:
    gltf = _edited_level(tmp_path, edit)
    with pytest.raises(SourceError) as err:
        bake(gltf)
    assert str(err.value) == f"{gltf}: {message}"


def test_not_gltf_is_a_source_error(tmp_path: Path) -> None:
    bad = tmp_path / "levels" / "x" / "x.gltf"
    bad.parent.mkdir(parents=True)
    bad.write_text("{ nope")
    with pytest.raises(SourceError, match=r"x\.gltf:1: not valid glTF JSON"):
        bake(bad)
    bad.write_text('{"asset": {"version": "1.0"}}')
    with pytest.raises(SourceError, match="not a glTF 2.0 file"):
        bake(bad)


def test_a_level_folder_needs_one_gltf(tmp_path: Path) -> None:
    (tmp_path / "levels" / "empty").mkdir(parents=True)
    with pytest.raises(SourceError, match="exactly one .gltf, .glb or .blend"):
        level_discover.discover(tmp_path)


# ---------------------------------------------------------------- collision maths


def test_sections_chain_into_closed_counter_clockwise_polygons() -> None:
    square = np.array([[[0, 0], [1, 0]], [[1, 1], [1, 0]], [[1, 1], [0, 1]], [[0, 0], [0, 1]]], float)
    section = chain_segments(square)
    assert len(section.polygons) == 1 and section.chains == []
    assert signed_area(section.polygons[0]) == pytest.approx(1.0)
    open_l = np.array([[[0, 0], [2, 0]], [[2, 0], [2, 2]]], float)
    section = chain_segments(open_l)
    assert section.polygons == [] and len(section.chains) == 1 and len(section.chains[0]) == 3
    grid = occupancy_grid(chain_segments(square), cell=0.5, margin=0.5)
    assert grid.origin == (-0.5, -0.5) and grid.occupancy.shape == (4, 4)
    assert grid.occupancy[1:3, 1:3].all() and not grid.occupancy[0].any()


# ---------------------------------------------------------------- the shipped levels


def test_shipped_levels_are_discovered_as_blend_sources() -> None:
    jobs = {job.name: job for job in level_discover.discover(REPO / "assets_src")}
    assert set(jobs) == {"cellblock", "hangar"}
    for job in jobs.values():
        # the .blend's bytes, and every image it may name (a worker without the tree bakes the same)
        textures = REPO / "assets_src" / "textures"
        assert job.inputs[0].name == f"{job.name}.blend"
        assert set(job.inputs[1:]) == {p for p in textures.rglob("*.png")} | set(job.inputs[0].parent.glob("*.png"))
    outputs = {job.output for job in texture_discover.discover(REPO / "assets_src")}
    for name, (meta, _) in ((n, level_bake.bake(j, BuildWarnings())) for n, j in jobs.items()):
        assert meta["source"] == f"{name}.blend"
        assert "textures/metal_plate.swpak" in meta["textures"] and set(meta["textures"]) <= outputs, name


def test_shipped_levels_collision_is_closed(shipped) -> None:
    for name, (meta, arrays) in shipped.items():
        info = meta["collision"]
        assert info["open_chains"] == 0, name
        assert info["polygons"] >= 10, name
        ranges = arrays["collision.polygon_ranges"]
        assert len(arrays["collision.segments"]) == int(ranges[:, 1].sum())
        points = arrays["collision.polygon_points"].astype(float)
        for start, count in ranges:
            assert signed_area(points[start : start + count]) > 0.01


def test_shipped_levels_entities_are_known_and_complete(shipped) -> None:
    for meta, _ in shipped.values():
        types = [e["type"] for e in meta["entities"]]
        assert set(types) <= set(ENTITY_TYPES)
        assert types.count("player_start") == 1 and "exit" in types and "elevator" in types
        assert all(abs(e["position"][2]) < 1e-6 for e in meta["entities"]), "play plane z = 0"
    cell = shipped["cellblock"][0]["entities"]
    assert {"keycard_red"} <= {e["properties"].get("item") for e in cell}
    assert {"red", "none"} <= {e["properties"].get("key") for e in cell if e["type"] == "door"}
    hangar = shipped["hangar"][0]["entities"]
    assert "keycard_blue" in {e["properties"].get("item") for e in hangar}
    assert "blue" in {e["properties"].get("key") for e in hangar if e["type"] == "door"}
    assert sum(e["type"] == "crate" for e in hangar) >= 3


def test_shipped_levels_player_starts_on_a_floor(shipped) -> None:
    for name, (meta, arrays) in shipped.items():
        start = next(e for e in meta["entities"] if e["type"] == "player_start")
        info = meta["collision"]
        grid = arrays["collision.grid"]
        col = int((start["position"][0] - info["grid_origin"][0]) // info["cell"])
        row = int((start["position"][1] - info["grid_origin"][1]) // info["cell"])
        assert grid[row - 1, col] == 1 and grid[row, col] == 0 and grid[row + 2, col] == 0, name


def test_shipped_levels_lights_and_batches(shipped) -> None:
    for meta, arrays in shipped.values():
        types = [light["type"] for light in meta["lights"]]
        assert types.count("directional") == 1 and types.count("spot") >= 3
        key = next(light for light in meta["lights"] if light["type"] == "directional")
        assert key["shadow"] is True
        static = arrays["batches"][arrays["batches"][:, 5] == -1]
        assert len(static) == len(set(static[:, 4].tolist())) <= 10  # one per material
        assert all(m["normal_texture"] for m in meta["materials"] if m["base_color_texture"])
        assert {"MainCamera", "Overview"} <= {c["name"] for c in meta["cameras"]}


def test_level_bake_is_deterministic() -> None:
    job = next(j for j in level_discover.discover(REPO / "assets_src") if j.name == "cellblock")
    first = encode_pack(*level_bake.bake(job, BuildWarnings()))
    second = encode_pack(*level_bake.bake(job, BuildWarnings()))
    assert first == second


def test_generator_writes_the_levels_as_gltf(tmp_path: Path) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location("generate_levels", REPO / "assets_src" / "generate_levels.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main([str(tmp_path)])
    doc = json.loads((tmp_path / "levels" / "cellblock" / "cellblock.gltf").read_text())
    assert doc["extensionsRequired"] == ["KHR_lights_punctual"]
    assert math.isclose(doc["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"], 2.2 * 683)


@needs_real
def test_changing_a_texture_rebuilds_the_levels_that_use_it_only(tmp_path: Path) -> None:
    from PIL import Image

    from tools.asset_compiler import jobs as registry
    from tools.asset_compiler.build import build

    src = tmp_path / "src"
    shutil.copytree(REAL / "blender_level", src / "levels" / "bricks")
    shutil.copytree(REAL / "khronos_Cameras", src / "levels" / "plain")
    for path in src.rglob("*"):
        path.chmod(0o755 if path.is_dir() else 0o644)
    bricks = src / "levels" / "bricks" / "level.gltf"
    doc = json.loads(bricks.read_text())
    _node(doc, "Door_Red")["extras"]["key"] = "none"  # the scene has no red keycard: a level rule
    bricks.write_text(json.dumps(doc))
    saved = dict(registry.IMPORTERS)
    registry.IMPORTERS.clear()
    registry.IMPORTERS.update(texture="tools.asset_compiler.texture", level="tools.asset_compiler.level")
    try:
        build(src, tmp_path / "out", jobs=1)
        image = src / "levels" / "bricks" / "brick_albedo.png"
        with Image.open(image) as im:
            edited = im.convert("RGB")
        edited.putpixel((0, 0), (255, 0, 0))
        edited.save(image)
        report = build(src, tmp_path / "out", jobs=1)
    finally:
        registry.IMPORTERS.clear()
        registry.IMPORTERS.update(saved)
    rebuilt = sorted(r.job.output for r in report.results if r.status == "built")
    assert rebuilt == ["levels/bricks.swpak", "textures/levels/bricks/brick_albedo.swpak"]
