"""The glTF 2.0 file itself: the container, nodes and world transforms, lights, cameras, extras, images.

The geometry (buffers, accessors, primitives) is decoded by
:mod:`tools.asset_compiler.level.gltf_decode`; everything that is not triangles is read
here from the JSON (a .gltf file, or the JSON chunk of a .glb). This module stays light
(json and numpy), since discovery reads the JSON to find a level's inputs.
"""

from __future__ import annotations

import math
import struct
import urllib.parse
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np

from game.anim.quat import matrix_to_quat, qnormalize, quat_to_matrix
from game.assets.jsontext import JsonProblem, parse_json
from game.assets.limits import (  # the one table of limits (docs/limits.md)
    MAX_COORDINATE,
    MAX_GLTF_BYTES,
    MAX_PLACED_NODES,
)
from game.assets.limits import MAX_GLTF_NAME as MAX_NAME
from game.assets.names import PathRefused, resolve_source
from game.errors import LimitError
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.sources import read_source_bytes

GLB_MAGIC = b"glTF"
GLB_JSON = b"JSON"
GLB_BIN = b"BIN\x00"
COLOR_SLOTS = ("baseColorTexture", "emissiveTexture")


def read_gltf(path: Path) -> dict[str, Any]:
    """The glTF JSON of a .gltf or .glb; malformed files are one-line SourceErrors."""
    return read_gltf_file(path)[0]


def is_glb(path: Path) -> bool:
    """Whether the file is a binary glTF (by its magic, as read_gltf decides)."""
    try:
        with open(path, "rb") as handle:
            return handle.read(4) == GLB_MAGIC
    except OSError:
        return False


def read_gltf_file(path: Path) -> tuple[dict[str, Any], bytes | None]:
    """The glTF JSON and, for a .glb, its BIN chunk (None when there is none)."""
    raw = read_source_bytes(path, MAX_GLTF_BYTES, "a glTF file")
    binary = None
    if raw[:4] == GLB_MAGIC:
        raw, binary = split_glb(path, raw)
    try:
        doc = parse_json(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SourceError(path, None, f"not valid glTF JSON: {exc}") from None
    except JsonProblem as exc:
        raise SourceError(path, exc.line, f"not valid glTF JSON: {exc.message}") from None
    asset = doc.get("asset") if isinstance(doc, dict) else None
    if not isinstance(asset, dict) or str(asset.get("version", "")).split(".")[0] != "2":
        raise SourceError(path, None, "not a glTF 2.0 file (asset.version must be 2.x)")
    return doc, binary


def split_glb(path: Path, raw: bytes) -> tuple[bytes, bytes | None]:
    """A .glb's JSON chunk and BIN chunk (None when it has none), every length checked."""
    if len(raw) < 12:
        raise SourceError(path, None, f"truncated GLB: {len(raw)} bytes, the header alone is 12")
    magic, version, length = struct.unpack_from("<4sII", raw, 0)
    if magic != GLB_MAGIC:
        raise SourceError(path, None, "not a GLB file (no 'glTF' magic)")
    if version != 2:
        raise SourceError(path, None, f"GLB container version {version}; only version 2 is read")
    if length > len(raw):
        raise SourceError(path, None, f"truncated GLB: the header says {length} bytes, the file has {len(raw)}")
    if length < len(raw):
        raise SourceError(path, None, f"GLB header says {length} bytes, the file has {len(raw)}")
    chunks: list[tuple[bytes, bytes]] = []
    offset = 12
    while offset < length:
        if offset + 8 > length:
            raise SourceError(path, None, f"truncated GLB: chunk header at byte {offset} runs past the end")
        size, kind = struct.unpack_from("<I4s", raw, offset)
        if offset + 8 + size > length:
            raise SourceError(
                path, None, f"truncated GLB: chunk {len(chunks)} ({size} bytes at byte {offset + 8}) runs past the end"
            )
        chunks.append((kind, raw[offset + 8 : offset + 8 + size]))
        offset += 8 + size
    if not chunks or chunks[0][0] != GLB_JSON:
        raise SourceError(path, None, "GLB has no JSON chunk first")
    binary = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == GLB_BIN else None
    if any(kind == GLB_BIN for kind, _ in chunks[2:]):
        raise SourceError(path, None, "GLB has a BIN chunk that is not the second chunk")
    return chunks[0][1], binary


def source_root(path: Path) -> Path:
    """The source root a level file belongs to (``<root>/levels/<name>/<file>``): every file
    its URIs name must resolve inside it (game.assets.names.resolve_source)."""
    return Path(path).parent.parent.parent


def external_uri(uri: Any) -> str | None:
    """A relative file URI (decoded), or None for data: URIs, missing ones and non-strings."""
    if not isinstance(uri, str) or not uri or uri.startswith("data:"):
        return None
    return urllib.parse.unquote(uri)


def uri_file(path: Path, uri: Any) -> Path | None:
    """The file a URI names, or None when it names none the level may use: embedded, not a
    relative path, or outside the source root (the bake says which, in one line)."""
    name = external_uri(uri)
    if name is None or urllib.parse.urlsplit(name).scheme:
        return None
    try:
        return resolve_source(source_root(path), path.parent, name)
    except PathRefused:
        return None


def buffer_files(path: Path, doc: dict[str, Any]) -> list[Path]:
    """External .bin files the glTF needs (inside the source root only)."""
    buffers = doc.get("buffers", [])
    out = []
    for buffer in buffers if isinstance(buffers, list) else []:
        file = uri_file(path, buffer.get("uri")) if isinstance(buffer, dict) else None
        if file is not None:
            out.append(file)
    return out


def image_usages(doc: dict[str, Any]) -> dict[int, str]:
    """Image index -> "color" (sRGB), "normal" or "linear" from how materials use it."""
    textures = doc.get("textures", [])
    textures = textures if isinstance(textures, list) else []
    materials = doc.get("materials", [])
    usage: dict[int, str] = {}

    def mark(ref: Any, kind: str) -> None:
        if not isinstance(ref, dict) or not _is_index(ref.get("index"), textures):
            return
        texture = textures[ref["index"]]
        source = texture.get("source") if isinstance(texture, dict) else None
        if isinstance(source, int) and not isinstance(source, bool) and source >= 0:
            usage.setdefault(source, kind)

    for material in materials if isinstance(materials, list) else []:
        if not isinstance(material, dict):
            continue  # the bake says what is wrong with it
        pbr = material.get("pbrMetallicRoughness", {})
        pbr = pbr if isinstance(pbr, dict) else {}
        mark(material.get("normalTexture"), "normal")
        for slot in COLOR_SLOTS:
            mark(pbr.get(slot) or material.get(slot), "color")
        mark(pbr.get("metallicRoughnessTexture"), "linear")
        mark(material.get("occlusionTexture"), "linear")
    return usage


def image_file(path: Path, doc: dict[str, Any], index: int, root: Path | None = None) -> Path | None:
    """The file of image ``index``; None when it is embedded (bufferView or data URI).

    It must resolve inside ``root`` (default: the file's source root), or it is a
    SourceError: a relative URI from the file's folder, or an absolute path (what a
    ``.blend`` level's export points at) inside the root."""
    images = doc.get("images", [])
    if not isinstance(images, list) or not 0 <= index < len(images) or not isinstance(images[index], dict):
        return None
    uri = external_uri(images[index].get("uri"))
    if uri is None:
        return None
    root = source_root(path) if root is None else Path(root)
    try:
        if uri.startswith("/"):
            return resolve_source(root, "/", uri.lstrip("/"))
        return resolve_source(root, path.parent, uri)
    except PathRefused as exc:
        raise SourceError(path, None, f"image {index}: uri {exc}") from None


# ---------------------------------------------------------------- transforms


def node_matrix(node: dict[str, Any]) -> np.ndarray:
    """A node's local 4x4 (column vectors): ``matrix`` or T * R * S."""
    if "matrix" in node:
        m = _numbers(node["matrix"], 16, "matrix")
        return m.reshape(4, 4).T  # glTF stores column-major
    t = _numbers(node.get("translation", [0, 0, 0]), 3, "translation")
    q = _numbers(node.get("rotation", [0, 0, 0, 1]), 4, "rotation")
    s = _numbers(node.get("scale", [1, 1, 1]), 3, "scale")
    if np.linalg.norm(q) < 1e-6:
        raise ValueError("rotation must be a unit quaternion, not zero")
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(qnormalize(q)) * s[None, :]
    m[:3, 3] = t
    return m


def _numbers(value: Any, count: int, what: str) -> np.ndarray:
    """``count`` finite numbers, or ValueError naming ``what``."""
    if (
        not isinstance(value, list)
        or len(value) != count
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    ):
        raise ValueError(f"{what} must be {count} numbers")
    try:
        array = np.asarray(value, dtype=np.float64)
    except OverflowError:
        raise ValueError(f"{what} must be finite numbers") from None
    if not np.isfinite(array).all():
        raise ValueError(f"{what} must be finite numbers")
    return array


def decompose(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World matrix -> translation, rotation quaternion (x, y, z, w) with w >= 0, scale."""
    t = m[:3, 3].copy()
    s = np.linalg.norm(m[:3, :3], axis=0)
    r = m[:3, :3] / np.maximum(s, 1e-12)[None, :]
    if np.linalg.det(r) < 0:
        s[0] = -s[0]
        r[:, 0] = -r[:, 0]
    q = matrix_to_quat(r)
    return t, (-q if q[3] < 0 else q), s


@dataclass
class SceneNode:
    """One node as placed in the scene (a node used by several parents appears once each)."""

    index: int
    name: str
    world: np.ndarray  # 4x4
    path: tuple[int, ...]  # indices from the root, this node last
    data: dict[str, Any]


def scene_nodes(path: Path, doc: dict[str, Any]) -> list[SceneNode]:
    """Every node reachable from the default scene (scene 0 when ``scene`` is absent)."""
    nodes = _list(path, doc, "nodes", "the file")
    scenes = _list(path, doc, "scenes", "the file")
    for index, node in enumerate(nodes):
        if not isinstance(node, dict):
            raise SourceError(path, None, f"node {index} must be an object")
        _list(path, node, "children", f"node {node.get('name', index)}")
    if scenes:
        scene_index = doc.get("scene", 0)
        if not _is_index(scene_index, scenes) or not isinstance(scenes[scene_index], dict):
            raise SourceError(path, None, f"scene {scene_index!r} does not exist")
        roots = _list(path, scenes[scene_index], "nodes", f"scene {scene_index}")
    else:
        children = {c for n in nodes for c in n.get("children", []) if isinstance(c, int)}
        roots = [i for i in range(len(nodes)) if i not in children]
    out: list[SceneNode] = []
    stack: list[tuple[Any, np.ndarray, tuple[int, ...]]] = [(r, np.eye(4), ()) for r in reversed(roots)]
    while stack:
        index, parent, trail = stack.pop()
        if not _is_index(index, nodes):
            raise SourceError(path, None, f"node index {index!r} does not exist")
        if index in trail:
            raise SourceError(path, None, f"node {nodes[index].get('name', index)}: cycle in the node tree")
        if len(out) >= MAX_PLACED_NODES:
            raise LimitError(path, None, f"the scene places more than {MAX_PLACED_NODES} nodes")
        node = nodes[index]
        name = node.get("name", f"node_{index}")
        name = name if isinstance(name, str) else f"node_{index}"
        if len(name) > MAX_NAME:
            raise LimitError(path, None, f"node {index}: its name is {len(name)} characters, at most {MAX_NAME}")
        try:
            world = parent @ node_matrix(node)
        except ValueError as exc:
            raise SourceError(path, None, f"node {name}: {exc}") from None
        if not np.isfinite(world).all() or np.abs(world).max() > MAX_COORDINATE:
            raise SourceError(path, None, f"node {name}: its transform is out of range (over {MAX_COORDINATE:g})")
        here = trail + (index,)
        out.append(SceneNode(index, name, world, here, node))
        for child in reversed(node.get("children", [])):
            stack.append((child, world, here))
    return out


def is_index(value: Any, table: list[Any]) -> TypeGuard[int]:
    """Whether ``value`` is an integer index into ``table`` (not a bool, not negative)."""
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(table)


_is_index = is_index


def _list(path: Path, obj: dict[str, Any], key: str, where: str) -> list[Any]:
    value = obj.get(key, [])
    if not isinstance(value, list):
        raise SourceError(path, None, f"{where}: '{key}' must be an array")
    return value


# ---------------------------------------------------------------- lights and cameras


def rounded(values: Any, digits: int = 6) -> Any:
    """Round floats for stable, readable metadata."""
    if isinstance(values, (list, tuple, np.ndarray)):
        return [rounded(v, digits) for v in values]
    value = round(float(values), digits)
    return 0.0 if value == 0 else value


class Fields:
    """Checked glTF values: a wrong type or range is one SourceError naming the object."""

    def __init__(self, path: Path, where: str) -> None:
        self.path, self.where = path, where

    def fail(self, key: str, message: str) -> SourceError:
        return SourceError(self.path, None, f"{self.where}: {key} {message}")

    def obj(self, value: Any, key: str, default: Any = None) -> dict[str, Any]:
        value = {} if value is None and default is not None else value
        if not isinstance(value, dict):
            raise self.fail(key, f"must be an object, not {type(value).__name__}")
        return value

    def number(
        self, value: Any, key: str, lo: float | None = None, hi: float | None = None, above: float | None = None
    ) -> float:
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
            raise self.fail(key, f"must be a finite number, not {value!r:.40}")
        if (lo is not None and value < lo) or (hi is not None and value > hi) or (above is not None and value <= above):
            bounds = f"> {above:g}" if above is not None else f"{lo if lo is not None else '-inf'}..{hi}"
            raise self.fail(key, f"= {value!r} is out of range ({bounds})")
        return rounded(value)

    def numbers(self, value: Any, key: str, n: int, lo: float | None = None, hi: float | None = None) -> list[float]:
        if not isinstance(value, list) or len(value) != n:
            raise self.fail(key, f"must be {n} numbers")
        return [self.number(v, f"{key}[{i}]", lo, hi) for i, v in enumerate(value)]

    def choice(self, value: Any, key: str, options: tuple[str, ...]) -> str:
        if not isinstance(value, str) or value not in options:
            raise self.fail(key, f"{value!r:.40} is not {', '.join(options[:-1])} or {options[-1]}")
        return value


def _extension(obj: dict[str, Any], name: str) -> Any:
    extensions = obj.get("extensions")
    return extensions.get(name) if isinstance(extensions, dict) else None


def lights(path: Path, doc: dict[str, Any], placed: list[SceneNode]) -> list[dict[str, Any]]:
    """KHR_lights_punctual lights at their nodes: world position and direction (-Z)."""
    top = _extension(doc, "KHR_lights_punctual")
    table = top.get("lights", []) if isinstance(top, dict) else []
    if not isinstance(table, list):
        raise SourceError(path, None, "KHR_lights_punctual: 'lights' must be an array")
    out = []
    for node in placed:
        ref = _extension(node.data, "KHR_lights_punctual")
        if ref is None:
            continue
        index = ref.get("light") if isinstance(ref, dict) else None
        if not _is_index(index, table) or not isinstance(table[index], dict):
            raise SourceError(path, None, f"node {node.name}: light {index!r} does not exist")
        light = table[index]
        kind = light.get("type")
        if kind not in ("directional", "point", "spot"):
            raise SourceError(path, None, f"node {node.name}: light type {kind!r} is not directional, point or spot")
        f = Fields(path, f"node {node.name}: light {index}")
        direction = -node.world[:3, 2]
        direction = direction / max(np.linalg.norm(direction), 1e-12)
        extras = node.data.get("extras", {})
        extras = extras if isinstance(extras, dict) else {}
        entry: dict[str, Any] = {
            "name": node.name,
            "type": kind,
            "color": f.numbers(light.get("color", [1.0, 1.0, 1.0]), "color", 3, 0.0),
            "intensity": f.number(light.get("intensity", 1.0), "intensity", 0.0, 1e9),
            "position": rounded(node.world[:3, 3]),
            "direction": rounded(direction),
            "range": f.number(light["range"], "range", above=0.0, hi=1e6) if "range" in light else None,
            "shadow": bool(extras.get("shadow", kind == "directional")),
        }
        if kind == "spot":
            spot = f.obj(light.get("spot"), "spot", {})
            entry["inner_cone"] = f.number(spot.get("innerConeAngle", 0.0), "spot.innerConeAngle", 0.0, math.pi / 2)
            entry["outer_cone"] = f.number(
                spot.get("outerConeAngle", math.pi / 4), "spot.outerConeAngle", 0.0, math.pi / 2
            )
        out.append(entry)
    return out


def cameras(path: Path, doc: dict[str, Any], placed: list[SceneNode]) -> list[dict[str, Any]]:
    """Every camera node (perspective and orthographic), world position and orientation."""
    table = _list(path, doc, "cameras", "the file")
    out = []
    for node in placed:
        index = node.data.get("camera")
        if index is None:
            continue
        if not _is_index(index, table) or not isinstance(table[index], dict):
            raise SourceError(path, None, f"node {node.name}: camera {index!r} does not exist")
        camera = table[index]
        kind = camera.get("type")
        f = Fields(path, f"node {node.name}: camera {index}")
        t, q, _ = decompose(node.world)
        entry: dict[str, Any] = {"name": node.name, "type": kind, "position": rounded(t), "rotation": rounded(q)}
        if kind == "perspective":
            p = f.obj(camera.get("perspective"), "perspective", {})
            entry.update(
                yfov=f.number(p.get("yfov", 0.8), "yfov", above=0.0, hi=math.pi),
                znear=f.number(p.get("znear", 0.1), "znear", above=0.0, hi=1e9),
                zfar=f.number(p["zfar"], "zfar", above=0.0, hi=1e9) if "zfar" in p else None,
                aspect=f.number(p["aspectRatio"], "aspectRatio", above=0.0, hi=1e6) if "aspectRatio" in p else None,
            )
        elif kind == "orthographic":
            o = f.obj(camera.get("orthographic"), "orthographic", {})
            entry.update(
                xmag=f.number(o.get("xmag", 1.0), "xmag", -1e9, 1e9),
                ymag=f.number(o.get("ymag", 1.0), "ymag", -1e9, 1e9),
                znear=f.number(o.get("znear", 0.0), "znear", 0.0, 1e9),
                zfar=f.number(o.get("zfar", 100.0), "zfar", above=0.0, hi=1e9),
            )
        else:
            raise SourceError(path, None, f"node {node.name}: camera type {kind!r} is not perspective or orthographic")
        out.append(entry)
    return out
