"""The glTF 2.0 file itself: the container, nodes and world transforms, lights, cameras, extras, images.

The geometry (buffers, accessors, primitives) is decoded by
:mod:`tools.asset_compiler.level.gltf_decode`; everything that is not triangles is read
here from the JSON (a .gltf file, or the JSON chunk of a .glb). This module stays light
(json and numpy), since discovery reads the JSON to find a level's inputs.
"""

from __future__ import annotations

import json
import math
import struct
import urllib.parse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from game.anim.quat import matrix_to_quat, qnormalize, quat_to_matrix
from game.errors import LimitError
from tools.asset_compiler.errors import SourceError

GLB_MAGIC = b"glTF"
GLB_JSON = b"JSON"
GLB_BIN = b"BIN\x00"
COLOR_SLOTS = ("baseColorTexture", "emissiveTexture")
MAX_PLACED_NODES = 100_000  # a node listed as the child of many parents is placed once per path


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
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise SourceError(path, None, exc.strerror or str(exc)) from None
    binary = None
    if raw[:4] == GLB_MAGIC:
        raw, binary = split_glb(path, raw)
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        line = getattr(exc, "lineno", None)
        raise SourceError(path, line, f"not valid glTF JSON: {exc}") from None
    except RecursionError:
        raise SourceError(path, None, "not valid glTF JSON: nested too deeply") from None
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


def external_uri(uri: str | None) -> str | None:
    """A relative file URI (decoded), or None for data: URIs and missing ones."""
    if not uri or uri.startswith("data:"):
        return None
    return urllib.parse.unquote(uri)


def buffer_files(path: Path, doc: dict[str, Any]) -> list[Path]:
    """External .bin files the glTF needs."""
    out = []
    for buffer in doc.get("buffers", []):
        uri = external_uri(buffer.get("uri"))
        if uri:
            out.append(path.parent / uri)
    return out


def image_usages(doc: dict[str, Any]) -> dict[int, str]:
    """Image index -> "color" (sRGB), "normal" or "linear" from how materials use it."""
    textures = doc.get("textures", [])
    usage: dict[int, str] = {}

    def mark(ref: Any, kind: str) -> None:
        if isinstance(ref, dict) and isinstance(ref.get("index"), int) and 0 <= ref["index"] < len(textures):
            source = textures[ref["index"]].get("source")
            if isinstance(source, int):
                usage.setdefault(source, kind)

    for material in doc.get("materials", []):
        pbr = material.get("pbrMetallicRoughness", {})
        mark(material.get("normalTexture"), "normal")
        for slot in COLOR_SLOTS:
            mark(pbr.get(slot) or material.get(slot), "color")
        mark(pbr.get("metallicRoughnessTexture"), "linear")
        mark(material.get("occlusionTexture"), "linear")
    return usage


def image_file(path: Path, doc: dict[str, Any], index: int) -> Path | None:
    """The file of image ``index``; None when it is embedded (bufferView or data URI)."""
    images = doc.get("images", [])
    if not 0 <= index < len(images):
        return None
    uri = external_uri(images[index].get("uri"))
    return (path.parent / uri) if uri else None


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
        name = str(node.get("name", f"node_{index}"))
        try:
            world = parent @ node_matrix(node)
        except ValueError as exc:
            raise SourceError(path, None, f"node {name}: {exc}") from None
        here = trail + (index,)
        out.append(SceneNode(index, name, world, here, node))
        for child in reversed(node.get("children", [])):
            stack.append((child, world, here))
    return out


def _is_index(value: Any, table: list[Any]) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(table)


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


def lights(path: Path, doc: dict[str, Any], placed: list[SceneNode]) -> list[dict[str, Any]]:
    """KHR_lights_punctual lights at their nodes: world position and direction (-Z)."""
    table = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    out = []
    for node in placed:
        ref = node.data.get("extensions", {}).get("KHR_lights_punctual")
        if ref is None:
            continue
        index = ref.get("light") if isinstance(ref, dict) else None
        if not isinstance(index, int) or not 0 <= index < len(table):
            raise SourceError(path, None, f"node {node.name}: light {index!r} does not exist")
        light = table[index]
        kind = light.get("type")
        if kind not in ("directional", "point", "spot"):
            raise SourceError(path, None, f"node {node.name}: light type {kind!r} is not directional, point or spot")
        direction = -node.world[:3, 2]
        direction = direction / max(np.linalg.norm(direction), 1e-12)
        entry: dict[str, Any] = {
            "name": node.name,
            "type": kind,
            "color": rounded(light.get("color", [1.0, 1.0, 1.0])),
            "intensity": rounded(light.get("intensity", 1.0)),
            "position": rounded(node.world[:3, 3]),
            "direction": rounded(direction),
            "range": rounded(light["range"]) if "range" in light else None,
            "shadow": bool(node.data.get("extras", {}).get("shadow", kind == "directional"))
            if isinstance(node.data.get("extras", {}), dict)
            else kind == "directional",
        }
        if kind == "spot":
            spot = light.get("spot", {})
            entry["inner_cone"] = rounded(spot.get("innerConeAngle", 0.0))
            entry["outer_cone"] = rounded(spot.get("outerConeAngle", math.pi / 4))
        out.append(entry)
    return out


def cameras(path: Path, doc: dict[str, Any], placed: list[SceneNode]) -> list[dict[str, Any]]:
    """Every camera node (perspective and orthographic), world position and orientation."""
    table = doc.get("cameras", [])
    out = []
    for node in placed:
        index = node.data.get("camera")
        if index is None:
            continue
        if not isinstance(index, int) or not 0 <= index < len(table):
            raise SourceError(path, None, f"node {node.name}: camera {index!r} does not exist")
        camera = table[index]
        kind = camera.get("type")
        t, q, _ = decompose(node.world)
        entry: dict[str, Any] = {"name": node.name, "type": kind, "position": rounded(t), "rotation": rounded(q)}
        if kind == "perspective":
            p = camera.get("perspective", {})
            entry.update(
                yfov=rounded(p.get("yfov", 0.8)),
                znear=rounded(p.get("znear", 0.1)),
                zfar=rounded(p["zfar"]) if "zfar" in p else None,
                aspect=rounded(p["aspectRatio"]) if "aspectRatio" in p else None,
            )
        elif kind == "orthographic":
            o = camera.get("orthographic", {})
            entry.update(
                xmag=rounded(o.get("xmag", 1.0)),
                ymag=rounded(o.get("ymag", 1.0)),
                znear=rounded(o.get("znear", 0.0)),
                zfar=rounded(o.get("zfar", 100.0)),
            )
        else:
            raise SourceError(path, None, f"node {node.name}: camera type {kind!r} is not perspective or orthographic")
        out.append(entry)
    return out
