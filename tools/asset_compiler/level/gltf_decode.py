"""The project's glTF 2.0 geometry decoder: buffers, buffer views, accessors, primitives.

Everything is checked before it is read, the way FlatBuffers' verifier does it: each
buffer against its bytes, each buffer view against its buffer, each accessor (and its
sparse part) against its view, each index against the vertex count. A bad file is one
:class:`SourceError` naming the file and the object (``path: accessor 3: ...``), never a
traceback and never silently wrong numbers.

Decoded: .gltf with external or ``data:`` buffers and .glb; every component type,
byteStride, normalized integers, sparse accessors; TRIANGLES, TRIANGLE_STRIP and
TRIANGLE_FAN (points and lines are skipped with a warning); morph targets at the mesh's
(or the node's) default ``weights``; ``KHR_mesh_quantization``; and
``KHR_draco_mesh_compression`` (through DracoPy, imported only for such files). Any
other extension in ``extensionsRequired`` is refused by name.
"""

from __future__ import annotations

import base64
import binascii
import math
import urllib.parse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np

from game.errors import LimitError
from tools.asset_compiler.errors import BuildWarnings, SourceError

# what the level bake understands when a file says it cannot be read without it
SUPPORTED_REQUIRED = frozenset({"KHR_draco_mesh_compression", "KHR_mesh_quantization", "KHR_lights_punctual"})

# componentType -> (numpy dtype, GL name)
COMPONENTS: dict[int, tuple[str, str]] = {
    5120: ("<i1", "BYTE"),
    5121: ("<u1", "UNSIGNED_BYTE"),
    5122: ("<i2", "SHORT"),
    5123: ("<u2", "UNSIGNED_SHORT"),
    5125: ("<u4", "UNSIGNED_INT"),
    5126: ("<f4", "FLOAT"),
}
# accessor type -> (columns, rows); vectors are one column
SHAPES: dict[str, tuple[int, int]] = {
    "SCALAR": (1, 1),
    "VEC2": (1, 2),
    "VEC3": (1, 3),
    "VEC4": (1, 4),
    "MAT2": (2, 2),
    "MAT3": (3, 3),
    "MAT4": (4, 4),
}
INDEX_COMPONENTS = (5121, 5123, 5125)
MODES = {
    0: "POINTS",
    1: "LINES",
    2: "LINE_LOOP",
    3: "LINE_STRIP",
    4: "TRIANGLES",
    5: "TRIANGLE_STRIP",
    6: "TRIANGLE_FAN",
}
TRIANGLE_MODES = (4, 5, 6)

# (type, componentType, normalized) an attribute may have: the core spec's, and what
# KHR_mesh_quantization adds
F, B, UB, S, US = 5126, 5120, 5121, 5122, 5123
CORE_ATTRIBUTES: dict[str, set[tuple[str, int, bool]]] = {
    "POSITION": {("VEC3", F, False)},
    "NORMAL": {("VEC3", F, False)},
    "TANGENT": {("VEC4", F, False)},
    "TEXCOORD": {("VEC2", F, False), ("VEC2", UB, True), ("VEC2", US, True)},
}
QUANTIZED_ATTRIBUTES: dict[str, set[tuple[str, int, bool]]] = {
    "POSITION": {("VEC3", c, n) for c in (B, UB, S, US) for n in (False, True)},
    "NORMAL": {("VEC3", B, True), ("VEC3", S, True)},
    "TANGENT": {("VEC4", B, True), ("VEC4", S, True)},
    "TEXCOORD": {("VEC2", c, n) for c in (B, UB, S, US) for n in (False, True)},
}
CORE_TARGETS: dict[str, set[tuple[str, int, bool]]] = {
    "POSITION": {("VEC3", F, False)},
    "NORMAL": {("VEC3", F, False)},
    "TANGENT": {("VEC3", F, False)},
    "TEXCOORD": {("VEC2", F, False), *{("VEC2", c, True) for c in (B, UB, S, US)}},
}
QUANTIZED_TARGETS: dict[str, set[tuple[str, int, bool]]] = {
    "POSITION": {("VEC3", c, True) for c in (B, S)},
    "NORMAL": {("VEC3", c, True) for c in (B, S)},
    "TANGENT": {("VEC3", c, True) for c in (B, S)},
    "TEXCOORD": {("VEC2", c, n) for c in (B, UB, S, US) for n in (False, True)},
}
MORPHED = ("POSITION", "NORMAL", "TANGENT", "TEXCOORD_0")  # what the bake uses of a target

# an accessor with no bufferView is zeros the file does not pay for: cap what it may ask
MAX_ACCESSOR_BYTES = 256 << 20


# ---------------------------------------------------------------- small checked readers


def _is_int(value: Any) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


def _table(path: Path, doc: dict[str, Any], key: str) -> list[Any]:
    value = doc.get(key, [])
    if not isinstance(value, list):
        raise SourceError(path, None, f"'{key}' must be an array")
    return value


def _object(path: Path, table: list[Any], index: int, what: str) -> dict[str, Any]:
    item = table[index]
    if not isinstance(item, dict):
        raise SourceError(path, None, f"{what} {index} must be an object")
    return item


def _int(path: Path, obj: dict[str, Any], key: str, where: str, default: int | None = None, minimum: int = 0) -> int:
    value = obj.get(key, default)
    if value is None:
        raise SourceError(path, None, f"{where}: '{key}' is missing")
    if not _is_int(value) or value < minimum:
        raise SourceError(path, None, f"{where}: '{key}' = {value!r} must be a whole number >= {minimum}")
    return value


def _ref(path: Path, obj: dict[str, Any], key: str, table: Sequence[Any], where: str, what: str) -> int:
    value = obj.get(key)
    if not _is_int(value) or not 0 <= value < len(table):
        raise SourceError(path, None, f"{where}: {what} {value!r} does not exist ({len(table)} in the file)")
    return value


def _finite(value: Any) -> bool:
    """A JSON number that is a finite float (huge integers are not)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _name(obj: dict[str, Any], fallback: str) -> str:
    name = obj.get("name")
    return f"{fallback} '{name}'" if isinstance(name, str) and name else fallback


# ---------------------------------------------------------------- accessors


@dataclass(frozen=True)
class Accessor:
    """An accessor's checked layout: where its elements are and how to read them."""

    index: int
    component: int
    type: str
    count: int
    normalized: bool
    data: memoryview | None  # the buffer view's bytes; None: zeros
    offset: int  # of the first element within ``data``
    stride: int
    sparse: tuple[Any, ...] | None  # (count, indices as int64, values (data, offset))

    @property
    def width(self) -> int:
        columns, rows = SHAPES[self.type]
        return columns * rows

    def signature(self) -> tuple[str, int, bool]:
        return self.type, self.component, self.normalized


def element_size(component: int, kind: str) -> tuple[int, int]:
    """(bytes of one element, bytes between matrix columns): columns start on 4 bytes."""
    size = np.dtype(COMPONENTS[component][0]).itemsize
    columns, rows = SHAPES[kind]
    if columns == 1:
        return rows * size, rows * size
    column = (rows * size + 3) // 4 * 4
    return columns * column, column


class GltfData:
    """A glTF file's binary side, checked up front: buffers, views and accessors.

    Construction checks ``extensionsRequired``, loads every buffer and checks every
    buffer view and accessor against what it points into, so later reads cannot fail.
    """

    def __init__(self, path: Path, doc: dict[str, Any], glb_bin: bytes | None = None) -> None:
        self.path = Path(path)
        self.doc = doc
        self.glb_bin = glb_bin
        self._check_extensions()
        used = doc.get("extensionsUsed", [])
        self.quantized = isinstance(used, list) and "KHR_mesh_quantization" in used
        self.buffers = [self._load_buffer(i) for i in range(len(_table(self.path, doc, "buffers")))]
        views = _table(self.path, doc, "bufferViews")
        self.views = [self._check_view(i) for i in range(len(views))]
        accessors = _table(self.path, doc, "accessors")
        self.accessors = [self._check_accessor(i) for i in range(len(accessors))]
        self.meshes = _table(self.path, doc, "meshes")
        for index in range(len(self.meshes)):
            _object(self.path, self.meshes, index, "mesh")
        self._decoded: dict[int, np.ndarray] = {}

    def error(self, message: str) -> SourceError:
        return SourceError(self.path, None, message)

    def _check_extensions(self) -> None:
        required = self.doc.get("extensionsRequired", [])
        if not isinstance(required, list) or not all(isinstance(e, str) for e in required):
            raise self.error("'extensionsRequired' must be an array of names")
        unknown = [name for name in required if name not in SUPPORTED_REQUIRED]
        if unknown:
            names = ", ".join(unknown)
            raise self.error(
                f"requires extension{'s' if len(unknown) > 1 else ''} {names}, which the level bake does not "
                f"implement (it reads {', '.join(sorted(SUPPORTED_REQUIRED))})"
            )

    # ------------------------------------------------------------ buffers and views

    def _load_buffer(self, index: int) -> memoryview:
        table = self.doc["buffers"]
        buffer = _object(self.path, table, index, "buffer")
        where = f"buffer {index}"
        length = _int(self.path, buffer, "byteLength", where, minimum=1)
        uri = buffer.get("uri")
        if uri is None:
            if index != 0 or self.glb_bin is None:
                raise self.error(f"{where} has no uri, and only buffer 0 of a .glb may use its BIN chunk")
            data, origin = self.glb_bin, "the GLB BIN chunk"
        elif not isinstance(uri, str):
            raise self.error(f"{where}: uri must be a string")
        elif uri.startswith("data:"):
            data, origin = self._data_uri(uri, where), "its data: URI"
        else:
            data, origin = self._external(uri, where), repr(uri)
        if len(data) < length:
            raise self.error(f"{where}: byteLength is {length}, but {origin} holds only {len(data)} bytes")
        return memoryview(data)[:length]

    def _data_uri(self, uri: str, where: str) -> bytes:
        header, comma, payload = uri.partition(",")
        if not comma or not header.endswith(";base64"):
            raise self.error(f"{where}: a data: URI must be base64 ('data:...;base64,...')")
        try:
            return base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            raise self.error(f"{where}: its data: URI is not valid base64") from None

    def _external(self, uri: str, where: str) -> bytes:
        parsed = urllib.parse.urlsplit(uri)
        if parsed.scheme or parsed.netloc or uri.startswith("/"):
            raise self.error(f"{where}: uri {uri!r} is not a file relative to the glTF")
        file = self.path.parent / urllib.parse.unquote(parsed.path)
        try:
            return file.read_bytes()
        except OSError as exc:
            raise self.error(f"{where}: cannot read {uri!r}: {exc.strerror or exc}") from None

    def _check_view(self, index: int) -> tuple[memoryview, int | None]:
        view = _object(self.path, self.doc["bufferViews"], index, "bufferView")
        where = f"bufferView {index}"
        buffer = _ref(self.path, view, "buffer", self.buffers, where, "buffer")
        offset = _int(self.path, view, "byteOffset", where, default=0)
        length = _int(self.path, view, "byteLength", where, minimum=1)
        size = len(self.buffers[buffer])
        if offset + length > size:
            raise self.error(
                f"{where}: bytes {offset}..{offset + length} run past the end of buffer {buffer} ({size} bytes)"
            )
        stride = view.get("byteStride")
        if stride is not None and (not _is_int(stride) or not 4 <= stride <= 252 or stride % 4):
            raise self.error(f"{where}: byteStride {stride!r} must be a multiple of 4 from 4 to 252")
        return self.buffers[buffer][offset : offset + length], stride

    # ------------------------------------------------------------ accessors

    def _check_accessor(self, index: int) -> Accessor:
        accessor = _object(self.path, self.doc["accessors"], index, "accessor")
        where = f"accessor {index}"
        component = accessor.get("componentType")
        if not _is_int(component) or component not in COMPONENTS:
            raise self.error(f"{where}: componentType {component!r} is not one of {', '.join(map(str, COMPONENTS))}")
        kind = accessor.get("type")
        if not isinstance(kind, str) or kind not in SHAPES:
            raise self.error(f"{where}: type {kind!r} is not one of {', '.join(SHAPES)}")
        count = _int(self.path, accessor, "count", where, minimum=1)
        normalized = accessor.get("normalized", False)
        if not isinstance(normalized, bool):
            raise self.error(f"{where}: 'normalized' must be true or false")
        if normalized and component in (5125, 5126):
            raise self.error(f"{where}: a {COMPONENTS[component][1]} accessor cannot be normalized")
        size, _ = element_size(component, kind)
        item = np.dtype(COMPONENTS[component][0]).itemsize
        if count * size > MAX_ACCESSOR_BYTES:
            raise LimitError(
                self.path,
                None,
                f"{where}: {count} elements of {size} bytes exceed the {MAX_ACCESSOR_BYTES >> 20} MiB limit",
            )
        data, offset, stride = None, 0, size
        if "bufferView" in accessor:
            view = _ref(self.path, accessor, "bufferView", self.views, where, "bufferView")
            data, view_stride = self.views[view]
            offset = _int(self.path, accessor, "byteOffset", where, default=0)
            if view_stride is not None:
                if view_stride < size:
                    raise self.error(
                        f"{where}: bufferView {view}'s byteStride {view_stride} is less than one {kind} "
                        f"{COMPONENTS[component][1]} element ({size} bytes)"
                    )
                stride = view_stride
            if offset % item:
                raise self.error(f"{where}: byteOffset {offset} is not a multiple of its component size {item}")
            end = offset + stride * (count - 1) + size
            if end > len(data):
                raise self.error(
                    f"{where}: {count} elements from byte {offset} need {end} bytes of bufferView {view}, "
                    f"which has {len(data)}"
                )
        sparse = None
        if "sparse" in accessor:
            sparse = self._check_sparse(accessor["sparse"], where, count, component, size)
        return Accessor(index, component, kind, count, normalized, data, offset, stride, sparse)

    def _check_sparse(self, sparse: Any, where: str, count: int, component: int, size: int) -> tuple[Any, ...]:
        where = f"{where}: sparse"
        if not isinstance(sparse, dict):
            raise self.error(f"{where} must be an object")
        n = _int(self.path, sparse, "count", where, minimum=1)
        if n > count:
            raise self.error(f"{where}: count {n} is more than the accessor's {count} elements")
        indices, values = sparse.get("indices"), sparse.get("values")
        if not isinstance(indices, dict) or not isinstance(values, dict):
            raise self.error(f"{where}: 'indices' and 'values' must be objects")
        index_type = indices.get("componentType")
        if index_type not in INDEX_COMPONENTS or not _is_int(index_type):
            raise self.error(f"{where}: indices componentType {index_type!r} must be 5121, 5123 or 5125")
        parts = []
        for part, what, width, item in (
            (
                indices,
                "indices",
                np.dtype(COMPONENTS[index_type][0]).itemsize,
                np.dtype(COMPONENTS[index_type][0]).itemsize,
            ),
            (values, "values", size, np.dtype(COMPONENTS[component][0]).itemsize),
        ):
            here = f"{where} {what}"
            view = _ref(self.path, part, "bufferView", self.views, here, "bufferView")
            data, stride = self.views[view]
            if stride is not None:
                raise self.error(f"{here}: bufferView {view} must not have a byteStride")
            offset = _int(self.path, part, "byteOffset", here, default=0)
            if offset % item:
                raise self.error(f"{here}: byteOffset {offset} is not a multiple of its component size {item}")
            if offset + n * width > len(data):
                raise self.error(
                    f"{here}: {n} elements from byte {offset} need {offset + n * width} bytes of bufferView {view}, "
                    f"which has {len(data)}"
                )
            parts.append((data, offset))
        (index_data, index_offset), values_part = parts
        at = np.frombuffer(index_data, COMPONENTS[index_type][0], n, index_offset).astype(np.int64)
        if at[-1] >= count or (n > 1 and np.any(np.diff(at) <= 0)):
            raise self.error(f"{where}: indices must increase strictly and stay below {count}")
        return n, at, values_part

    def read(self, index: int) -> np.ndarray:
        """Accessor ``index`` as an (count, width) array: floats for float and normalized data."""
        if index not in self._decoded:
            self._decoded[index] = self._read(self.accessors[index])
        return self._decoded[index]

    def _read(self, acc: Accessor) -> np.ndarray:
        dtype = np.dtype(COMPONENTS[acc.component][0])
        columns, rows = SHAPES[acc.type]
        _, column_stride = element_size(acc.component, acc.type)
        if acc.data is None:
            out = np.zeros((acc.count, acc.width), dtype)
        else:
            out = np.ndarray(
                (acc.count, columns, rows),
                dtype,
                buffer=acc.data,
                offset=acc.offset,
                strides=(acc.stride, column_stride, dtype.itemsize),
            ).reshape(acc.count, acc.width)
        if acc.sparse is not None:
            n, where, (value_data, value_offset) = acc.sparse
            values = np.ndarray(
                (n, columns, rows),
                dtype,
                buffer=value_data,
                offset=value_offset,
                strides=(element_size(acc.component, acc.type)[0], column_stride, dtype.itemsize),
            ).reshape(n, acc.width)
            out = out.copy()
            out[where] = values
        if acc.normalized:
            info = np.iinfo(dtype)
            out = out.astype(np.float64) / info.max
            if info.min < 0:
                out = np.maximum(out, -1.0)
        return np.array(out)  # own, aligned, native

    # ------------------------------------------------------------ primitives

    def check_attribute(self, accessor: int, semantic: str, where: str, target: bool = False) -> None:
        """Refuse a type the spec does not allow for ``semantic`` (quantized ones need the extension)."""
        key = "TEXCOORD" if semantic.startswith("TEXCOORD_") else semantic
        core, quantized = (CORE_TARGETS, QUANTIZED_TARGETS) if target else (CORE_ATTRIBUTES, QUANTIZED_ATTRIBUTES)
        if key not in core:
            return
        acc = self.accessors[accessor]
        signature = acc.signature()
        if signature in core[key]:
            return
        described = f"{acc.type} {COMPONENTS[acc.component][1]}{' normalized' if acc.normalized else ''}"
        if signature in quantized[key]:
            if self.quantized:
                return
            raise self.error(f"{where}: {semantic} is {described}, which needs KHR_mesh_quantization in extensionsUsed")
        raise self.error(f"{where}: {semantic} cannot be {described}")


@dataclass
class Primitive:
    """One triangle primitive in its mesh's frame, as the file describes it."""

    positions: np.ndarray  # (n, 3) f8
    normals: np.ndarray | None  # (n, 3) f8
    tangents: np.ndarray | None  # (n, 4) f8
    uvs: np.ndarray | None  # (n, 2) f8, TEXCOORD_0 with glTF's top-left origin
    faces: np.ndarray  # (m, 3) i8
    material: int | None


def mesh_weights(data: GltfData, mesh_index: int, node: dict[str, Any] | None = None) -> tuple[float, ...]:
    """The default morph weights of a mesh as a node places it (node ``weights`` win)."""
    mesh = data.meshes[mesh_index]
    primitives = mesh.get("primitives")
    primitives = primitives if isinstance(primitives, list) else []
    where = _name(mesh, f"mesh {mesh_index}")
    counts = {
        len(p.get("targets", [])) for p in primitives if isinstance(p, dict) and isinstance(p.get("targets", []), list)
    }
    if len(counts) > 1:
        raise data.error(f"{where}: its primitives have different numbers of morph targets")
    targets = counts.pop() if counts else 0
    weights = mesh.get("weights")
    if node is not None and node.get("weights") is not None:
        weights = node["weights"]
        where = _name(node, "node")
    if weights is None:
        return (0.0,) * targets
    if not isinstance(weights, list) or not all(_finite(w) for w in weights):
        raise data.error(f"{where}: weights must be an array of finite numbers")
    if len(weights) != targets:
        raise data.error(f"{where}: {len(weights)} weights for {targets} morph targets")
    return tuple(float(w) for w in weights)


def decode_mesh(
    data: GltfData, mesh_index: int, weights: tuple[float, ...] | None = None, warnings: BuildWarnings | None = None
) -> list[Primitive]:
    """The triangle primitives of mesh ``mesh_index``, morphed by ``weights`` (default: the mesh's)."""
    mesh = data.meshes[mesh_index]
    primitives = mesh.get("primitives")
    where_mesh = _name(mesh, f"mesh {mesh_index}")
    if not isinstance(primitives, list) or not primitives or not all(isinstance(p, dict) for p in primitives):
        raise data.error(f"{where_mesh}: 'primitives' must be a non-empty array of objects")
    if weights is None:
        weights = mesh_weights(data, mesh_index)
    out = []
    for number, primitive in enumerate(primitives):
        where = f"{where_mesh} primitive {number}"
        decoded = _decode_primitive(data, primitive, weights, where, warnings)
        if decoded is not None:
            out.append(decoded)
    return out


def _decode_primitive(
    data: GltfData, primitive: dict[str, Any], weights: tuple[float, ...], where: str, warnings: BuildWarnings | None
) -> Primitive | None:
    mode = primitive.get("mode", 4)
    if not _is_int(mode) or mode not in MODES:
        raise data.error(f"{where}: mode {mode!r} is not a glTF primitive mode (0-6)")
    attributes = primitive.get("attributes")
    if not isinstance(attributes, dict):
        raise data.error(f"{where}: 'attributes' must be an object")
    for semantic in attributes:
        _ref(data.path, attributes, semantic, data.accessors, f"{where} {semantic}", "accessor")
        data.check_attribute(attributes[semantic], semantic, where)
    counts = {data.accessors[i].count for i in attributes.values()}
    if len(counts) > 1:
        raise data.error(f"{where}: its attributes have different counts ({', '.join(map(str, sorted(counts)))})")
    material = primitive.get("material")
    if material is not None:
        _ref(data.path, primitive, "material", _table(data.path, data.doc, "materials"), where, "material")
    if mode not in TRIANGLE_MODES:
        if warnings is not None:
            warnings.warn(data.path, None, f"{where}: {MODES[mode]} are not drawn in levels; skipped")
        return None
    if "POSITION" not in attributes:
        if warnings is not None:
            warnings.warn(data.path, None, f"{where}: no POSITION attribute; skipped")
        return None
    extensions = primitive.get("extensions", {})
    draco = extensions.get("KHR_draco_mesh_compression") if isinstance(extensions, dict) else None
    if draco is not None:
        if mode not in (4, 5):
            raise data.error(f"{where}: KHR_draco_mesh_compression needs TRIANGLES or TRIANGLE_STRIP")
        values, indices = _decode_draco(data, primitive, draco, where)
        mode = 4  # Draco decodes to a triangle list whatever the mode
    else:
        values = {s: data.read(attributes[s]) for s in MORPHED if s in attributes}
        indices = None
        if "indices" in primitive:
            accessor = _ref(data.path, primitive, "indices", data.accessors, where, "indices accessor")
            acc = data.accessors[accessor]
            if acc.type != "SCALAR" or acc.component not in INDEX_COMPONENTS or acc.normalized:
                raise data.error(f"{where}: indices accessor {accessor} must be SCALAR unsigned integers")
            indices = data.read(accessor).reshape(-1).astype(np.int64)
    n_vertices = data.accessors[attributes["POSITION"]].count
    values = _morph(data, primitive, values, weights, n_vertices, where)
    for semantic, array in values.items():
        if array.dtype.kind == "f" and not np.isfinite(array).all():
            raise data.error(f"{where}: {semantic} has values that are not finite numbers")
    if indices is None:
        indices = np.arange(n_vertices, dtype=np.int64)
    elif len(indices) and (indices.max() >= n_vertices or indices.min() < 0):
        bad = int(np.argmax((indices >= n_vertices) | (indices < 0)))
        raise data.error(f"{where}: index {int(indices[bad])} (at position {bad}) is past its {n_vertices} vertices")
    faces = triangles(indices, mode, data, where)
    return Primitive(
        positions=values["POSITION"].astype(np.float64),
        normals=values["NORMAL"].astype(np.float64) if "NORMAL" in values else None,
        tangents=values["TANGENT"].astype(np.float64) if "TANGENT" in values else None,
        uvs=values["TEXCOORD_0"].astype(np.float64) if "TEXCOORD_0" in values else None,
        faces=faces,
        material=material,
    )


def triangles(indices: np.ndarray, mode: int, data: GltfData, where: str) -> np.ndarray:
    """(m, 3) faces of TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN, as the glTF spec orders them."""
    if mode == 4:
        if len(indices) % 3:
            raise data.error(f"{where}: TRIANGLES with {len(indices)} indices, not a multiple of 3")
        return indices.reshape(-1, 3)
    n = max(len(indices) - 2, 0)
    i = np.arange(n)
    if mode == 5:  # p_i = (v_i, v_{i + 1 + i % 2}, v_{i + 2 - i % 2}): every other one flipped
        faces = np.column_stack([indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]])
    else:  # fan: p_i = (v_{i + 1}, v_{i + 2}, v_0)
        faces = np.column_stack([indices[i + 1], indices[i + 2], np.full(n, indices[0] if n else 0)])
    faces = faces.reshape(-1, 3).astype(np.int64)
    degenerate = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    return faces[~degenerate]  # strips join their runs with repeated indices


def _morph(
    data: GltfData,
    primitive: dict[str, Any],
    values: dict[str, np.ndarray],
    weights: tuple[float, ...],
    n_vertices: int,
    where: str,
) -> dict[str, np.ndarray]:
    """Apply morph targets at ``weights``: POSITION, NORMAL, TANGENT's xyz and TEXCOORD_0 move."""
    targets = primitive.get("targets", [])
    if not isinstance(targets, list) or not all(isinstance(t, dict) for t in targets):
        raise data.error(f"{where}: 'targets' must be an array of objects")
    if not targets:
        return values
    if len(weights) != len(targets):
        raise data.error(f"{where}: {len(targets)} morph targets, {len(weights)} weights")
    out = {k: v.astype(np.float64) for k, v in values.items()}
    for number, (target, weight) in enumerate(zip(targets, weights, strict=True)):
        here = f"{where} target {number}"
        for semantic, accessor in target.items():
            _ref(data.path, target, semantic, data.accessors, f"{here} {semantic}", "accessor")
            if data.accessors[accessor].count != n_vertices:
                raise data.error(
                    f"{here}: {semantic} has {data.accessors[accessor].count} elements for {n_vertices} vertices"
                )
            data.check_attribute(accessor, semantic, here, target=True)
            if weight == 0.0 or semantic not in MORPHED or semantic not in out:
                continue
            delta = data.read(accessor).astype(np.float64)
            out[semantic][:, : delta.shape[1]] += weight * delta  # TANGENT targets move xyz, not w
    if "NORMAL" in out and any(weights):
        length = np.linalg.norm(out["NORMAL"], axis=1, keepdims=True)
        out["NORMAL"] = out["NORMAL"] / np.maximum(length, 1e-12)
    return out


def _decode_draco(
    data: GltfData, primitive: dict[str, Any], draco: Any, where: str
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """KHR_draco_mesh_compression: decode its buffer view, map attributes by their ids."""
    where = f"{where}: KHR_draco_mesh_compression"
    if not isinstance(draco, dict) or not isinstance(draco.get("attributes"), dict):
        raise data.error(f"{where} needs 'bufferView' and 'attributes'")
    view = _ref(data.path, draco, "bufferView", data.views, where, "bufferView")
    import DracoPy  # only files that use Draco pay for it

    try:
        decoded = DracoPy.decode(bytes(data.views[view][0]))
    except Exception as exc:  # DracoPy raises several kinds on a bad stream
        raise data.error(f"{where}: bufferView {view} is not a Draco mesh: {exc}") from None
    faces = getattr(decoded, "faces", None)
    if faces is None or len(faces) == 0:
        raise data.error(f"{where}: bufferView {view} holds a point cloud, not triangles")
    attributes = primitive["attributes"]
    n_vertices = data.accessors[attributes["POSITION"]].count
    values: dict[str, np.ndarray] = {}
    for semantic in MORPHED:
        if semantic not in attributes:
            continue
        ident = draco["attributes"].get(semantic)
        if not _is_int(ident):
            raise data.error(f"{where}: no Draco attribute id for {semantic}")
        found = decoded.get_attribute_by_unique_id(ident)
        if found is None:
            raise data.error(f"{where}: the Draco mesh has no attribute {ident} ({semantic})")
        acc = data.accessors[attributes[semantic]]
        array = np.asarray(found["data"]).reshape(len(found["data"]), -1)
        if array.shape != (acc.count, acc.width):
            raise data.error(
                f"{where}: {semantic} decodes to {array.shape[0]} x {array.shape[1]} values, "
                f"accessor {acc.index} says {acc.count} x {acc.width}"
            )
        if acc.normalized and array.dtype.kind in "iu":
            info = np.iinfo(COMPONENTS[acc.component][0])
            array = np.maximum(array.astype(np.float64) / info.max, -1.0)
        values[semantic] = array.astype(np.float64)
    indices = np.asarray(faces, dtype=np.int64).reshape(-1)
    if len(indices) and (indices.min() < 0 or indices.max() >= n_vertices):
        raise data.error(f"{where}: a decoded index is past its {n_vertices} vertices")
    if "indices" in primitive:
        accessor = _ref(data.path, primitive, "indices", data.accessors, where, "indices accessor")
        if data.accessors[accessor].count != len(indices):
            raise data.error(
                f"{where}: decodes to {len(indices)} indices, accessor {accessor} says {data.accessors[accessor].count}"
            )
    return values, indices
