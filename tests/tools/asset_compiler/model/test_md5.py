"""The MD5 reader: real files, lexing quirks, and every validation error with its line."""

from __future__ import annotations

import numpy as np
import pytest

from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH, line_of, random_model
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.model.md5 import parse_md5anim, parse_md5mesh

# (folder/file, joints, meshes, verts, tris, weights) from assets_real/SOURCES.md
REAL_MESHES = [
    ("simplecube/SimpleCube.md5mesh", 3, 1, 24, 12, 16),
    ("simplecube_crlf/SimpleCube.md5mesh", 3, 1, 24, 12, 16),
    ("bob/Bob.md5mesh", 33, 6, 875, 1027, 1358),
    ("boarman/BoarMan.md5mesh", 1, 14, 1552, 2812, None),
    ("unv_telenode/telenode.md5mesh", 4, 2, 6142, 5336, None),
    ("unv_human/body.md5mesh", 85, 22, 7169, 11836, 10620),
]
REAL_ANIMS = [
    ("bob/Bob.md5anim", 33, 140, 24.0),
    ("mek1/jump.md5anim", 28, 25, 30.0),
    ("unv_telenode/spawn.md5anim", 4, 61, 24.0),
    ("unv_telenode/idle.md5anim", 4, 1, 24.0),
    ("unv_human/run.md5anim", 85, 36, 60.0),
    ("unv_human/blaster_delta.md5anim", 85, 2, 60.0),
]


@pytest.mark.parametrize("name,joints,meshes,verts,tris,weights", REAL_MESHES)
def test_real_meshes(assets_real, name, joints, meshes, verts, tris, weights):
    warnings = []
    model = parse_md5mesh(assets_real / name, warn=lambda *a: warnings.append(a))
    assert model.num_joints == joints
    assert len(model.meshes) == meshes
    assert sum(m.num_verts for m in model.meshes) == verts
    assert sum(len(m.triangles) for m in model.meshes) == tris
    if weights is not None:
        assert sum(len(m.weight_joint) for m in model.meshes) == weights
    q = model.joint_quat
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-5)
    assert (q[:, 3] <= 0).all()
    assert warnings == []


def test_real_quirks(assets_real):
    tele = parse_md5mesh(assets_real / "unv_telenode/telenode.md5mesh")
    assert tele.joint_names[0] == "Root bone"  # quoted name with a space
    boar = parse_md5mesh(assets_real / "boarman/BoarMan.md5mesh")
    assert sum(1 for m in boar.meshes if m.num_verts == 0) == 13  # empty meshes
    crlf = parse_md5mesh(assets_real / "simplecube_crlf/SimpleCube.md5mesh")
    lf = parse_md5mesh(assets_real / "simplecube/SimpleCube.md5mesh")
    np.testing.assert_array_equal(crlf.meshes[0].weight_pos, lf.meshes[0].weight_pos)
    human = parse_md5mesh(assets_real / "unv_human/body.md5mesh")
    assert sum(int((m.weight_bias == 0).sum()) for m in human.meshes) == 249


@pytest.mark.parametrize("name,joints,frames,rate", REAL_ANIMS)
def test_real_anims(assets_real, name, joints, frames, rate):
    anim = parse_md5anim(assets_real / name)
    assert (anim.num_joints, anim.num_frames, anim.frame_rate) == (joints, frames, rate)
    pos, quat = anim.local_tracks()
    assert pos.shape == (frames, joints, 3) and quat.shape == (frames, joints, 4)
    assert np.isfinite(pos).all()
    np.testing.assert_allclose(np.linalg.norm(quat, axis=-1), 1.0, atol=1e-4)


def test_partial_components_mek1(assets_real):
    """mek1 has six roots and joints with 2..6 flagged components, and flags 0."""
    anim = parse_md5anim(assets_real / "mek1/jump.md5anim")
    assert int((anim.parents == -1).sum()) == 6
    pos, quat = anim.local_tracks()
    for j, flags in enumerate(anim.flags):
        for bit in range(3):
            if not flags >> bit & 1:  # unflagged: the baseframe's value in every frame
                np.testing.assert_array_equal(pos[:, j, bit], anim.base_pos[j, bit])
    pelvis = anim.joint_names.index("Pelvis")  # flags 62: Ty Tz Qx Qy Qz from index 0
    np.testing.assert_array_equal(pos[:, pelvis, 1], anim.frames[:, 0])
    np.testing.assert_array_equal(quat[:, pelvis, 0], anim.frames[:, 2])


def test_lexing_quirks():
    text = MESH.replace("( 0 0 10 )", "(0 0 1e1)").replace("1.0 ( 1 0 0 )", "1.0 (1 -0 0)")
    text = text.replace("\n", "\r\n").replace("numverts 3", "numverts 3 // three verts")
    model = parse_md5mesh("x.md5mesh", text=text)
    np.testing.assert_array_equal(model.joint_pos[1], [0, 0, 10])
    assert model.joint_names == ["root", "tip bone"]
    assert model.meshes[0].shader == "skin"


def test_sample_anim_decodes():
    anim = parse_md5anim("a.md5anim", text=ANIM)
    pos, quat = anim.local_tracks()
    assert pos[1, 1, 0] == 2.0 and pos[1, 1, 2] == 10.0  # Tx from the frame, Tz from base
    np.testing.assert_allclose(quat[1, 1], [0.3826834, 0, 0, -0.9238795], atol=1e-6)


def test_random_model_decodes_exactly():
    mesh_text, anim_text, expected = random_model(3)
    anim = parse_md5anim("r.md5anim", text=anim_text)
    pos, quat = anim.local_tracks()
    np.testing.assert_allclose(pos[:, 0], expected["local_pos"][:, 0], atol=1e-9)
    parse_md5mesh("r.md5mesh", text=mesh_text)


def _error(text, parser=parse_md5mesh):
    with pytest.raises(SourceError) as info:
        parser("bad.md5", text=text)
    return info.value


MESH_ERRORS = [
    # (old, new, message fragment, line marker in the NEW text)
    ("MD5Version 10", "MD5Version 11", "MD5Version 11 is not supported", "MD5Version"),
    ("numverts 3", "numverts 999999999", "cannot be true", "numverts"),
    ("numJoints 2", "numJoints 3", "expected a quoted string in joints", "}"),
    ("vert 1 ( 1 0 ) 1 2", "vert 1 ( 1 0 ) 1 9", "vert 1: weights 1..+9 out of range", "vert 1 "),
    ("tri 0 0 1 2", "tri 0 0 1 7", "tri 0: vertex index out of range", "tri 0"),
    ("weight 2 1 0.5", "weight 2 5 0.5", "weight 2: joint 5 out of range", "weight 2"),
    ('"tip bone"\t0', '"tip bone"\t1', "joint 1: parent 1 must be -1 or an earlier joint", "tip bone"),
    ("( 0 0 10 )", "( 0 zero 10 )", "expected a finite number in joints, found 'zero'", "tip bone"),
    ("numMeshes 1", "numMeshes 2", "numMeshes is 2 but the file has 1", None),
    ("vert 2 ( 0 1 ) 3 1", "vert 5 ( 0 1 ) 3 1", "vert index 5 out of order", "vert 5"),
    ('shader "skin"', 'shader "skin', "unterminated string", "shader"),
    ("numtris 1", "numtriangles 1", "unknown keyword 'numtriangles' in mesh block", "numtriangles"),
    ("weight 0 0 1.0", "weight 0 0 -1.0", "negative bias", "weight 0"),
    ("weight 3 1 1.0", "weight 3 1 0.0", "vert 2: its weights' biases sum to 0", "vert 2"),
    ("numverts 3", "numverts 2", "more vert lines than numverts 2", "vert 2"),
]


@pytest.mark.parametrize("old,new,message,marker", MESH_ERRORS)
def test_mesh_errors(old, new, message, marker):
    assert old in MESH
    text = MESH.replace(old, new, 1)
    err = _error(text)
    assert message in err.message
    if marker is not None:
        assert err.line == line_of(text, marker), str(err)
    assert str(err).startswith(f"bad.md5:{err.line}: ")
    assert "\n" not in str(err)


ANIM_ERRORS = [
    ("numAnimatedComponents 4", "numAnimatedComponents 5", "hierarchy flags animate 4", "numAnimatedComponents"),
    ("0 57 0\t//", "0 64 0\t//", "flags 64 out of range", "tip bone"),
    ("0 57 0\t//", "0 57 2\t//", "runs past numAnimatedComponents", "tip bone"),
    ("frame 1 {", "frame 0 {", "frame 0 appears twice", "frame 0 {\n\t2"),
    ("\t2 0.3826834 0 0\n", "\t2 0.3826834 0\n", "frame 1 has 3 components", None),
    ("frameRate 24", "frameRate 0", "frameRate 0 must be positive", "frameRate"),
    ("numFrames 2", "numFrames 0", "numFrames is 0", "numFrames"),
    ("frame 1 {", "frame 7 {", "frame index 7 out of range", "frame 7"),
]


@pytest.mark.parametrize("old,new,message,marker", ANIM_ERRORS)
def test_anim_errors(old, new, message, marker):
    assert old in ANIM
    text = ANIM.replace(old, new, 1)
    err = _error(text, parse_md5anim)
    assert message in err.message, str(err)
    if marker is not None:
        first = marker.split("\n")[0]
        lines = [n for n, line in enumerate(text.splitlines(), 1) if first in line]
        if "\n" in marker:  # the second occurrence
            lines = lines[1:]
        assert err.line == lines[0], str(err)


def test_bias_renormalized_with_warning():
    text = MESH.replace("weight 3 1 1.0", "weight 3 1 0.5")
    warnings = []
    model = parse_md5mesh("w.md5mesh", text=text, warn=lambda *a: warnings.append(a))
    assert len(warnings) == 1 and "renormalized" in warnings[0][2]
    assert model.meshes[0].weight_bias[3] == pytest.approx(1.0)


def test_unreadable_and_binary(tmp_path):
    with pytest.raises(SourceError, match="No such file"):
        parse_md5mesh(tmp_path / "missing.md5mesh")
    binary = tmp_path / "b.md5mesh"
    binary.write_bytes(b"\0\1\2garbage")
    with pytest.raises(SourceError, match="binary data"):
        parse_md5mesh(binary)
