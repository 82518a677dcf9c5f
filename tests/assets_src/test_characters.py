"""The generated soldier and guard: reproducible sources, sound skeletons, meshes and clips.

Read with the compiler's own MD5 reader, so these are also the files the pipeline sees.
Poses are composed here independently of the generator: model_q = parent_q * local_q,
model_p = parent_p + rotate(parent_q, local_p).
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from tools.asset_compiler.model.md5 import Md5Anim, Md5Model, parse_md5anim, parse_md5mesh

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "assets_src" / "models"
GENERATOR = ROOT / "assets_src" / "generate_characters.py"

REQUIRED_JOINTS = [
    "hips",
    "spine_1",
    "spine_2",
    "neck",
    "head",
    "l_shoulder",
    "l_upper_arm",
    "l_lower_arm",
    "l_hand",
    "r_shoulder",
    "r_upper_arm",
    "r_lower_arm",
    "r_hand",
    "l_thigh",
    "l_shin",
    "l_foot",
    "l_toe",
    "r_thigh",
    "r_shin",
    "r_foot",
    "r_toe",
    "weapon",
]
ANIMATIONS = {
    "soldier": ["idle", "walk", "run", "walk_backward", "jump", "fall", "land", "fire", "reload", "hit", "die"],
    "guard": ["idle", "patrol", "aim", "fire", "hit", "die"],
}
UPPER_BODY = {"fire": "spine_2", "reload": "spine_2", "aim": "spine_2", "hit": "spine_1"}
LOCOMOTION = {"soldier": ["walk", "run", "walk_backward"], "guard": ["patrol"]}
SCALE = {"soldier": 1.0, "guard": 1.03}
CHARACTERS = list(ANIMATIONS)


# -- helpers -------------------------------------------------------------------------------
def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        -1,
    )


def qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    t = 2.0 * np.cross(q[..., :3], v)
    return v + q[..., 3:4] * t + np.cross(q[..., :3], t)


def model_space(parents: np.ndarray, pos: np.ndarray, quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Compose parent-relative tracks (F, J, 3/4) into model space."""
    P, Q = pos.copy(), quat.copy()
    for j, p in enumerate(parents):
        if p >= 0:
            Q[:, j] = qmul(Q[:, p], quat[:, j])
            P[:, j] = P[:, p] + qrot(Q[:, p], pos[:, j])
    return P, Q


def skin(model: Md5Model, P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """All mesh vertices for one model-space pose (J, 3), (J, 4)."""
    out = []
    for mesh in model.meshes:
        contrib = (P[mesh.weight_joint] + qrot(Q[mesh.weight_joint], mesh.weight_pos)) * mesh.weight_bias[:, None]
        vertex = np.repeat(np.arange(mesh.num_verts), mesh.weight_count)
        order = np.concatenate(
            [np.arange(s, s + c) for s, c in zip(mesh.weight_start, mesh.weight_count, strict=False)]
        )
        v = np.zeros((mesh.num_verts, 3))
        np.add.at(v, vertex, contrib[order])
        out.append(v)
    return np.concatenate(out)


@cache
def model(name: str) -> Md5Model:
    return parse_md5mesh(MODELS / name / f"{name}.md5mesh")


@cache
def anim(name: str, clip: str) -> Md5Anim:
    return parse_md5anim(MODELS / name / f"{clip}.md5anim")


@cache
def settings(name: str) -> dict:
    return tomllib.loads((MODELS / name / f"{name}.anim.toml").read_text())


def joints_of(name: str, clip: str):
    a = anim(name, clip)
    pos, quat = a.local_tracks()
    P, Q = model_space(a.parents, pos, quat)
    return a, P, Q


def subtree(m: Md5Model, root: str) -> set[int]:
    inside = {m.joint_names.index(root)}
    for j, p in enumerate(m.parents):
        if p in inside:
            inside.add(j)
    return inside


# -- the generator ----------------------------------------------------------------------------
def test_generator_reproduces_the_committed_files(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(GENERATOR), "--out", str(tmp_path)], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    for name in CHARACTERS:
        made = sorted(p.name for p in (tmp_path / name).iterdir())
        committed = sorted(p.name for p in (MODELS / name).iterdir())
        assert made == committed, name
        for filename in made:
            assert (tmp_path / name / filename).read_bytes() == (MODELS / name / filename).read_bytes(), filename


# -- skeleton and meshes ------------------------------------------------------------------------
@pytest.mark.parametrize("name", CHARACTERS)
def test_skeleton_is_the_humanoid_one(name: str) -> None:
    m = model(name)
    assert m.num_joints >= 20
    assert set(REQUIRED_JOINTS) <= set(m.joint_names)
    index = m.joint_names.index
    assert m.parents[index("hips")] == -1 and list(m.parents).count(-1) == 1
    assert m.parents[index("weapon")] == index("r_hand")
    assert m.parents[index("l_toe")] == index("l_foot") and m.parents[index("r_shin")] == index("r_thigh")
    assert all(p < j for j, p in enumerate(m.parents))


@pytest.mark.parametrize("name", CHARACTERS)
def test_bind_pose_stands_on_the_floor_facing_x(name: str) -> None:
    m = model(name)
    v = skin(m, m.joint_pos, m.joint_quat)
    height = v[:, 2].max() - v[:, 2].min()
    assert abs(v[:, 2].min()) < 0.05
    assert 66.0 * SCALE[name] < height < 74.0 * SCALE[name]
    index = m.joint_names.index
    assert m.joint_pos[index("l_toe")][0] > m.joint_pos[index("l_foot")][0]  # toes point +X
    assert m.joint_pos[index("l_hand")][1] > 0 > m.joint_pos[index("r_hand")][1]  # left is +Y


@pytest.mark.parametrize("name", CHARACTERS)
def test_meshes_are_skinned_and_separable(name: str) -> None:
    m = model(name)
    assert [mesh.name for mesh in m.meshes] == ["body", "head", "weapon"]
    assert [mesh.shader for mesh in m.meshes] == [f"{name}_body", f"{name}_head", f"{name}_weapon"]
    for mesh in m.meshes:
        assert (MODELS / name / f"{mesh.shader}.png").is_file() and (MODELS / name / f"{mesh.shader}_n.png").is_file()
        assert mesh.weight_count.min() >= 1 and mesh.weight_count.max() <= 4
        sums = np.add.reduceat(mesh.weight_bias, mesh.weight_start)
        assert np.allclose(sums, 1.0, atol=2e-6)
        assert mesh.uvs.min() >= 0.0 and mesh.uvs.max() <= 1.0
    body = m.meshes[0]
    assert (body.weight_count > 1).mean() > 0.25  # smooth blends at the joints
    weapon_joint = m.joint_names.index("weapon")
    assert set(m.meshes[2].weight_joint) == {weapon_joint}
    total = sum(mesh.num_verts for mesh in m.meshes)
    assert 1000 < total < 6000


def closed_parts(v: np.ndarray, tris: np.ndarray) -> list[np.ndarray]:
    """Triangles grouped into pieces connected through shared vertex positions."""
    _, key = np.unique(np.round(v, 4), axis=0, return_inverse=True)
    key = key.reshape(-1)
    parent = list(range(key.max() + 1))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for t in key[tris]:
        ra, rb, rc = find(t[0]), find(t[1]), find(t[2])
        parent[rb] = ra
        parent[find(rc)] = ra
    roots = np.array([find(key[t[0]]) for t in tris])
    return [tris[roots == r] for r in np.unique(roots)]


@pytest.mark.parametrize("name", CHARACTERS)
def test_triangles_wind_like_id_exporter(name: str) -> None:
    """cross(b - a, c - a) points into the body, as in the real Bob.md5mesh: every closed
    piece has a negative signed volume with that orientation."""
    m = model(name)
    offset = 0
    v = skin(m, m.joint_pos, m.joint_quat)
    for mesh in m.meshes:
        mv = v[offset : offset + mesh.num_verts]
        offset += mesh.num_verts
        parts = closed_parts(mv, mesh.triangles)
        assert len(parts) >= 2, mesh.name
        for tris in parts:
            a, b, c = (mv[tris[:, i]] for i in range(3))
            volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
            assert volume < 0, mesh.name


def test_bob_the_reference_winds_inward() -> None:
    """The convention above, checked on a real id Tech 4 export when it is available."""
    bob = Path("/work/shared/assets_real/bob/Bob.md5mesh")
    if not bob.is_file():
        pytest.skip("reference asset not present")
    m = parse_md5mesh(bob)
    v = skin(m, m.joint_pos, m.joint_quat)[: m.meshes[0].num_verts]
    tris = m.meshes[0].triangles
    a, b, c = (v[tris[:, i]] for i in range(3))
    outward = (a + b + c) / 3 - v.mean(axis=0)
    assert (np.einsum("ij,ij->i", np.cross(b - a, c - a), outward) < 0).mean() > 0.7


# -- animations ---------------------------------------------------------------------------------
@pytest.mark.parametrize("name", CHARACTERS)
def test_every_animation_is_present_and_configured(name: str) -> None:
    files = sorted(p.stem for p in (MODELS / name).glob("*.md5anim"))
    assert files == sorted(ANIMATIONS[name])
    table = settings(name)
    assert table["model"]["scale"] == pytest.approx(0.0254)
    assert sorted(table["animations"]) == sorted(ANIMATIONS[name])
    m = model(name)
    for clip, cfg in table["animations"].items():
        a = anim(name, clip)
        assert a.joint_names == m.joint_names and list(a.parents) == list(m.parents)
        assert a.frame_rate == 30 and a.num_frames >= 10
        assert 0 <= cfg["priority"] <= 4 and cfg["fade"] >= 0
    prio = {clip: cfg["priority"] for clip, cfg in table["animations"].items()}
    for clip in ("idle", "walk", "run", "walk_backward", "patrol"):
        assert prio.get(clip, 0) == 0
    for clip in ("jump", "fall", "land"):
        assert prio.get(clip, 1) == 1
    assert prio.get("aim", 2) == 2 and prio["fire"] == 3 and prio.get("reload", 3) == 3
    assert prio["hit"] == 4 and prio["die"] == 4
    assert table["animations"]["die"]["prioritized"] == ["hips/**"]
    assert table["animations"]["fire"]["prioritized"] == ["spine_2/**"]
    for clip in ("fire", "hit", "die", "jump", "land", "reload"):
        if clip in table["animations"]:
            assert table["animations"][clip]["loop"] is False


@pytest.mark.parametrize("name", CHARACTERS)
def test_baseframe_is_the_bind_pose(name: str) -> None:
    m = model(name)
    for clip in ANIMATIONS[name]:
        a = anim(name, clip)
        base_pos = a.base_pos[None]
        base_q = np.concatenate([a.base_xyz, -np.sqrt(np.maximum(0, 1 - (a.base_xyz**2).sum(1)))[:, None]], 1)[None]
        P, Q = model_space(a.parents, base_pos, base_q)
        assert np.allclose(P[0], m.joint_pos, atol=1e-5)
        assert np.allclose(np.abs(np.einsum("ij,ij->i", Q[0], m.joint_quat)), 1.0, atol=1e-6)


@pytest.mark.parametrize("name", CHARACTERS)
def test_loops_close_and_quaternions_are_stored_w_negative(name: str) -> None:
    for clip, cfg in settings(name)["animations"].items():
        a = anim(name, clip)
        pos, quat = a.local_tracks()
        assert (np.einsum("...i,...i->...", quat[..., :3], quat[..., :3]) <= 1.0 + 1e-5).all()
        if cfg["loop"]:
            assert np.array_equal(a.frames[0], a.frames[-1]), clip


@pytest.mark.parametrize("name,clip", [(n, c) for n in CHARACTERS for c in ANIMATIONS[n] if c in UPPER_BODY])
def test_upper_body_actions_touch_only_upper_body(name: str, clip: str) -> None:
    m = model(name)
    a = anim(name, clip)
    upper = subtree(m, UPPER_BODY[clip])
    for j in range(m.num_joints):
        assert (a.flags[j] == 63) == (j in upper), m.joint_names[j]
    pos, quat = a.local_tracks()
    lower = sorted(set(range(m.num_joints)) - upper)
    assert np.array_equal(pos[:, lower], np.broadcast_to(a.base_pos[lower], pos[:, lower].shape))
    assert np.allclose(quat[:, lower, :3], a.base_xyz[lower])
    posed = np.abs(quat[:, sorted(upper), :3] - a.base_xyz[sorted(upper)]).max()
    assert posed > 0.1  # the upper body is posed, not bind


@pytest.mark.parametrize("name,clip", [(n, c) for n in CHARACTERS for c in LOCOMOTION[n]])
def test_feet_plant_during_locomotion(name: str, clip: str) -> None:
    """Contact frames: the ball of the foot (toe joint) on the floor. No joint of the foot ever
    sinks below its bind height; the planted foot slides back at one steady ground speed
    (in-place locomotion); walking always has a foot down."""
    m = model(name)
    a, P, _ = joints_of(name, clip)
    s = SCALE[name]
    index = m.joint_names.index
    toe_floor = m.joint_pos[index("l_toe")][2]
    ankle_floor = m.joint_pos[index("l_foot")][2]
    speeds = []
    contact_any = np.zeros(a.num_frames, bool)
    for side in ("l", "r"):
        toe = P[:, index(f"{side}_toe")]
        ankle = P[:, index(f"{side}_foot")]
        assert toe[:, 2].min() > toe_floor - 0.15 * s and ankle[:, 2].min() > ankle_floor - 0.15 * s
        contact = toe[:, 2] < toe_floor + 0.1 * s
        contact_any |= contact
        assert contact.mean() > (0.15 if clip == "run" else 0.35), side
        flat = np.nonzero(contact)[0]
        steps = flat[1:][np.diff(flat) == 1]
        speeds.extend(toe[steps, 0] - toe[steps - 1, 0])  # ball of the foot, per frame
    if clip != "run":  # walking: always a foot down
        assert contact_any.all()
    speeds = np.array(speeds)
    assert np.all(np.sign(speeds) == np.sign(np.median(speeds)))
    assert speeds.std() < 0.15 * abs(np.median(speeds))
    hips = P[:, index("hips"), 2]
    assert hips.max() - hips.min() > 0.4  # the hips bob


def test_walk_moves_forward_and_backward_walks_back() -> None:
    for clip, sign in (("walk", -1), ("run", -1), ("walk_backward", 1)):
        _, P, _ = joints_of("soldier", clip)
        index = model("soldier").joint_names.index
        toe_z = P[:, index("l_toe"), 2]
        down = np.nonzero(toe_z < toe_z.min() + 0.1)[0]
        steps = down[1:][np.diff(down) == 1]
        dx = P[steps, index("l_toe"), 0] - P[steps - 1, index("l_toe"), 0]
        assert np.sign(np.median(dx)) == sign, clip  # a planted foot slides against the motion


@pytest.mark.parametrize("name", CHARACTERS)
def test_die_ends_lying_on_the_floor(name: str) -> None:
    m = model(name)
    _, P, Q = joints_of(name, "die")
    first, last = skin(m, P[0], Q[0]), skin(m, P[-1], Q[-1])
    body = slice(0, m.meshes[0].num_verts + m.meshes[1].num_verts)
    assert first[:, 2].max() > 60 * SCALE[name]
    assert abs(last[body, 2].min()) < 0.1 and last[body, 2].max() < 22 * SCALE[name]


@pytest.mark.parametrize("name", CHARACTERS)
def test_bounds_cover_the_skinned_body(name: str) -> None:
    m = model(name)
    a, P, Q = joints_of(name, "idle")
    for f in (0, a.num_frames // 2):
        v = skin(m, P[f], Q[f])
        assert np.all(v.min(axis=0) >= a.bounds[f, 0] - 1e-3) and np.all(v.max(axis=0) <= a.bounds[f, 1] + 1e-3)


@pytest.mark.parametrize("name", CHARACTERS)
def test_textures_are_square_and_normal_maps_point_up_the_image(name: str) -> None:
    from PIL import Image

    for part in ("body", "head", "weapon"):
        colour = Image.open(MODELS / name / f"{name}_{part}.png")
        normal = Image.open(MODELS / name / f"{name}_{part}_n.png")
        assert colour.mode == normal.mode == "RGB"
        assert colour.size == normal.size and colour.size[0] == colour.size[1] in (256, 512)
    # the raised belt across the torso (rows 115..128 at u = 0.2): its top edge faces up
    # the image (green above 128), its bottom edge down (OpenGL convention)
    n = np.asarray(Image.open(MODELS / name / f"{name}_body_n.png")).astype(int)
    column = n[105:140, 102, 1]
    assert column.max() > 150 and column.min() < 106
    assert np.argmax(column) < np.argmin(column)
