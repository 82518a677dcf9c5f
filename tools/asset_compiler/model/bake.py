"""The model bake: one MD5 model folder -> (meta, arrays) for its pack.

The pack (layout in docs/pack-format.md, "Model packs"; laid out by game.assets.model)
is in the game frame: Y up, metres. MD5 is Z up in its own units; C = scale * R with
R: (x, y, z) -> (x, z, -y) converts every position and conjugates every rotation, so
local and model-space transforms both convert the same way and skinning commutes with
the conversion.

Skinning (the bind positions and each clip's bounds) is the sparse product, never the
numba kernels (``compiled=False``): a build worker does not import numba, and the
pack's bytes are the same whether or not numba loads on the machine that bakes it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from game.anim.quat import qconj, qmul, transform_matrices
from game.anim.skeleton import compose, depth_levels
from game.anim.skinning import CpuSkin
from game.assets.model import ClipData, MeshData, ModelData, model_pack
from tools.asset_compiler import COMPILER_VERSION
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob
from tools.asset_compiler.model.anim_toml import ModelSettings, anim_toml_path, parse_anim_toml, resolve_joints
from tools.asset_compiler.model.md5 import Md5Anim, Md5Model, parse_md5anim, parse_md5mesh
from tools.asset_compiler.sources import IMAGE_SUFFIXES
from tools.asset_compiler.tangents import vertex_normals, vertex_tangents

MAX_INFLUENCES = 8
MAX_TEXTURE = 2048
# R as a quaternion: a -90 degree turn about X takes Z up to Y up
SOURCE_TO_GAME_QUAT = np.array([-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)])
SOURCE_TO_GAME_ROT = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    """The registry's entry point: the job's model folder."""
    return bake_folder(Path(job.settings["folder"]), warnings)


def bake_folder(folder: Path, warnings: BuildWarnings | None = None) -> BakeResult:
    """Bake one model folder into (meta, arrays)."""
    warnings = warnings or BuildWarnings()
    meshes = sorted(folder.glob("*.md5mesh"))
    if len(meshes) != 1:
        raise SourceError(folder, None, f"a model folder needs exactly one .md5mesh, found {len(meshes)}")
    toml_path = anim_toml_path(folder, meshes[0])
    settings = parse_anim_toml(toml_path) if toml_path.exists() else ModelSettings()
    model = parse_md5mesh(meshes[0], warn=warnings.warn)
    anims = {p.name[: -len(".md5anim")]: parse_md5anim(p, warn=warnings.warn) for p in sorted(folder.glob("*.md5anim"))}
    for name, anim in settings.animations.items():
        if name not in anims:
            raise SourceError(str(settings.path), anim.line, f"animation '{name}' has no {name}.md5anim in {folder}")
    return build_model_pack(folder.name, model, anims, settings, folder, warnings)


def to_game_positions(p: np.ndarray, scale: float) -> np.ndarray:
    return scale * (p @ SOURCE_TO_GAME_ROT.T)


def to_source_positions(p: np.ndarray, scale: float) -> np.ndarray:
    """Inverse of the bake's conversion: game frame back to the MD5 file's frame."""
    return (np.asarray(p, dtype=np.float64) @ SOURCE_TO_GAME_ROT) / scale


def to_game_quats(q: np.ndarray) -> np.ndarray:
    r = SOURCE_TO_GAME_QUAT
    return qmul(qmul(np.broadcast_to(r, q.shape), q), np.broadcast_to(qconj(r), q.shape))


def build_model_pack(
    name: str,
    model: Md5Model,
    anims: dict[str, Md5Anim],
    settings: ModelSettings,
    folder: Path | None,
    warnings: BuildWarnings,
) -> BakeResult:
    scale = settings.scale
    num_joints = model.num_joints
    parents = model.parents
    bind_pos = to_game_positions(model.joint_pos, scale)
    bind_quat = to_game_quats(model.joint_quat)
    bind_mats = transform_matrices(bind_pos, bind_quat)
    meshes: list[MeshData] = []
    skins: list[tuple[CpuSkin, np.ndarray]] = []
    names_seen: dict[str, int] = {}
    for i, mesh in enumerate(model.meshes):
        mesh_name = mesh.name
        if mesh_name in names_seen:
            names_seen[mesh_name] += 1
            mesh_name = f"{mesh_name}_{names_seen[mesh_name]}"
        names_seen.setdefault(mesh_name, 1)
        triangles = mesh.triangles[:, [0, 2, 1]]  # MD5 winds clockwise; store CCW
        weight_pos = to_game_positions(mesh.weight_pos, scale)
        skin = CpuSkin(
            mesh.weight_start, mesh.weight_count, mesh.weight_joint, mesh.weight_bias, weight_pos, triangles, num_joints
        )
        positions = skin.positions(bind_mats, compiled=False)
        normals = vertex_normals(positions, triangles)
        tangents = vertex_tangents(positions, normals, mesh.uvs, triangles)
        joints, weights, clipped = gpu_influences(
            mesh.weight_start, mesh.weight_count, mesh.weight_joint, mesh.weight_bias
        )
        if clipped:
            warnings.warn(
                model.path,
                None,
                f"mesh {i} ({mesh_name}): {clipped} vertices have "
                f"more than {MAX_INFLUENCES} weights; kept the largest "
                f"{MAX_INFLUENCES} for the GPU skin",
            )
        textures, texture_files = _mesh_textures(folder, mesh.shader) if folder else ({}, {})
        meshes.append(
            MeshData(
                name=mesh_name,
                shader=mesh.shader,
                visible=mesh_name not in settings.hidden,
                positions=positions,
                normals=normals,
                tangents=tangents,
                uvs=mesh.uvs,
                triangles=triangles,
                skin_joints=joints,
                skin_weights=weights,
                weights={
                    "weight_start": mesh.weight_start,
                    "weight_count": mesh.weight_count,
                    "weight_joint": mesh.weight_joint,
                    "weight_bias": mesh.weight_bias,
                    "weight_pos": weight_pos,
                },
                textures=textures,
                texture_files=texture_files,
            )
        )
        skins.append((skin, positions))
    unknown_hidden = [h for h in settings.hidden if h not in [m.name for m in meshes]]
    if unknown_hidden:
        raise SourceError(
            str(settings.path),  # hidden meshes come from an anim.toml: a path
            settings.line_of("model", "hidden"),
            f"unknown mesh '{unknown_hidden[0]}' in model.hidden (meshes: {', '.join(m.name for m in meshes)})",
        )

    all_pos = [p for _, p in skins if len(p)]
    bounds = _bounds(np.concatenate(all_pos)) if all_pos else np.zeros((2, 3))
    clips = []
    levels = depth_levels(parents)
    for anim_name, anim in sorted(anims.items()):
        _check_anim_matches(anim, model, warnings)
        local_pos, local_quat = anim.local_tracks()
        local_pos = to_game_positions(local_pos, scale)
        local_quat = to_game_quats(local_quat)
        model_pos, model_quat = compose(parents, levels, local_pos, local_quat)
        mats = transform_matrices(model_pos, model_quat)
        frame_bounds = None
        for skin, _ in skins:
            if skin.num_verts == 0:
                continue
            skinned = skin.positions(mats, compiled=False)
            lo, hi = skinned.min(axis=1), skinned.max(axis=1)
            if frame_bounds is None:
                frame_bounds = np.stack([lo, hi], axis=1)
            else:
                frame_bounds[:, 0] = np.minimum(frame_bounds[:, 0], lo)
                frame_bounds[:, 1] = np.maximum(frame_bounds[:, 1], hi)
        if frame_bounds is None:
            frame_bounds = np.zeros((anim.num_frames, 2, 3))
        cfg = settings.animations.get(anim_name)
        if cfg is not None and cfg.prioritized is not None:
            prioritized = resolve_joints(
                cfg.prioritized,
                model.joint_names,
                parents,
                settings.path or "",
                settings.line_of(f"animations.{anim_name}", "prioritized"),
            )
        else:
            prioritized = [int(j) for j in np.flatnonzero(anim.flags != 0)]
        clips.append(
            ClipData(
                name=anim_name,
                frame_rate=anim.frame_rate,
                pos=local_pos,
                quat=local_quat,
                bounds=frame_bounds,
                loop=cfg.loop if cfg else True,
                priority=cfg.priority if cfg else 0,
                prioritized=prioritized,
                fade=cfg.fade if cfg else 0.0,
                source=Path(anim.path).name,
            )
        )

    baked = ModelData(
        name=name,
        joints=list(model.joint_names),
        parents=parents,
        bind_pos=bind_pos,
        bind_quat=bind_quat,
        inverse_bind=np.linalg.inv(bind_mats),
        meshes=meshes,
        clips=clips,
        bounds=bounds,
        scale=scale,
        source={
            "mesh": Path(model.path).name,
            "scale": scale,
            "frame": "md5 z-up",
            "to_game": "p_game = scale * (x, z, -y)",
        },
    )
    return model_pack(baked, COMPILER_VERSION)


def _bounds(points: np.ndarray) -> np.ndarray:
    return np.stack([points.min(axis=0), points.max(axis=0)])


def _line_of(path: str, pattern: str, offset: int = 0) -> int | None:
    """Line of the first match of ``pattern`` in a text file (for error messages only)."""
    import re

    text = Path(path).read_text(encoding="utf-8", errors="replace")
    match = re.search(pattern, text, re.MULTILINE)
    return text.count("\n", 0, match.start()) + 1 + offset if match else None


def _check_anim_matches(anim: Md5Anim, model: Md5Model, warnings: BuildWarnings) -> None:
    if anim.num_joints != model.num_joints:
        raise SourceError(
            anim.path,
            _line_of(anim.path, r"^[ \t]*numJoints\b"),
            f"numJoints {anim.num_joints} does not match the mesh's {model.num_joints} ({Path(model.path).name})",
        )
    differ = np.flatnonzero(anim.parents != model.parents)
    if differ.size:
        j = int(differ[0])
        raise SourceError(
            anim.path,
            _line_of(anim.path, r"^[ \t]*hierarchy[ \t]*\{", 1 + j),
            f"joint {j} ('{anim.joint_names[j]}') has parent "
            f"{int(anim.parents[j])} but {int(model.parents[j])} "
            f"in the mesh",
        )
    renamed = [j for j in range(model.num_joints) if anim.joint_names[j] != model.joint_names[j]]
    if renamed:
        j = renamed[0]
        warnings.warn(
            anim.path,
            _line_of(anim.path, r"^[ \t]*hierarchy[ \t]*\{", 1 + j),
            f"{len(renamed)} joint names differ from the mesh "
            f"(e.g. joint {j}: '{anim.joint_names[j]}' vs "
            f"'{model.joint_names[j]}'); paired by index",
        )


def gpu_influences(
    start: np.ndarray, count: np.ndarray, joint: np.ndarray, bias: np.ndarray
) -> tuple[np.ndarray, np.ndarray, int]:
    """Per-vertex joint indices and weights (V, K), largest first, K = 4 or 8.

    A joint named by several weights of one vertex is one influence (biases added).
    Where more than 8 remain, the largest 8 are kept and renormalized.
    """
    num_verts = len(start)
    rows = np.repeat(np.arange(num_verts), count)
    offsets = np.arange(len(rows)) - np.repeat(np.cumsum(count) - count, count)
    idx = np.repeat(start, count) + offsets
    j = joint[idx].astype(np.int64)
    b = bias[idx].astype(np.float64)
    # merge duplicate (vertex, joint) pairs
    key = rows * (int(joint.max(initial=0)) + 1) + j
    uniq, inverse = np.unique(key, return_inverse=True)
    merged_b = np.bincount(inverse, weights=b, minlength=len(uniq))
    jmax = int(joint.max(initial=0)) + 1
    merged_v = uniq // jmax
    merged_j = uniq % jmax
    order = np.lexsort((-merged_b, merged_v))
    merged_v, merged_j, merged_b = merged_v[order], merged_j[order], merged_b[order]
    per_vertex = np.bincount(merged_v, minlength=num_verts)
    most = int(per_vertex.max(initial=0))
    k = 4 if most <= 4 else MAX_INFLUENCES
    clipped = int((per_vertex > MAX_INFLUENCES).sum())
    first = np.cumsum(per_vertex) - per_vertex
    rank = np.arange(len(merged_v)) - first[merged_v]
    keep = rank < k
    joints = np.zeros((num_verts, k), dtype=np.uint16)
    weights = np.zeros((num_verts, k), dtype=np.float64)
    joints[merged_v[keep], rank[keep]] = merged_j[keep]
    weights[merged_v[keep], rank[keep]] = merged_b[keep]
    total = weights.sum(axis=1, keepdims=True)
    weights = weights / np.where(total > 0, total, 1.0)
    return joints, weights.astype(np.float32), clipped


def _mesh_textures(folder: Path, shader: str) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """The colour map the shader names (and its ``_n`` normal map) when present: images by
    slot, and their file names."""
    stem = shader.replace("\\", "/").rsplit("/", 1)[-1]
    for ext in IMAGE_SUFFIXES:
        if stem.lower().endswith(ext):
            stem = stem[: -len(ext)]
    if not stem or stem.startswith("<"):
        return {}, {}
    images: dict[str, np.ndarray] = {}
    found: dict[str, str] = {}
    for slot, suffixes in (("color", ("", "_d")), ("normal", ("_n", "_local"))):
        for suffix in suffixes:
            path = next(
                (
                    folder / f"{stem}{suffix}{ext}"
                    for ext in IMAGE_SUFFIXES
                    if (folder / f"{stem}{suffix}{ext}").exists()
                ),
                None,
            )
            if path is not None:
                images[slot] = load_rgba(path)
                found[slot] = path.name
                break
    return images, found


def load_rgba(path: Path) -> np.ndarray:
    """An image as (H, W, 4) uint8, top row first, at most MAX_TEXTURE on a side."""
    from PIL import Image

    from game.assets.images import ImageProblem, decode_errors, open_image
    from game.errors import LimitError

    try:
        with open_image(path) as opened:  # the size checked on the header, before decoding
            image = opened.convert("RGBA")
            if max(image.size) > MAX_TEXTURE:
                image.thumbnail((MAX_TEXTURE, MAX_TEXTURE), Image.Resampling.LANCZOS)
            return np.asarray(image, dtype=np.uint8).copy()
    except ImageProblem as exc:
        raise (LimitError if exc.limit else SourceError)(path, None, f"cannot read image: {exc}") from None
    except (FileNotFoundError, *decode_errors()) as exc:  # type: ignore[misc]  # a tuple built at run time
        raise SourceError(path, None, f"cannot read image: {exc}") from None
