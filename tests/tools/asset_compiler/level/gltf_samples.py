"""A small glTF 2.0 writer for tests: crafted files with exactly the feature (or the fault) wanted."""

from __future__ import annotations

import base64
import copy
import json
import struct
from pathlib import Path
from typing import Any

import numpy as np

COMPONENT_TYPES = {"i1": 5120, "u1": 5121, "i2": 5122, "u2": 5123, "u4": 5125, "f4": 5126}
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}

# a unit quad in the z = 0 plane, two triangles, +z normals
QUAD_POSITIONS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
QUAD_NORMALS = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
QUAD_UVS = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
QUAD_INDICES = np.array([0, 1, 2, 0, 2, 3], np.uint16)


class GltfBuilder:
    """Accumulates one binary buffer and the JSON that describes it."""

    def __init__(self) -> None:
        self.doc: dict[str, Any] = {
            "asset": {"version": "2.0", "generator": "sweetwater tests"},
            "scene": 0,
            "scenes": [{"nodes": []}],
            "nodes": [],
            "meshes": [],
            "accessors": [],
            "bufferViews": [],
            "buffers": [],
        }
        self.blob = bytearray()

    def view(self, data: bytes, stride: int | None = None) -> int:
        """A buffer view over ``data`` (4-byte aligned)."""
        self.blob += b"\0" * (-len(self.blob) % 4)
        view: dict[str, Any] = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(data)}
        if stride is not None:
            view["byteStride"] = stride
        self.blob += data
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, array: np.ndarray, normalized: bool = False, **extra: Any) -> int:
        """A tightly packed accessor holding ``array`` ((n,) scalars or (n, k) vectors)."""
        array = np.ascontiguousarray(array)
        width = 1 if array.ndim == 1 else array.shape[1]
        entry: dict[str, Any] = {
            "bufferView": self.view(array.astype(array.dtype.newbyteorder("<")).tobytes()),
            "componentType": COMPONENT_TYPES[array.dtype.str[1:]],
            "count": len(array),
            "type": TYPES[width],
        }
        if normalized:
            entry["normalized"] = True
        if array.dtype.kind == "f" and len(array):
            lo = array.reshape(len(array), -1).min(axis=0)
            hi = array.reshape(len(array), -1).max(axis=0)
            entry["min"], entry["max"] = lo.tolist(), hi.tolist()
        entry.update(extra)
        self.doc["accessors"].append(entry)
        return len(self.doc["accessors"]) - 1

    def raw_accessor(self, **entry: Any) -> int:
        self.doc["accessors"].append(entry)
        return len(self.doc["accessors"]) - 1

    def mesh(self, primitives: list[dict[str, Any]], **extra: Any) -> int:
        self.doc["meshes"].append({"primitives": primitives, **extra})
        return len(self.doc["meshes"]) - 1

    def node(self, root: bool = True, **fields: Any) -> int:
        self.doc["nodes"].append(fields)
        index = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(index)
        return index

    def quad(self, **primitive: Any) -> dict[str, Any]:
        """A quad primitive (positions, normals, UVs, indices), fields overridable."""
        out = {
            "attributes": {
                "POSITION": self.accessor(QUAD_POSITIONS),
                "NORMAL": self.accessor(QUAD_NORMALS),
                "TEXCOORD_0": self.accessor(QUAD_UVS),
            },
            "indices": self.accessor(QUAD_INDICES),
        }
        out.update(primitive)
        return out

    def _document(self, uri: str | None) -> dict[str, Any]:
        doc = copy.deepcopy(self.doc)
        buffer: dict[str, Any] = {"byteLength": len(self.blob)}
        if uri is not None:
            buffer["uri"] = uri
        doc["buffers"] = [buffer]
        return doc

    def write_gltf(self, path: Path, embed: bool = False) -> Path:
        """``path`` (.gltf) with its buffer beside it as ``<stem>.bin``, or as a data: URI."""
        path.parent.mkdir(parents=True, exist_ok=True)
        if embed:
            uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.blob)).decode()
        else:
            uri = f"{path.stem}.bin"
            (path.parent / uri).write_bytes(bytes(self.blob))
        path.write_text(json.dumps(self._document(uri), indent=1))
        return path

    def write_glb(self, path: Path) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        text = json.dumps(self._document(None)).encode()
        text += b" " * (-len(text) % 4)
        blob = bytes(self.blob) + b"\0" * (-len(self.blob) % 4)
        body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(blob), b"BIN\0") + blob
        path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
        return path


def quad_level(**primitive: Any) -> GltfBuilder:
    """One node with the quad mesh: the smallest level there is."""
    builder = GltfBuilder()
    builder.node(mesh=builder.mesh([builder.quad(**primitive)]), name="Quad")
    return builder
