"""Model bake: real files bake, and source, pack and export agree with the MD5 rules."""

from __future__ import annotations

import re

import numpy as np
import pytest

from game.anim.animator import Animator
from game.anim.model import load_model
from tests.tools.asset_compiler.model.md5_samples import random_model
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.export import AnimSpec, pose_animator, read_obj_positions, skinned_meshes, write_obj
from tools.asset_compiler.model.bake import bake_folder, gpu_influences, to_source_positions
from tools.asset_compiler.model.md5 import parse_md5anim

REFERENCE_BIND = {  # from assets_real/_reference/numpy_reference.txt (MD5 frame)
    "simplecube": ([-32.000007, -32.000008, -32.000007], [32.000006, 32.000007, 32.000003]),
    "bob": ([-42.881132, -11.960477, 0.080538], [42.200023, 13.139526, 67.138287]),
    "boarman": ([-21.833687, -5.360926, -0.068617], [21.833687, 9.90097, 29.387928]),
    "unv_telenode": ([-42.6334, -40.374827, -0.053714], [42.650563, 40.43539, 94.500001]),
    "unv_human": ([-1.483591, -3.808855, -0.017455], [1.325993, 3.826143, 13.895048]),
}


def _source_points(model, specs):
    animator = pose_animator(model, specs)
    meshes = skinned_meshes(model, animator)
    return np.concatenate([to_source_positions(p, model.scale) for _, p, _, _ in meshes])


@pytest.mark.parametrize("name", sorted(REFERENCE_BIND))
def test_bind_pose_matches_reference(real_packs, name):
    model = load_model(real_packs[name])
    points = _source_points(model, [])
    lo, hi = map(np.asarray, REFERENCE_BIND[name])
    diag = np.linalg.norm(hi - lo)
    np.testing.assert_allclose(points.min(axis=0), lo, atol=1e-4 * diag)
    np.testing.assert_allclose(points.max(axis=0), hi, atol=1e-4 * diag)


@pytest.mark.parametrize(
    "name,anim,tolerance",
    [("unv_telenode", "spawn", 1e-4), ("unv_telenode", "idle", 1e-4), ("unv_human", "blaster_delta", 1e-4)],
)
def test_skinned_bounds_match_bounds_blocks(real_packs, assets_real, name, anim, tolerance):
    """These files' bounds blocks are right (SOURCES.md): a ground truth for the w sign."""
    model = load_model(real_packs[name])
    folder = {"unv_telenode": "unv_telenode", "unv_human": "unv_human"}[name]
    source = parse_md5anim(assets_real / folder / f"{anim}.md5anim")
    clip = model.clip(anim)
    for frame in range(0, clip.num_frames, max(1, clip.num_frames // 6)):
        points = _source_points(model, [AnimSpec(anim, frame / clip.frame_rate)])
        lo, hi = source.bounds[frame]
        diag = np.linalg.norm(hi - lo)
        np.testing.assert_allclose(points.min(axis=0), lo, atol=tolerance * diag)
        np.testing.assert_allclose(points.max(axis=0), hi, atol=tolerance * diag)


def test_baked_bounds_track_in_pack(real_packs):
    model = load_model(real_packs["unv_telenode"])
    clip = model.clip("spawn")
    animator = Animator.from_model(model)
    animator.play("spawn", time=10 / clip.frame_rate)
    meshes = skinned_meshes(model, animator)
    points = np.concatenate([p for _, p, _, _ in meshes])
    np.testing.assert_allclose(points.min(0), clip.bounds[10, 0], atol=1e-5)
    np.testing.assert_allclose(points.max(0), clip.bounds[10, 1], atol=1e-5)


def test_unv_human_warns_and_pairs_by_index(real_src):
    warnings = BuildWarnings()
    meta, arrays = bake_folder(real_src / "models" / "unv_human", warnings)
    joined = "\n".join(warnings.lines)
    assert "joint 32: 'tag_head' vs 'head_tag'" in joined and "paired by index" in joined
    assert re.search(r"run\.md5anim:\d+: warning:", joined)
    assert {a["name"] for a in meta["animations"]} == {"run", "blaster_delta"}


def test_game_frame_is_y_up_metres(real_packs):
    model = load_model(real_packs["bob"])
    lo, hi = model.bounds
    assert hi[1] - lo[1] == pytest.approx((67.138287 - 0.080538) * 0.0254, rel=1e-4)  # height on Y


def test_triangles_face_outward(real_packs):
    """MD5 winds clockwise; the pack stores counter-clockwise (normals point out)."""
    model = load_model(real_packs["bob"])
    outward = total = 0
    centre = model.bounds.mean(axis=0)
    for mesh in model.meshes:
        p, t = mesh.positions.astype(np.float64), mesh.triangles
        n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
        c = p[t].mean(axis=1)
        outward += int((np.einsum("ij,ij->i", n, c - centre) > 0).sum())
        total += len(t)
    assert outward / total > 0.7


def test_tangents_are_unit_orthogonal_with_handedness(real_packs):
    model = load_model(real_packs["bob"])
    for mesh in model.meshes:
        t, n = mesh.tangents, mesh.normals
        np.testing.assert_allclose(np.linalg.norm(t[:, :3], axis=1), 1.0, atol=1e-4)
        assert np.abs(np.einsum("ij,ij->i", t[:, :3], n)).max() < 1e-3
        assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}


def test_textures_embedded_for_bob(real_packs):
    model = load_model(real_packs["bob"])
    body = next(m for m in model.meshes if m.shader == "guard1_body.png")
    assert body.textures["color"].shape[2] == 4 and body.textures["color"].dtype == np.uint8


@pytest.mark.parametrize("seed", range(6))
def test_random_models_agree_with_independent_evaluation(tmp_path, seed):
    mesh_text, anim_text, expected = random_model(seed, joints=5 + seed, verts=30, frames=4)
    folder = tmp_path / f"rand{seed}"
    folder.mkdir()
    (folder / "rand.md5mesh").write_text(mesh_text)
    (folder / "act.md5anim").write_text(anim_text)
    (folder / f"rand{seed}.anim.toml").write_text("[animations.act]\nloop = false\n")
    meta, arrays = bake_folder(folder)
    from game.assets.pack import encode_pack, load_pack_bytes

    model = load_model(load_pack_bytes(encode_pack(meta, arrays)))
    bind = _source_points(model, [])
    diag = np.linalg.norm(np.ptp(expected["bind"], axis=0))
    np.testing.assert_allclose(bind, expected["bind"], atol=1e-4 * diag)
    clip = model.clip("act")
    for frame in range(clip.num_frames):
        got = _source_points(model, [AnimSpec("act", frame / clip.frame_rate)])
        np.testing.assert_allclose(got, expected["frames"][frame], atol=1e-4 * diag)
    for f0, alpha in ((0, 0.5), (1, 0.25), (2, 0.9)):
        got = _source_points(model, [AnimSpec("act", (f0 + alpha) / clip.frame_rate)])
        np.testing.assert_allclose(got, expected["between"](f0, alpha), atol=1e-3 * diag)


def test_export_obj_round_trip(tmp_path, real_packs):
    model = load_model(real_packs["bob"])
    animator = pose_animator(model, [AnimSpec("Bob", 0.5)])
    meshes = skinned_meshes(model, animator)
    out = tmp_path / "bob.obj"
    write_obj(out, model, meshes)
    objects = read_obj_positions(out)
    assert list(objects) == [m.name for m in model.meshes if m.visible]
    for name, pos, _, _ in meshes:
        np.testing.assert_allclose(objects[name], to_source_positions(pos, model.scale), atol=2e-6)
    text = out.read_text()
    assert text.count("\nf ") == sum(len(m.triangles) for m in model.meshes)


def test_gpu_influences_keep_largest_eight_and_renormalize():
    start = np.array([0, 10])
    count = np.array([10, 1])
    joint = np.array(list(range(10)) + [3])
    bias = np.array([0.01, 0.02, 0.03, 0.04, 0.05, 0.1, 0.15, 0.2, 0.2, 0.2, 1.0])
    joints, weights, clipped = gpu_influences(start, count, joint, bias)
    assert clipped == 1 and joints.shape == (2, 8)
    assert set(joints[0]) == set(range(2, 10))
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, rtol=1e-6)
    assert joints[1, 0] == 3 and weights[1, 0] == 1.0 and (weights[1, 1:] == 0).all()


def test_anim_toml_applies(tmp_path):
    from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH

    folder = tmp_path / "m"
    folder.mkdir()
    (folder / "m.md5mesh").write_text(MESH)
    (folder / "wave.md5anim").write_text(ANIM)
    (folder / "m.anim.toml").write_text(
        '# comment\n[model]\nscale = 1.0\nhidden = ["skin"]\n\n[animations.wave]\npriority = 3\n'
        'loop = false\nprioritized = ["tip bone/**"]\nfade = 0.2\n'
    )
    meta, _ = bake_folder(folder)
    anim = meta["animations"][0]
    assert (anim["priority"], anim["loop"], anim["prioritized"], anim["fade"]) == (3, False, [1], 0.2)
    assert meta["meshes"][0]["visible"] is False
    assert meta["source"]["scale"] == 1.0


def test_default_prioritized_are_flagged_joints(tmp_path):
    from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH

    folder = tmp_path / "m"
    folder.mkdir()
    (folder / "m.md5mesh").write_text(MESH)
    (folder / "wave.md5anim").write_text(ANIM)
    meta, _ = bake_folder(folder)
    assert meta["animations"][0]["prioritized"] == [1] and meta["animations"][0]["loop"] is True


TOML_ERRORS = [
    ("[animations.wave]\npriority = 5\n", 2, "priority must be an integer 0..4"),
    ("[animations.wave]\nspeed = 2\n", 2, "unknown key 'animations.wave.speed'"),
    ("[animations.walk]\npriority = 1\n", 1, "animation 'walk' has no walk.md5anim"),
    ('\n[animations.wave]\nprioritized = ["nose/**"]\n', 3, "unknown joint 'nose'"),
    ("[animations.wave]\nloop = 1\n", 2, "loop must be true or false"),
    ("[model]\nscale = -1\n", 2, "model.scale must be a positive number"),
    ('[model]\nhidden = ["cape"]\n', 2, "unknown mesh 'cape'"),
    ("[animations.wave\n", 1, "TOML syntax"),
    ("[sounds]\nx = 1\n", 1, "unknown table 'sounds'"),
]


@pytest.mark.parametrize("text,line,message", TOML_ERRORS)
def test_anim_toml_errors(tmp_path, text, line, message):
    from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH

    folder = tmp_path / "m"
    folder.mkdir()
    (folder / "m.md5mesh").write_text(MESH)
    (folder / "wave.md5anim").write_text(ANIM)
    (folder / "m.anim.toml").write_text(text)
    with pytest.raises(SourceError) as info:
        bake_folder(folder)
    assert message in info.value.message
    assert info.value.line == line
    assert info.value.path.endswith("m.anim.toml")


def test_anim_joint_count_mismatch_is_an_error(tmp_path):
    from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH

    folder = tmp_path / "m"
    folder.mkdir()
    (folder / "m.md5mesh").write_text(MESH)
    bad = ANIM.replace("numJoints 2", "numJoints 1").replace('\t"tip bone"\t0 57 0\t// Tx Qx Qy Qz\n', "")
    bad = bad.replace("numAnimatedComponents 4", "numAnimatedComponents 0")
    bad = bad.replace("\t( 0 0 10 ) ( 0 0 0 )\n", "").replace("\t0 0 0 0\n", "\t\n")
    bad = bad.replace("\t2 0.3826834 0 0\n", "")
    (folder / "wave.md5anim").write_text(bad)
    with pytest.raises(SourceError, match=r"wave\.md5anim:\d+: numJoints 1 does not match the mesh's 2"):
        bake_folder(folder)
