"""The level importer's own glTF decoder: real Khronos samples bake to the geometry their
files describe, every core feature decodes, and every bad file is one line, exit 1."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from game.errors import LimitError
from tests.tools.asset_compiler.level.gltf_samples import (
    QUAD_INDICES,
    QUAD_NORMALS,
    QUAD_POSITIONS,
    QUAD_UVS,
    GltfBuilder,
    quad_level,
)
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.level import bake as level_bake

REPO = Path(__file__).resolve().parents[4]
REAL = Path("/work/shared/gltf_real")
if not REAL.is_dir():
    REAL = REPO.parent / "shared" / "gltf_real"
needs_real = pytest.mark.skipif(not REAL.is_dir(), reason="shared/gltf_real is not here")


def bake(path: Path) -> tuple[dict, dict, list[str]]:
    warnings = BuildWarnings()
    meta, arrays = level_bake.bake_file(path, warnings)
    return meta, arrays, warnings.lines


def rows(array: np.ndarray, digits: int = 5) -> list[tuple[float, ...]]:
    """Sorted, rounded rows: geometry compared as a set of vertices, order aside."""
    return sorted({tuple(np.round(r, digits) + 0.0) for r in np.asarray(array, np.float64).tolist()})


def raw_floats(path: Path, doc: dict, accessor: int, width: int = 3) -> np.ndarray:
    """A tightly packed FLOAT accessor read straight from its .bin, the test's own way."""
    acc = doc["accessors"][accessor]
    view = doc["bufferViews"][acc["bufferView"]]
    blob = (path.parent / doc["buffers"][view["buffer"]]["uri"]).read_bytes()
    offset = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    return np.frombuffer(blob, "<f4", acc["count"] * width, offset).reshape(-1, width).astype(np.float64)


def world_triangles(arrays: dict) -> np.ndarray:
    """(m, 3, 3) triangle corners of every batch."""
    out = []
    for first, count, first_vertex, _, _, _ in arrays["batches"]:
        faces = arrays["index"][first : first + count].reshape(-1, 3).astype(np.int64) + first_vertex
        out.append(arrays["vertex.position"][faces])
    return np.concatenate(out).astype(np.float64)


def face_normals(arrays: dict) -> np.ndarray:
    tri = world_triangles(arrays)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


# ---------------------------------------------------------------- real Khronos samples


@needs_real
def test_sparse_accessor_sample_bakes_its_substituted_positions() -> None:
    path = REAL / "khronos_SimpleSparseAccessor" / "SimpleSparseAccessor.gltf"
    doc = json.loads(path.read_text())
    blob = (path.parent / "SimpleSparseAccessor.bin").read_bytes()
    expected = raw_floats(path, doc, 1)
    sparse = doc["accessors"][1]["sparse"]
    views = doc["bufferViews"]
    where = np.frombuffer(blob, "<u2", sparse["count"], views[sparse["indices"]["bufferView"]]["byteOffset"])
    values = np.frombuffer(blob, "<f4", sparse["count"] * 3, views[sparse["values"]["bufferView"]]["byteOffset"])
    expected[where] = values.reshape(-1, 3)
    assert expected[:, 1].max() == 4.0  # the Khronos sample lifts three vertices to y = 4
    meta, arrays, _ = bake(path)
    assert rows(arrays["vertex.position"]) == rows(expected)
    assert meta["bounds"] == [doc["accessors"][1]["min"], doc["accessors"][1]["max"]]
    assert meta["stats"]["triangles"] == 12


@needs_real
def test_simple_morph_sample_bakes_the_shape_of_its_default_weights() -> None:
    path = REAL / "khronos_SimpleMorph" / "SimpleMorph.gltf"
    doc = json.loads(path.read_text())
    primitive = doc["meshes"][0]["primitives"][0]
    weights = doc["meshes"][0]["weights"]
    assert weights == [0.5, 0.5]
    expected = raw_floats(path, doc, primitive["attributes"]["POSITION"])
    for weight, target in zip(weights, primitive["targets"], strict=True):
        expected += weight * raw_floats(path, doc, target["POSITION"])
    meta, arrays, _ = bake(path)
    assert rows(arrays["vertex.position"]) == rows(expected)
    assert meta["bounds"][1][1] == pytest.approx(1.5) and meta["stats"]["triangles"] == 1


@needs_real
def test_interleaved_sample_bakes_the_pairs_its_stride_describes() -> None:
    path = REAL / "khronos_BoxInterleaved" / "BoxInterleaved.gltf"
    doc = json.loads(path.read_text())
    attributes = doc["meshes"][0]["primitives"][0]["attributes"]
    view = doc["bufferViews"][doc["accessors"][attributes["POSITION"]]["bufferView"]]
    assert view["byteStride"] == 24
    blob = (path.parent / doc["buffers"][0]["uri"]).read_bytes()
    start = view["byteOffset"]
    interleaved = np.frombuffer(blob, "<f4", 24 * 6, start).reshape(24, 6).astype(np.float64)
    normal_first = doc["accessors"][attributes["NORMAL"]].get("byteOffset", 0) == 0
    normals, positions = (
        (interleaved[:, :3], interleaved[:, 3:]) if normal_first else (interleaved[:, 3:], interleaved[:, :3])
    )
    # the file places the mesh under a node that turns it -90 degrees about x: (x, y, z) -> (x, z, -y)
    placed = np.column_stack([positions[:, 0], positions[:, 2], -positions[:, 1]])
    placed_normals = np.column_stack([normals[:, 0], normals[:, 2], -normals[:, 1]])
    meta, arrays, _ = bake(path)
    baked = np.column_stack([arrays["vertex.position"], arrays["vertex.normal"]])
    assert rows(baked) == rows(np.column_stack([placed, placed_normals]))
    assert meta["stats"] == {"vertices": 24, "triangles": 12, "batches": 1}


@needs_real
def test_draco_box_decodes_to_the_same_box_as_the_uncompressed_one() -> None:
    meta, arrays, warnings = bake(REAL / "khronos_Box_draco" / "Box.glb")
    assert warnings == []
    assert meta["stats"] == {"vertices": 24, "triangles": 12, "batches": 1}
    assert meta["bounds"] == [[-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]]
    plain_meta, plain, _ = bake(REAL / "khronos_BoxInterleaved" / "BoxInterleaved.gltf")
    assert rows(arrays["vertex.position"], 3) == rows(plain["vertex.position"], 3)
    assert rows(arrays["vertex.normal"], 3) == rows(plain["vertex.normal"], 3)
    # every face's winding agrees with the normals the file gives its corners
    tri = world_triangles(arrays)
    corner_normals = arrays["vertex.normal"][arrays["index"].reshape(-1, 3)[:, 0]]
    assert np.all(np.einsum("ij,ij->i", face_normals(arrays), corner_normals) > 0.99)
    assert len(tri) == 12
    assert meta["materials"][0]["name"] == "Red"


@needs_real
def test_smooth_normals_of_the_file_are_baked_not_recomputed() -> None:
    path = REAL / "blenderio_02_suzanne" / "02_suzanne.gltf"
    doc = json.loads(path.read_text())
    attributes = doc["meshes"][0]["primitives"][0]["attributes"]
    positions = raw_floats(path, doc, attributes["POSITION"])
    normals = raw_floats(path, doc, attributes["NORMAL"])
    uvs = raw_floats(path, doc, attributes["TEXCOORD_0"], 2)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    _, arrays, _ = bake(path)
    baked_corners = np.column_stack([arrays["vertex.position"] - doc["nodes"][1]["translation"], arrays["vertex.uv"]])
    file_corners = np.column_stack([positions, uvs])
    same_corner = np.abs(baked_corners[:, None, :] - file_corners[None, :, :]).max(axis=2) < 1e-5
    assert same_corner.any(axis=1).all()
    # each baked normal is one of the file's normals at that corner (hard edges keep several)
    gap = np.abs(arrays["vertex.normal"][:, None, :] - normals[None, :, :]).max(axis=2)
    worst = np.where(same_corner, gap, np.inf).min(axis=1).max()
    assert worst < 1e-6  # Blender's smooth normals, not ones made again from the faces


def test_tilted_normals_of_a_flat_quad_are_kept(tmp_path: Path) -> None:
    builder = GltfBuilder()
    tilted = np.tile(np.array([0.6, 0.0, 0.8], np.float32), (4, 1))
    builder.node(
        mesh=builder.mesh(
            [
                builder.quad(
                    attributes={"POSITION": builder.accessor(QUAD_POSITIONS), "NORMAL": builder.accessor(tilted)}
                )
            ]
        )
    )
    _, arrays, _ = bake(builder.write_gltf(tmp_path / "tilted.gltf"))
    assert np.allclose(arrays["vertex.normal"], [0.6, 0.0, 0.8], atol=1e-6)


@needs_real
def test_a_required_extension_the_bake_lacks_is_refused_by_name() -> None:
    path = REAL / "AnimateAllTheThings_UnityGLTF" / "24_animation_pointer.gltf"
    with pytest.raises(SourceError) as err:
        bake(path)
    assert str(err.value).startswith(f"{path}: requires extension KHR_materials_unlit, which the level bake")
    assert "\n" not in str(err.value)


# ---------------------------------------------------------------- core features, crafted


def test_triangle_fans_and_strips_decode_in_the_spec_order(tmp_path: Path) -> None:
    builder = GltfBuilder()
    fan = builder.accessor(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [-1, 1, 0]], np.float32))
    # a strip of 6 vertices is 4 triangles, every other one wound the other way round
    strip_positions = np.array([[0, 3, 0], [0, 2, 0], [1, 3, 0], [1, 2, 0], [2, 3, 0], [2, 2, 0]], np.float32)
    strip = builder.accessor(strip_positions)
    builder.node(mesh=builder.mesh([{"attributes": {"POSITION": fan}, "mode": 6}]), name="Fan")
    builder.node(mesh=builder.mesh([{"attributes": {"POSITION": strip}, "mode": 5}]), name="Strip")
    meta, arrays, warnings = bake(builder.write_gltf(tmp_path / "modes.gltf"))
    assert warnings == [] and meta["stats"]["triangles"] == 3 + 4
    # one winding throughout: every face faces +z, as the fan and the strip's first triangle do
    assert np.allclose(face_normals(arrays), face_normals(arrays)[0]) and face_normals(arrays)[0, 2] == 1
    assert meta["bounds"] == [[-1.0, 0.0, 0.0], [2.0, 3.0, 0.0]]
    corners = rows(world_triangles(arrays).reshape(-1, 3))
    assert rows(np.array([[-1, 1, 0], [0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])) == [c for c in corners if c[1] <= 1]


def test_points_and_lines_are_skipped_with_a_warning(tmp_path: Path) -> None:
    builder = GltfBuilder()
    lines = builder.accessor(QUAD_POSITIONS)
    builder.node(mesh=builder.mesh([builder.quad(), {"attributes": {"POSITION": lines}, "mode": 1}], name="Rail"))
    path = builder.write_gltf(tmp_path / "lines.gltf")
    meta, _, warnings = bake(path)
    assert meta["stats"]["triangles"] == 2
    assert warnings == [f"{path}: warning: mesh 0 'Rail' primitive 1: LINES are not drawn in levels; skipped"]


def test_normalized_integer_uvs_are_scaled_to_zero_one(tmp_path: Path) -> None:
    builder = GltfBuilder()
    uv8 = builder.accessor(np.round(QUAD_UVS * 255 * 0.5).astype(np.uint8), normalized=True)
    builder.node(
        mesh=builder.mesh([builder.quad(attributes={"POSITION": builder.accessor(QUAD_POSITIONS), "TEXCOORD_0": uv8})])
    )
    _, arrays, _ = bake(builder.write_gltf(tmp_path / "uv.gltf"))
    assert rows(arrays["vertex.uv"]) == rows(np.round(QUAD_UVS * 255 * 0.5) / 255)


def test_mesh_quantization_positions_and_normals(tmp_path: Path) -> None:
    builder = GltfBuilder()
    builder.doc["extensionsUsed"] = builder.doc["extensionsRequired"] = ["KHR_mesh_quantization"]
    attributes = {
        "POSITION": builder.accessor((QUAD_POSITIONS * 32767).astype(np.int16), normalized=True),
        "NORMAL": builder.accessor((QUAD_NORMALS * 127).astype(np.int8), normalized=True),
        "TEXCOORD_0": builder.accessor((QUAD_UVS * 4).astype(np.uint16)),  # whole texels, not normalized
    }
    prim = {"attributes": attributes, "indices": builder.accessor(QUAD_INDICES)}
    # the node's scale and translation dequantize, as glTF exporters write it
    builder.node(mesh=builder.mesh([prim]), scale=[4.0, 2.0, 1.0], translation=[-2.0, 0.0, 0.0])
    meta, arrays, _ = bake(builder.write_gltf(tmp_path / "quantized.gltf"))
    assert meta["bounds"] == [[-2.0, 0.0, 0.0], [2.0, 2.0, 0.0]]
    assert np.allclose(arrays["vertex.normal"], [0, 0, 1])
    assert rows(arrays["vertex.uv"]) == rows(QUAD_UVS * 4)
    # without the extension in extensionsUsed the same file is not valid glTF
    del builder.doc["extensionsUsed"], builder.doc["extensionsRequired"]
    path = builder.write_gltf(tmp_path / "plain" / "quantized.gltf")
    with pytest.raises(SourceError) as err:
        bake(path)
    needs = "POSITION is VEC3 SHORT normalized, which needs KHR_mesh_quantization in extensionsUsed"
    assert str(err.value) == f"{path}: mesh 0 primitive 0: {needs}"


def test_sparse_accessor_without_a_buffer_view_starts_from_zeros(tmp_path: Path) -> None:
    builder = GltfBuilder()
    sparse = {
        "count": 2,
        "indices": {"bufferView": builder.view(np.array([1, 2], np.uint8).tobytes()), "componentType": 5121},
        "values": {"bufferView": builder.view(np.array([[3, 0, 0], [3, 5, 0]], np.float32).tobytes())},
    }
    positions = builder.raw_accessor(componentType=5126, count=3, type="VEC3", sparse=sparse)
    builder.node(mesh=builder.mesh([{"attributes": {"POSITION": positions}}]))
    meta, arrays, _ = bake(builder.write_gltf(tmp_path / "sparse.gltf"))
    assert rows(arrays["vertex.position"]) == rows(np.array([[0, 0, 0], [3, 0, 0], [3, 5, 0]]))


def test_morph_normals_and_a_nodes_own_weights(tmp_path: Path) -> None:
    builder = GltfBuilder()
    lift = builder.accessor(np.tile(np.array([0, 0, 2], np.float32), (4, 1)))
    tilt = builder.accessor(np.tile(np.array([1, 0, -1], np.float32), (4, 1)))  # (0, 0, 1) -> (1, 0, 0) at 1
    shift = builder.accessor(np.tile(np.array([0.5, 0], np.float32), (4, 1)))
    target = {"POSITION": lift, "NORMAL": tilt, "TEXCOORD_0": shift}
    mesh = builder.mesh([builder.quad(targets=[target])], weights=[0.25])
    builder.node(mesh=mesh, name="Default")
    builder.node(mesh=mesh, name="Own", weights=[1.0], translation=[5.0, 0.0, 0.0])
    meta, arrays, _ = bake(builder.write_gltf(tmp_path / "morph.gltf"))
    positions = arrays["vertex.position"]
    default, own = positions[:, 0] < 2.5, positions[:, 0] >= 2.5
    assert np.allclose(positions[default, 2], 0.5) and np.allclose(positions[own, 2], 2.0)
    normals = arrays["vertex.normal"]
    assert np.allclose(normals[own], [1, 0, 0], atol=1e-6)
    expected = np.array([0.25, 0, 0.75]) / np.linalg.norm([0.25, 0, 0.75])
    assert np.allclose(normals[default], expected, atol=1e-6)
    assert rows(arrays["vertex.uv"][own]) == rows(QUAD_UVS + [0.5, 0])


def test_interleaved_embedded_and_binary_files_agree(tmp_path: Path) -> None:
    builder = GltfBuilder()
    interleaved = np.concatenate([QUAD_POSITIONS, QUAD_UVS], axis=1).astype(np.float32)  # 20-byte rows
    view = builder.view(np.concatenate([interleaved, np.zeros((4, 1), np.float32)], axis=1).tobytes(), stride=24)
    pos = builder.raw_accessor(bufferView=view, componentType=5126, count=4, type="VEC3")
    uv = builder.raw_accessor(bufferView=view, byteOffset=12, componentType=5126, count=4, type="VEC2")
    builder.node(
        mesh=builder.mesh(
            [{"attributes": {"POSITION": pos, "TEXCOORD_0": uv}, "indices": builder.accessor(QUAD_INDICES)}]
        )
    )
    separate = bake(builder.write_gltf(tmp_path / "a" / "level.gltf"))[1]
    embedded = bake(builder.write_gltf(tmp_path / "b" / "level.gltf", embed=True))[1]
    binary = bake(builder.write_glb(tmp_path / "c" / "level.glb"))[1]
    for arrays in (embedded, binary):
        assert all(np.array_equal(arrays[k], separate[k]) for k in separate)
    assert rows(separate["vertex.uv"]) == rows(QUAD_UVS) and rows(separate["vertex.position"]) == rows(QUAD_POSITIONS)


def _draco_quad(tmp_path: Path, corrupt: bool = False) -> Path:
    import DracoPy

    stream = DracoPy.encode(
        QUAD_POSITIONS,
        QUAD_INDICES.reshape(-1, 3).astype(np.uint32),
        normals=QUAD_NORMALS.astype(np.float64),
        preserve_order=True,
    )
    decoded = DracoPy.decode(stream)
    ids = {a["attribute_type"]: a["unique_id"] for a in decoded.attributes}  # 0: position, 1: normal
    if corrupt:
        stream = stream[:4] + bytes(range(7, len(stream) + 3))
    builder = GltfBuilder()
    builder.doc["extensionsUsed"] = builder.doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    pos = builder.raw_accessor(componentType=5126, count=4, type="VEC3")
    nrm = builder.raw_accessor(componentType=5126, count=4, type="VEC3")
    ind = builder.raw_accessor(componentType=5123, count=6, type="SCALAR")
    extension = {"bufferView": builder.view(stream), "attributes": {"POSITION": ids[0], "NORMAL": ids[1]}}
    prim = {
        "attributes": {"NORMAL": nrm, "POSITION": pos},
        "indices": ind,
        "extensions": {"KHR_draco_mesh_compression": extension},
    }
    builder.node(mesh=builder.mesh([prim]), translation=[0.0, 0.0, 1.0])
    return builder.write_glb(tmp_path / "draco.glb")


def test_draco_primitive_decodes_and_a_broken_stream_is_refused(tmp_path: Path) -> None:
    meta, arrays, _ = bake(_draco_quad(tmp_path))
    assert rows(arrays["vertex.position"], 3) == rows(QUAD_POSITIONS + [0, 0, 1], 3)
    assert meta["stats"]["triangles"] == 2 and np.allclose(arrays["vertex.normal"], [0, 0, 1], atol=1e-3)
    path = _draco_quad(tmp_path / "bad", corrupt=True)
    with pytest.raises(SourceError) as err:
        bake(path)
    assert str(err.value).startswith(
        f"{path}: mesh 0 primitive 0: KHR_draco_mesh_compression: bufferView 0 is not a Draco mesh"
    )


# ---------------------------------------------------------------- refusals, one line each


def _edit(**changes):
    """A quad level with its JSON edited by ``changes(doc)`` functions."""

    def make(tmp_path: Path) -> Path:
        builder = quad_level()
        for change in changes.values():
            change(builder)
        return builder.write_gltf(tmp_path / "bad" / "bad.gltf")

    return make


def _sparse(builder: GltfBuilder, indices: list[int]) -> None:
    builder.doc["accessors"][0]["sparse"] = {
        "count": len(indices),
        "indices": {"bufferView": builder.view(np.array(indices, np.uint16).tobytes()), "componentType": 5123},
        "values": {"bufferView": builder.view(np.zeros((len(indices), 3), np.float32).tobytes())},
    }


def _truncated_bin(tmp_path: Path) -> Path:
    path = quad_level().write_gltf(tmp_path / "bad" / "bad.gltf")
    bin_file = path.with_suffix(".bin")
    bin_file.write_bytes(bin_file.read_bytes()[:-10])
    return path


def _glb_version(tmp_path: Path) -> Path:
    path = quad_level().write_glb(tmp_path / "bad" / "bad.glb")
    raw = bytearray(path.read_bytes())
    raw[4:8] = struct.pack("<I", 1)
    path.write_bytes(bytes(raw))
    return path


def _set(key: str, value, table: str = "accessors", index: int = 0):
    return lambda b: b.doc[table][index].__setitem__(key, value)


def _prim(key: str, value):
    return lambda b: b.doc["meshes"][0]["primitives"][0].__setitem__(key, value)


def _missing_bin(tmp_path: Path) -> Path:
    path = quad_level().write_gltf(tmp_path / "bad" / "bad.gltf")
    path.with_suffix(".bin").unlink()
    return path


def _bad_data_uri(tmp_path: Path) -> Path:
    path = quad_level().write_gltf(tmp_path / "bad" / "bad.gltf", embed=True)
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] = doc["buffers"][0]["uri"][:-3] + "!!!"
    path.write_text(json.dumps(doc))
    return path


BAD = [
    (
        "sparse index past count",
        _edit(s=lambda b: _sparse(b, [1, 7])),
        "accessor 0: sparse: indices must increase strictly and stay below 4",
    ),
    (
        "sparse not increasing",
        _edit(s=lambda b: _sparse(b, [2, 1])),
        "accessor 0: sparse: indices must increase strictly and stay below 4",
    ),
    (
        "sparse count over count",
        _edit(s=lambda b: _sparse(b, [0, 1, 2, 3, 3])),
        "accessor 0: sparse: count 5 is more than the accessor's 4 elements",
    ),
    ("short .bin", _truncated_bin, "buffer 0: byteLength is 140, but 'bad.bin' holds only 130 bytes"),
    ("missing .bin", _missing_bin, "buffer 0: cannot read 'bad.bin': No such file or directory"),
    (
        "view past buffer",
        _edit(v=_set("byteLength", 400, "bufferViews")),
        "bufferView 0: bytes 0..400 run past the end of buffer 0 (140 bytes)",
    ),
    (
        "view stride too big",
        _edit(v=_set("byteStride", 256, "bufferViews")),
        "bufferView 0: byteStride 256 must be a multiple of 4 from 4 to 252",
    ),
    (
        "offset misaligned",
        _edit(a=_set("byteOffset", 2)),
        "accessor 0: byteOffset 2 is not a multiple of its component size 4",
    ),
    (
        "unknown componentType",
        _edit(a=_set("componentType", 5130)),
        "accessor 0: componentType 5130 is not one of 5120, 5121, 5122, 5123, 5125, 5126",
    ),
    ("normalized float", _edit(a=_set("normalized", True)), "accessor 0: a FLOAT accessor cannot be normalized"),
    ("count not a number", _edit(a=_set("count", "4")), "accessor 0: 'count' = '4' must be a whole number >= 1"),
    (
        "float indices",
        _edit(p=_prim("indices", 0)),
        "mesh 0 primitive 0: indices accessor 0 must be SCALAR unsigned integers",
    ),
    (
        "indices not a multiple of 3",
        _edit(a=_set("count", 5, index=3)),
        "mesh 0 primitive 0: TRIANGLES with 5 indices, not a multiple of 3",
    ),
    (
        "attribute counts differ",
        _edit(a=_set("count", 3, index=2)),
        "mesh 0 primitive 0: its attributes have different counts (3, 4)",
    ),
    (
        "attribute accessor missing",
        _edit(p=_prim("attributes", {"POSITION": 9})),
        "mesh 0 primitive 0 POSITION: accessor 9 does not exist (4 in the file)",
    ),
    ("unknown mode", _edit(p=_prim("mode", 7)), "mesh 0 primitive 0: mode 7 is not a glTF primitive mode (0-6)"),
    (
        "material missing",
        _edit(p=_prim("material", 3)),
        "mesh 0 primitive 0: material 3 does not exist (0 in the file)",
    ),
    ("weights without targets", _edit(m=_set("weights", [1.0], "meshes")), "mesh 0: 1 weights for 0 morph targets"),
    ("bad data: URI", _bad_data_uri, "buffer 0: its data: URI is not valid base64"),
    (
        "non-finite translation",
        _edit(n=_set("translation", [0, 1e400, 0], "nodes")),
        "node Quad: translation must be finite numbers",
    ),
    (
        "zero rotation",
        _edit(n=_set("rotation", [0, 0, 0, 0], "nodes")),
        "node Quad: rotation must be a unit quaternion, not zero",
    ),
    ("glb version 1", _glb_version, "GLB container version 1; only version 2 is read"),
    (
        "huge integer weight",
        _edit(m=_set("weights", [10**400], "meshes")),
        "mesh 0: weights must be an array of finite numbers",
    ),
    ("huge integer scale", _edit(n=_set("scale", [1, 10**400, 1], "nodes")), "node Quad: scale must be finite numbers"),
]


@pytest.mark.parametrize("make,message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_files_are_one_line_naming_the_file_and_the_object(tmp_path: Path, make, message: str) -> None:
    path = make(tmp_path)
    with pytest.raises(SourceError) as err:
        bake(path)
    assert str(err.value) == f"{path}: {message}"


def test_an_accessor_of_zeros_is_limited(tmp_path: Path) -> None:
    builder = quad_level()
    builder.raw_accessor(componentType=5126, count=10**9, type="VEC3")
    path = builder.write_gltf(tmp_path / "huge.gltf")
    with pytest.raises(LimitError, match=r"accessor 4: 1000000000 elements of 12 bytes exceed the 256 MiB limit"):
        bake(path)


def _cli_bad_levels(src: Path) -> dict[str, tuple[Path, str]]:
    """The five refusals of issue 11 item 7, each a level folder of its own."""
    out: dict[str, tuple[Path, str]] = {}

    def level(name: str, builder: GltfBuilder, glb: bool = False) -> Path:
        path = src / "levels" / name / f"{name}.{'glb' if glb else 'gltf'}"
        return builder.write_glb(path) if glb else builder.write_gltf(path)

    builder = quad_level()
    builder.doc["meshes"][0]["primitives"][0]["indices"] = builder.accessor(np.array([0, 1, 2, 0, 2, 14], np.uint16))
    out["index"] = (level("index", builder), "mesh 0 primitive 0: index 14 (at position 5) is past its 4 vertices")
    builder = quad_level()
    builder.doc["accessors"][0]["byteOffset"] = 24
    out["past_view"] = (
        level("past_view", builder),
        "accessor 0: 4 elements from byte 24 need 72 bytes of bufferView 0, which has 48",
    )
    builder = quad_level()
    builder.doc["extensionsUsed"] = builder.doc["extensionsRequired"] = ["KHR_lights_punctual", "EXT_mystery_meshes"]
    out["extension"] = (level("extension", builder), "requires extension EXT_mystery_meshes, which the level bake")
    builder = quad_level()
    builder.doc["bufferViews"][0]["byteStride"] = 8
    out["stride"] = (
        level("stride", builder),
        "accessor 0: bufferView 0's byteStride 8 is less than one VEC3 FLOAT element (12 bytes)",
    )
    path = level("truncated", quad_level(), glb=True)
    full = path.read_bytes()
    path.write_bytes(full[:-16])
    out["truncated"] = (path, f"truncated GLB: the header says {len(full)} bytes, the file has {len(full) - 16}")
    return out


def test_bad_gltf_levels_through_the_cli_are_one_line_each_and_exit_1(tmp_path: Path) -> None:
    src = tmp_path / "src"
    bad = _cli_bad_levels(src)
    result = subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", "build", str(src), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    assert result.returncode == 1
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    lines = result.stderr.splitlines()
    for name, (path, message) in bad.items():
        mine = [line for line in lines if str(path.parent) in line]
        assert len(mine) == 1, (name, lines)
        assert mine[0].startswith(f"{path}: {message}"), (name, mine[0])
    assert f"{len(bad)} failed" in result.stderr
    assert not list((tmp_path / "out").rglob("*.swpak"))
