"""The glTF 2.0 JSON itself: nodes and world transforms, lights, cameras, extras, images.

trimesh decodes the geometry but drops KHR_lights_punctual, all cameras but one and
camera nodes' children, so everything that is not triangles is read here from the
JSON (a .gltf file, or the JSON chunk of a .glb).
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

from tools.asset_compiler.errors import SourceError

GLB_MAGIC = b"glTF"
COLOR_SLOTS = ("baseColorTexture", "emissiveTexture")


def read_gltf(path: Path) -> dict[str, Any]:
    """The glTF JSON of a .gltf or .glb; malformed files are one-line SourceErrors."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SourceError(path, None, exc.strerror or str(exc)) from None
    if raw[:4] == GLB_MAGIC:
        if len(raw) < 20:
            raise SourceError(path, None, "truncated GLB header")
        length, chunk_type = struct.unpack_from("<I4s", raw, 12)
        if chunk_type != b"JSON" or 20 + length > len(raw):
            raise SourceError(path, None, "GLB has no JSON chunk first")
        raw = raw[20 : 20 + length]
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        line = getattr(exc, "lineno", None)
        raise SourceError(path, line, f"not valid glTF JSON: {exc}") from None
    if not isinstance(doc, dict) or str(doc.get("asset", {}).get("version", "")).split(".")[0] != "2":
        raise SourceError(path, None, "not a glTF 2.0 file (asset.version must be 2.x)")
    return doc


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
        m = np.asarray(node["matrix"], dtype=np.float64)
        if m.shape != (16,):
            raise ValueError("matrix must have 16 numbers")
        return m.reshape(4, 4).T  # glTF stores column-major
    t = np.asarray(node.get("translation", [0, 0, 0]), dtype=np.float64)
    q = np.asarray(node.get("rotation", [0, 0, 0, 1]), dtype=np.float64)
    s = np.asarray(node.get("scale", [1, 1, 1]), dtype=np.float64)
    if t.shape != (3,) or q.shape != (4,) or s.shape != (3,):
        raise ValueError("translation/rotation/scale have the wrong number of values")
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(q) * s[None, :]
    m[:3, 3] = t
    return m


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) to a 3x3 rotation."""
    x, y, z, w = np.asarray(q, dtype=np.float64) / max(np.linalg.norm(q), 1e-12)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat(r: np.ndarray) -> np.ndarray:
    """3x3 rotation (scale removed) to a unit quaternion (x, y, z, w), w >= 0."""
    m = r
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def decompose(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World matrix -> translation, rotation quaternion (x, y, z, w), scale."""
    t = m[:3, 3].copy()
    s = np.linalg.norm(m[:3, :3], axis=0)
    r = m[:3, :3] / np.maximum(s, 1e-12)[None, :]
    if np.linalg.det(r) < 0:
        s[0] = -s[0]
        r[:, 0] = -r[:, 0]
    return t, matrix_to_quat(r), s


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
    nodes = doc.get("nodes", [])
    scenes = doc.get("scenes", [])
    if scenes:
        scene_index = doc.get("scene", 0)
        if not isinstance(scene_index, int) or not 0 <= scene_index < len(scenes):
            raise SourceError(path, None, f"scene {scene_index!r} does not exist")
        roots = scenes[scene_index].get("nodes", [])
    else:
        children = {c for n in nodes for c in n.get("children", [])}
        roots = [i for i in range(len(nodes)) if i not in children]
    out: list[SceneNode] = []
    stack = [(r, np.eye(4), ()) for r in reversed(roots)]
    while stack:
        index, parent, trail = stack.pop()
        if not isinstance(index, int) or not 0 <= index < len(nodes):
            raise SourceError(path, None, f"node index {index!r} does not exist")
        if index in trail:
            raise SourceError(path, None, f"node {nodes[index].get('name', index)}: cycle in the node tree")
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
