"""Each pack kind's module (game/assets/<kind>.py): what its writer lays out, its reader hands
back, and a pack that breaks the layout is refused with a one-line PackError."""

from __future__ import annotations

import numpy as np
import pytest

from game.assets import model as model_format
from game.assets import particle as particle_format
from game.assets import sound as sound_format
from game.assets import texture as texture_format
from game.assets.pack import Pack, PackError, encode_pack, load_pack_bytes


def packed(meta: dict, arrays: dict) -> Pack:
    return load_pack_bytes(encode_pack(meta, arrays), name="mem.swpak")


# ---------------------------------------------------------------- model


def two_joint_model() -> model_format.ModelData:
    """A root and a child, one quad mesh (two triangles, one weight per vertex), one clip."""
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float64)
    mesh = model_format.MeshData(
        name="body",
        shader="body.tga",
        visible=True,
        positions=positions,
        normals=np.tile([0.0, 0.0, 1.0], (4, 1)),
        tangents=np.tile([1.0, 0.0, 0.0, 1.0], (4, 1)),
        uvs=positions[:, :2],
        triangles=np.array([[0, 1, 2], [0, 2, 3]]),
        skin_joints=np.array([[0, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]]),
        skin_weights=np.array([[1.0, 0, 0, 0]] * 4),
        weights={
            "weight_start": np.arange(4),
            "weight_count": np.ones(4, int),
            "weight_joint": np.array([0, 1, 1, 0]),
            "weight_bias": np.ones(4),
            "weight_pos": positions,
        },
        textures={"color": np.full((2, 2, 4), 200, np.uint8)},
        texture_files={"color": "body.png"},
    )
    frames = 3
    clip = model_format.ClipData(
        name="wave",
        frame_rate=24.0,
        pos=np.zeros((frames, 2, 3)),
        quat=np.tile([0.0, 0.0, 0.0, 1.0], (frames, 2, 1)),
        bounds=np.zeros((frames, 2, 3)),
        loop=False,
        priority=2,
        prioritized=[1],
        fade=0.25,
        source="wave.md5anim",
    )
    return model_format.ModelData(
        name="tiny",
        joints=["root", "arm"],
        parents=np.array([-1, 0]),
        bind_pos=np.zeros((2, 3)),
        bind_quat=np.tile([0.0, 0.0, 0.0, 1.0], (2, 1)),
        inverse_bind=np.tile(np.eye(4), (2, 1, 1)),
        meshes=[mesh],
        clips=[clip],
        bounds=np.array([[0, 0, 0], [1, 1, 0]], np.float64),
        scale=0.5,
        source={"mesh": "tiny.md5mesh", "scale": 0.5},
    )


def test_model_writer_and_reader_agree() -> None:
    meta, arrays = model_format.model_pack(two_joint_model(), "test")
    assert meta["kind"] == model_format.KIND and meta["meshes"][0]["influences"] == 4
    assert arrays[model_format.mesh_section("skin_joints")].dtype == np.uint16
    assert model_format.texture_section(0, "color") in arrays
    data = model_format.read_model(packed(meta, arrays))
    (mesh,) = data.meshes
    assert mesh.texture_files == {"color": "body.png"} and mesh.textures["color"].shape == (2, 2, 4)
    assert np.array_equal(mesh.triangles, [[0, 1, 2], [0, 2, 3]]) and mesh.positions.dtype == np.float32
    (clip,) = data.clips
    assert (clip.name, clip.frame_rate, clip.loop, clip.priority, clip.fade) == ("wave", 24.0, False, 2, 0.25)
    assert clip.prioritized.tolist() == [1] and clip.pos.shape == (3, 2, 3)
    assert meta["animations"][0]["duration"] == pytest.approx(2 / 24) and data.scale == 0.5


def test_the_runtime_model_wraps_the_format_as_skeleton_and_clips() -> None:
    from game.anim.model import load_model

    model = load_model(packed(*model_format.model_pack(two_joint_model(), "test")))
    assert model.skeleton.names == ["root", "arm"] and model.skeleton.parents.tolist() == [-1, 0]
    assert model.clip("wave").prioritized.tolist() == [False, True] and model.scale == 0.5
    with pytest.raises(KeyError, match="has no animation 'run'"):
        model.clip("run")


def test_a_model_whose_triangles_leave_the_mesh_is_refused() -> None:
    meta, arrays = model_format.model_pack(two_joint_model(), "test")
    arrays[model_format.mesh_section("triangles")] = np.array([[0, 1, 9], [0, 2, 3]], np.uint32)
    with pytest.raises(PackError, match="mesh 0: triangle indices out of range"):
        model_format.read_model(packed(meta, arrays))
    with pytest.raises(PackError, match="not a model pack"):
        model_format.read_model(packed({**meta, "kind": "level"}, arrays))


# ---------------------------------------------------------------- texture


def test_texture_writer_checks_levels_and_the_reader_reads_them(tmp_path) -> None:
    from game.assets.pack import write_pack

    levels = [np.zeros((4, 8, 4), np.uint8), np.zeros((2, 4, 4), np.uint8)]
    meta, arrays = texture_format.texture_pack("t", "rgba8", "color", True, "color", True, levels, [(8, 4), (4, 2)])
    assert sorted(arrays) == [texture_format.mip_section(0), texture_format.mip_section(1)]
    write_pack(tmp_path / "t.swpak", meta, arrays)
    texture = texture_format.load_texture(tmp_path / "t.swpak")
    assert (texture.width, texture.height, texture.srgb, len(texture.levels)) == (8, 4, True, 2)
    with pytest.raises(ValueError, match="level 1"):
        texture_format.texture_pack("t", "rgba8", "color", True, "color", True, levels, [(8, 4), (8, 4)])


# ---------------------------------------------------------------- sound


def test_sound_writer_and_reader_agree() -> None:
    pcm = (np.arange(200, dtype=np.int16) - 100).reshape(100, 2)
    meta, arrays = sound_format.sound_pack(sound_format.SoundData(pcm, 22050, (10, 90)), "s.wav", 16, 100)
    assert (meta["frames"], meta["channels"], meta["loop_start"], meta["loop_end"]) == (100, 2, 10, 90)
    data = sound_format.read_sound(packed(meta, arrays))
    assert data.sample_rate == 22050 and data.loop == (10, 90) and np.array_equal(data.pcm, pcm)
    with pytest.raises(PackError, match="bad sample_rate 4000"):
        sound_format.read_sound(packed({**meta, "sample_rate": 4000}, arrays))
    with pytest.raises(PackError, match=r"bad loop 10\.\.500"):
        sound_format.read_sound(packed({**meta, "loop_end": 500}, arrays))


def test_the_engine_reports_a_bad_sound_pack_as_one_sound_error(tmp_path) -> None:
    from game.assets.pack import write_pack
    from game.engine.audio.sounds import SoundError, load_sound

    write_pack(tmp_path / "x.swpak", {"kind": "model"}, {"pcm": np.zeros((4, 1), np.int16)})
    with pytest.raises(SoundError, match=r"x\.swpak: not a sound pack$"):
        load_sound(tmp_path / "x.swpak")


# ---------------------------------------------------------------- particle


def particle_contents(lut_size: int = 8) -> particle_format.ParticlePack:
    tables = {name: np.zeros((lut_size, *row), np.float32) for name, row in particle_format.TABLES.items()}
    return particle_format.ParticlePack(
        effect={"version": 1, "emitters": [{"name": "a"}]},
        emitters=[particle_format.EmitterTables("emitters[0]", "a", tables)],
        lut_size=lut_size,
        textures={"puff": np.zeros((2, 2, 4), np.uint8)},
        source="a.particle.json",
    )


def test_particle_writer_and_reader_agree() -> None:
    meta, arrays = particle_format.particle_pack(particle_contents())
    assert meta["textures"] == {"puff": particle_format.texture_section(0)}
    assert particle_format.table_section(0, "color") in arrays and meta["source"] == "a.particle.json"
    read = particle_format.read_particle_pack(packed(meta, arrays))
    assert read.effect == meta["effect"] and read.lut_size == 8 and list(read.textures) == ["puff"]
    (emitter,) = read.emitters
    assert emitter.path == "emitters[0]" and emitter.tables["color"].shape == (8, 4)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda m, a: ({**m, "particle_version": 2}, a), "particle_version: unsupported version 2"),
        (lambda m, a: ({**m, "lut_size": 0}, a), "lut_size: must be a positive integer"),
        (lambda m, a: (m, {k: v for k, v in a.items() if k != "e0.speed"}), "e0.speed: missing section"),
        (lambda m, a: (m, {**a, "e0.color": np.zeros((8, 3), np.float32)}), r"e0.color: must be float32"),
        (lambda m, a: ({**m, "textures": {"puff": "tex.7"}}, a), "textures.puff: missing or not"),
    ],
)
def test_a_particle_pack_that_breaks_the_layout_is_refused(edit, message: str) -> None:
    meta, arrays = edit(*particle_format.particle_pack(particle_contents()))
    with pytest.raises(PackError, match=message):
        particle_format.read_particle_pack(packed(meta, arrays))


# ---------------------------------------------------------------- the layer


def test_the_format_layer_imports_no_runtime_package() -> None:
    """game.assets is layer 0 (docs/architecture.md): the standard library, numpy, game.errors."""
    import ast
    from pathlib import Path

    folder = Path(model_format.__file__).parent
    for path in sorted(folder.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            names += [a.name for a in node.names] if isinstance(node, ast.Import) else []
            for name in names:
                if name.startswith("game."):
                    assert name == "game.errors" or name.startswith("game.assets."), f"{path.name} imports {name}"
