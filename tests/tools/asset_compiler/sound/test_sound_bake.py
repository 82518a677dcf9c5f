"""Sound bake: discovery, WAV decoding (PCM widths, float, stereo, loops), errors, the shipped sounds."""

from __future__ import annotations

import importlib.util
import struct
import sys
import wave
from pathlib import Path

import numpy as np
import pytest

from game.assets.pack import open_pack, write_pack
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.sound import bake as sound_bake
from tools.asset_compiler.sound import discover as sound_discover

REPO = Path(__file__).resolve().parents[4]
SOUNDS = REPO / "assets_src" / "sounds"
EXPECTED = {
    "pistol_shot",
    "rifle_shot",
    "guard_shot",
    "impact_metal",
    "hit_flesh",
    "footstep_1",
    "footstep_2",
    "jump",
    "land",
    "door_open",
    "elevator_hum",
    "pickup",
    "reload",
    "dry_fire",
    "death",
    "alarm",
    "explosion",
    "music_loop",
}


def riff(*chunks: bytes) -> bytes:
    body = b"WAVE" + b"".join(chunks)
    return b"RIFF" + struct.pack("<I", len(body)) + body


def chunk(cid: bytes, body: bytes) -> bytes:
    return cid + struct.pack("<I", len(body)) + body + (b"\0" if len(body) & 1 else b"")


def fmt(tag=1, channels=1, rate=22050, bits=16, align=None) -> bytes:
    align = channels * bits // 8 if align is None else align
    return chunk(b"fmt ", struct.pack("<HHIIHH", tag, channels, rate, rate * align, align, bits))


def smpl(start: int, end: int, count: int = 1, kind: int = 0) -> bytes:
    body = struct.pack("<9I", 0, 0, 0, 60, 0, 0, 0, count, 0)
    body += struct.pack("<6I", 0, kind, start, end, 0, 0) * count
    return chunk(b"smpl", body)


def bake_bytes(tmp_path: Path, data: bytes, name: str = "s.wav"):
    path = tmp_path / name
    path.write_bytes(data)
    warnings = BuildWarnings()
    meta, arrays = sound_bake.bake_file(path, warnings)
    return meta, arrays, warnings.lines


def test_discover_finds_every_wav(tmp_path):
    (tmp_path / "sounds").mkdir()
    for name in ("b.wav", "a.wav", "notes.txt"):
        (tmp_path / "sounds" / name).write_bytes(b"")
    jobs = sound_discover.discover(tmp_path)
    assert [(j.kind, j.name, j.output) for j in jobs] == [
        ("sound", "a", "sounds/a.swpak"),
        ("sound", "b", "sounds/b.swpak"),
    ]
    assert jobs[0].inputs == (tmp_path / "sounds" / "a.wav",)
    assert sound_discover.discover(tmp_path / "missing") == []


def test_module_is_import_light():
    code = "import sys, tools.asset_compiler.sound.discover; print('numpy' in sys.modules)"
    import subprocess

    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_shipped_sound_round_trips_through_a_pack(tmp_path):
    job = next(j for j in sound_discover.discover(REPO / "assets_src") if j.name == "dry_fire")
    meta, arrays = sound_bake.bake(job, BuildWarnings())
    write_pack(tmp_path / "dry_fire.swpak", meta, arrays)
    with wave.open(str(SOUNDS / "dry_fire.wav")) as w:
        expected = np.frombuffer(w.readframes(w.getnframes()), "<i2")
        rate = w.getframerate()
    with open_pack(tmp_path / "dry_fire.swpak") as pack:
        assert pack.kind == "sound"
        assert pack.meta["sample_rate"] == rate and pack.meta["channels"] == 1
        assert pack.meta["frames"] == len(expected)
        assert pack.meta["duration"] == pytest.approx(len(expected) / rate)
        assert pack.meta["loop"] is False
        np.testing.assert_array_equal(pack["pcm"][:, 0], expected)
        assert pack["pcm"].dtype == np.int16 and pack["pcm"].shape == (len(expected), 1)


def test_all_shipped_sounds_bake_cleanly_with_sane_levels():
    jobs = sound_discover.discover(REPO / "assets_src")
    assert {j.name for j in jobs} == EXPECTED
    for job in jobs:
        warnings = BuildWarnings()
        meta, arrays = sound_bake.bake(job, warnings)
        assert warnings.lines == [], job.name
        assert meta["sample_rate"] in (22050, 44100) and meta["channels"] == 1
        assert 3000 < meta["peak"] < 32767, job.name  # audible and not clipped
        loops = job.name in ("music_loop", "elevator_hum", "alarm")
        assert meta["loop"] is loops and (meta["loop_start"], meta["loop_end"]) == (0, meta["frames"])
    music = next(sound_bake.bake(j, BuildWarnings())[0] for j in jobs if j.name == "music_loop")
    assert 20.0 <= music["duration"] <= 30.0


def test_loops_are_seamless():
    for name in ("music_loop", "elevator_hum", "alarm"):
        _, arrays = sound_bake.bake_file(SOUNDS / f"{name}.wav")
        x = arrays["pcm"][:, 0].astype(float)
        steps = np.abs(np.diff(x))
        assert abs(x[0] - x[-1]) <= np.percentile(steps, 99.9), name


def test_generator_is_deterministic_and_matches_the_shipped_files(tmp_path):
    spec = importlib.util.spec_from_file_location("generate_sounds", SOUNDS / "generate_sounds.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    written = module.main(tmp_path)
    assert {p.stem for p in written} == EXPECTED
    for path in written:
        assert path.read_bytes() == (SOUNDS / path.name).read_bytes(), path.name


@pytest.mark.parametrize(
    "bits, tag, encode, expect",
    [
        (8, 1, lambda x: (x / 256 + 128).astype(np.uint8), lambda x: (x // 256) * 256),
        (16, 1, lambda x: x.astype("<i2"), lambda x: x),
        (32, 3, lambda x: (x / 32767).astype("<f4"), lambda x: x),
    ],
)
def test_sample_formats_become_int16(tmp_path, bits, tag, encode, expect):
    x = np.array([0, 12800, -12800, 32512, -32768 + 256], dtype=np.int64)
    data = encode(x).tobytes()
    meta, arrays, _ = bake_bytes(tmp_path, riff(fmt(tag=tag, bits=bits), chunk(b"data", data)))
    np.testing.assert_allclose(arrays["pcm"][:, 0], expect(x), atol=1)
    assert meta["source_bits"] == bits


def test_24_bit_and_stereo(tmp_path):
    left, right = np.array([1 << 22, -(1 << 22)]), np.array([-(1 << 20), 1 << 23 - 1])
    frames = np.stack([left, right], axis=1).reshape(-1)
    raw = b"".join(int(v & 0xFFFFFF).to_bytes(3, "little") for v in frames)
    meta, arrays, _ = bake_bytes(tmp_path, riff(fmt(channels=2, bits=24), chunk(b"data", raw)))
    assert meta["channels"] == 2 and arrays["pcm"].shape == (2, 2)
    np.testing.assert_array_equal(arrays["pcm"], np.round(np.stack([left, right], 1) / 256).astype(np.int16))


def test_extensible_format(tmp_path):
    body = struct.pack("<HHIIHHHHI", 0xFFFE, 1, 22050, 44100, 2, 16, 22, 16, 4) + struct.pack("<H", 1) + b"\0" * 14
    meta, arrays, _ = bake_bytes(tmp_path, riff(chunk(b"fmt ", body), chunk(b"data", np.int16([5, 6]).tobytes())))
    assert meta["frames"] == 2


def test_loop_points_from_smpl_chunk(tmp_path):
    data = (np.arange(100, dtype="<i2") * 100).tobytes()
    meta, _, warnings = bake_bytes(tmp_path, riff(fmt(), chunk(b"LIST", b"odd"), chunk(b"data", data), smpl(10, 89)))
    assert (meta["loop"], meta["loop_start"], meta["loop_end"]) == (True, 10, 90)
    meta, _, warnings = bake_bytes(tmp_path, riff(fmt(), chunk(b"data", data), smpl(0, 99, count=2, kind=1)))
    assert meta["loop_end"] == 100 and len(warnings) == 2


@pytest.mark.parametrize(
    "data, message",
    [
        (b"", "not a WAV file"),
        (b"RIFX\0\0\0\0WAVE", "not a WAV file"),
        (riff(chunk(b"data", b"\0\0")), "no fmt chunk"),
        (riff(fmt()), "no data chunk"),
        (riff(fmt(tag=2), chunk(b"data", b"\0\0")), "unsupported WAV encoding 2"),
        (riff(fmt(bits=12, align=2), chunk(b"data", b"\0\0")), "unsupported sample size 12"),
        (riff(fmt(channels=3), chunk(b"data", b"\0" * 6)), "3 channels"),
        (riff(fmt(rate=1000), chunk(b"data", b"\0\0")), "sample rate 1000"),
        (riff(fmt(align=4), chunk(b"data", b"\0\0")), "block align"),
        (riff(fmt(), chunk(b"data", b"")), "no audio frames"),
        (riff(fmt(), chunk(b"data", b"\0" * 20), smpl(0, 10)), "outside the 10 frames"),
        (riff(chunk(b"fmt ", b"\1\0"), chunk(b"data", b"\0\0")), "fmt chunk is too short"),
        (riff(fmt(), chunk(b"data", b"\0\0")) + b"LIST\x40\0\0\0abcd", "is cut short"),
    ],
)
def test_bad_files_raise_one_line_source_errors(tmp_path, data, message):
    with pytest.raises(SourceError) as info:
        bake_bytes(tmp_path, data, "bad.wav")
    text = str(info.value)
    assert message in text and text.startswith(str(tmp_path / "bad.wav")) and "\n" not in text


def test_missing_file_is_a_source_error(tmp_path):
    with pytest.raises(SourceError, match="cannot read"):
        sound_bake.bake_file(tmp_path / "gone.wav")


def test_warnings_for_truncation_clipping_and_silence(tmp_path):
    loud = np.array([32767, -32768, 0], dtype="<i2").tobytes()
    truncated = riff(fmt()) + b"data" + struct.pack("<I", 100) + loud + b"\1"
    _, arrays, warnings = bake_bytes(tmp_path, truncated)
    assert arrays["pcm"].shape == (3, 1)
    text = " ".join(warnings)
    assert "cut short" in text and "partial frame" in text and "full scale" in text
    _, _, warnings = bake_bytes(tmp_path, riff(fmt(), chunk(b"data", np.int16([3, -3]).tobytes())))
    assert "nearly silent" in warnings[0]


def test_builds_through_the_compiler_and_plays_in_the_game(tmp_path, monkeypatch):
    """Registered as the ``sound`` importer: built packs load into the game's AudioSystem."""
    import shutil

    from game.engine.audio import SilentBackend, create_audio_system
    from tools.asset_compiler import jobs
    from tools.asset_compiler.build import build

    monkeypatch.setitem(jobs.IMPORTERS, "sound", "tools.asset_compiler.sound")
    (tmp_path / "src" / "sounds").mkdir(parents=True)
    for name in ("pickup", "footstep_1", "footstep_2"):
        shutil.copy(SOUNDS / f"{name}.wav", tmp_path / "src" / "sounds")
    report = build(tmp_path / "src", tmp_path / "out")
    assert sorted(r.status for r in report.results) == ["built"] * 3
    again = build(tmp_path / "src", tmp_path / "out")
    assert {r.status for r in again.results} == {"up-to-date"}
    system = create_audio_system(tmp_path / "out" / "sounds", backend="silent")
    assert isinstance(system.backend, SilentBackend) and set(system.sounds) == {"pickup", "footstep_1", "footstep_2"}
    assert system.play("footstep", (0.0, 0.0)) is not None
    assert system.backend.plays[-1].name == "footstep_1"
