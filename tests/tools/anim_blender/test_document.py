"""The blender's editing model without a window: edits, undo/redo, patterns, saving
(comments kept, pack rebuilt and matching), bad files, and the preview's mix (fades,
priority overrides) against the game runtime playing the baked pack."""

from __future__ import annotations

import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from game.anim.animator import Animator
from game.anim.model import load_model
from game.assets.pack import encode_pack, load_pack_bytes
from tools.anim_blender.document import AnimDocument, DocumentError
from tools.anim_blender.mix import Mix

MODELS = Path(__file__).resolve().parents[3] / "assets_src" / "models"
UPPER = [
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
    "weapon",
]


@pytest.fixture
def soldier(tmp_path: Path) -> Path:
    folder = tmp_path / "models" / "soldier"
    shutil.copytree(MODELS / "soldier", folder)
    return folder


def joints(doc: AnimDocument, names: list[str]) -> frozenset[int]:
    return frozenset(doc.joint_names.index(n) for n in names)


def test_open_reads_the_bakes_settings(soldier: Path) -> None:
    doc = AnimDocument.open(soldier)
    assert len(doc.joint_names) == 22 and "fire" in doc.clips and not doc.dirty
    fire = doc.settings["fire"]
    assert (fire.priority, fire.loop, fire.fade, fire.explicit) == (3, False, 0.1, True)
    assert fire.prioritized == joints(doc, UPPER)
    assert doc.patterns("fire") == ["spine_2/**"]
    assert not doc.settings["run"].explicit


def test_edits_undo_redo(soldier: Path) -> None:
    doc = AnimDocument.open(soldier)
    assert doc.set_priority("fire", 2) and doc.set_loop("fire", True)
    assert not doc.set_loop("fire", True)  # no change: no undo step
    doc.set_fade("fire", 0.2, merge=True)
    doc.set_fade("fire", 0.3, merge=True)  # one drag: one step
    doc.set_subtree("fire", doc.joint_names.index("l_thigh"), True)
    doc.set_joint("fire", doc.joint_names.index("head"), False)
    assert len(doc.undo_stack) == 5 and doc.dirty
    assert doc.patterns("fire") == ["spine_2", "neck", "l_shoulder/**", "r_shoulder/**", "l_thigh/**"]
    assert doc.undo() == "prioritized joints of fire"
    assert doc.undo() == "prioritized joints of fire"
    assert doc.undo() == "fade of fire" and doc.settings["fire"].fade == 0.1
    assert doc.redo() == "fade of fire" and doc.settings["fire"].fade == 0.3
    doc.set_priority("fire", 4)  # a new edit drops the redo stack
    assert doc.redo() is None
    for _ in range(10):
        doc.undo()
    assert not doc.dirty and doc.settings == doc.saved
    with pytest.raises(DocumentError, match="0..4"):
        doc.set_priority("fire", 5)
    with pytest.raises(DocumentError, match="fade"):
        doc.set_fade("fire", -1)


def test_save_keeps_comments_and_bakes_matching_pack(soldier: Path, tmp_path: Path) -> None:
    toml = soldier / "soldier.anim.toml"
    before = toml.read_text()
    doc = AnimDocument.open(soldier)
    doc.set_priority("fire", 2)
    doc.set_fade("fire", 0.25)
    doc.set_joints("fire", sorted(doc.settings["fire"].prioritized), False)
    doc.set_subtree("fire", doc.joint_names.index("spine_1"), True)
    doc.set_loop("idle", False)
    pack_path = doc.save(tmp_path / "out")
    assert not doc.dirty and pack_path == tmp_path / "out" / "models" / "soldier.swpak"
    after = toml.read_text()
    for line in before.splitlines():  # every comment line is still there
        if line.lstrip().startswith("#"):
            assert line in after
    assert "scale = 0.0254               # MD5 inches to metres" in after
    data = tomllib.loads(after)["animations"]
    assert data["fire"] == {"priority": 2, "loop": False, "prioritized": ["spine_1/**"], "fade": 0.25}
    assert data["idle"]["loop"] is False and data["run"] == {"priority": 0, "loop": True, "fade": 0.15}
    assert not list(soldier.glob("*.tmp"))
    model = load_model(pack_path)
    for name, s in doc.settings.items():
        clip = model.clips[name]
        assert (clip.priority, clip.loop, clip.fade) == (s.priority, s.loop, s.fade), name
        assert frozenset(np.flatnonzero(clip.prioritized).tolist()) == s.prioritized, name
    reopened = AnimDocument.open(soldier)
    assert reopened.settings == doc.settings


def test_save_without_a_toml_writes_a_new_one(soldier: Path, tmp_path: Path) -> None:
    (soldier / "soldier.anim.toml").unlink()
    doc = AnimDocument.open(soldier)
    assert doc.settings["fire"].priority == 0 and not doc.settings["fire"].explicit
    doc.set_priority("fire", 3)
    doc.set_subtree("fire", doc.joint_names.index("spine_2"), True)
    doc.save(tmp_path / "out")
    text = (soldier / "soldier.anim.toml").read_text()
    assert text.startswith("# soldier:")
    assert tomllib.loads(text)["animations"] == {
        "fire": {"priority": 3, "loop": True, "fade": 0.0, "prioritized": ["spine_2/**"]}
    }


def test_bad_files_are_one_line_errors(soldier: Path, tmp_path: Path) -> None:
    toml = soldier / "soldier.anim.toml"
    toml.write_text(toml.read_text().replace("priority = 3", "priority = 9", 1))
    with pytest.raises(DocumentError) as err:
        AnimDocument.open(soldier)
    assert "soldier.anim.toml:" in str(err.value) and "0..4" in str(err.value) and "\n" not in str(err.value)
    toml.write_text("[animations.fire\n")
    with pytest.raises(DocumentError, match="TOML syntax"):
        AnimDocument.open(soldier)
    with pytest.raises(DocumentError, match="not a folder"):
        AnimDocument.open(tmp_path / "nowhere")


def _mix(doc: AnimDocument) -> tuple[Mix, object]:
    model = load_model(load_pack_bytes(encode_pack(doc.meta, doc.arrays)))
    return Mix(model, doc.settings), model


def test_mix_overrides_fades_and_matches_the_runtime(soldier: Path, tmp_path: Path) -> None:
    doc = AnimDocument.open(soldier)
    mix, _ = _mix(doc)
    mix.set_active("run", True)
    mix.set_active("fire", True)
    mix.advance(0.05)  # half of fire's 0.1 s fade-in
    assert abs(mix.weight("fire") - 0.5) < 1e-6 and mix.weight("run") == 1.0
    mix.advance(0.1)
    drivers = mix.drivers()
    assert {doc.joint_names[j] for j, d in enumerate(drivers) if d == "fire"} == set(UPPER)
    # an edit shows at once: fire over everything
    doc.set_subtree("fire", 0, True)
    mix.apply_settings(doc.settings)
    assert set(mix.drivers()) == {"fire"}
    # the saved pack played by the game runtime gives the same pose
    doc.save(tmp_path / "out")
    baked = Animator.from_model(load_model(tmp_path / "out" / "models" / "soldier.swpak"))
    for inst in mix.animator.layers():
        mine = baked.play(inst.name, time=inst.time)
        mine.age = inst.age
    assert np.allclose(baked.model_matrices(), mix.model_matrices(), atol=1e-6)
    # a one-shot in the mix plays again; taking it out fades it out
    for _ in range(20):
        mix.advance(0.05)
    assert mix.instance("fire") is not None
    mix.set_active("fire", False)
    mix.advance(0.05)
    assert 0.0 < mix.weight("fire") < 1.0
    mix.advance(0.1)
    assert mix.instance("fire") is None and set(mix.drivers()) == {"run"}


def test_mix_transport(soldier: Path) -> None:
    doc = AnimDocument.open(soldier)
    mix, _ = _mix(doc)
    mix.set_active("walk", True)
    mix.set_speed("walk", 0.5)
    mix.advance(0.2)
    assert abs(mix.time("walk") - 0.1) < 1e-9
    mix.set_paused("walk", True)
    mix.advance(0.2)
    assert abs(mix.time("walk") - 0.1) < 1e-9
    mix.scrub("walk", 0.7)
    assert abs(mix.time("walk") - 0.7) < 1e-9
    mix.playing = False
    key = mix.pose_key()
    mix.advance(0.3)
    assert mix.pose_key() == key
    mix.scrub("reload", 1.0)  # scrubbing adds it to the mix
    assert mix.tracks["reload"].active and abs(mix.time("reload") - 1.0) < 1e-9
    mix.restart()
    assert mix.time("walk") == 0.0 and mix.time("reload") == 0.0


def test_the_cli_specs_pose_the_baked_pack_like_the_mix(soldier: Path, tmp_path: Path) -> None:
    """`sweetwater-assets preview/export --anim ...` (pose_animator) gives the editor's pose."""
    from tools.asset_compiler.export import parse_anim_spec, pose_animator

    doc = AnimDocument.open(soldier)
    doc.set_fade("fire", 0.3)
    doc.save(tmp_path / "out")
    mix, _ = _mix(doc)
    mix.apply_settings(doc.settings)
    mix.set_active("run", True)
    mix.set_active("fire", True)
    mix.advance(0.125)  # fire still fading in
    assert 0.0 < mix.weight("fire") < 1.0
    specs = mix.cli_specs()
    assert [s.split("@")[0] for s in specs] == ["run", "fire"]
    baked = load_model(tmp_path / "out" / "models" / "soldier.swpak")
    animator = pose_animator(baked, [parse_anim_spec(s) for s in specs])
    assert np.allclose(animator.model_matrices(), mix.model_matrices(), atol=1e-5)
