"""Audio: the silent backend sees the right plays and volumes; sound packs load; OpenAL pans."""

from __future__ import annotations

import logging
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from game.assets.pack import write_pack
from game.engine import audio
from game.engine.audio import (
    LISTENER_Z,
    MAX_DISTANCE,
    REPEAT_GAP,
    AudioSystem,
    SilentBackend,
    Sound,
    SoundError,
    create_audio_system,
    load_sound,
    load_sound_dir,
    open_backend,
)
from game.engine.log import reset_bad_data_warnings
from game.engine.settings import AudioSettings

REPO = Path(__file__).resolve().parents[3]
RATE = 22050


def tone(name: str, seconds: float = 0.5, loop: bool = False) -> Sound:
    t = np.arange(int(seconds * RATE)) / RATE
    pcm = (np.sin(2 * np.pi * 440 * t) * 8000).astype(np.int16).reshape(-1, 1)
    return Sound(name, pcm, RATE, (0, len(pcm)) if loop else None)


NAMES = [
    "pistol_shot",
    "rifle_shot",
    "guard_shot",
    "footstep_1",
    "footstep_2",
    "impact_metal",
    "hit_flesh",
    "door_open",
    "pickup",
    "explosion",
    "dry_fire",
    "alarm",
]


@pytest.fixture
def system() -> AudioSystem:
    reset_bad_data_warnings()
    sounds = {n: tone(n) for n in NAMES}
    sounds["music_loop"] = tone("music_loop", 3.0, loop=True)
    sounds["elevator_hum"] = tone("elevator_hum", 1.0, loop=True)
    return AudioSystem(SilentBackend(), sounds, master=0.5, music=0.4, effects=0.8)


def test_play_records_name_position_and_mixed_gain(system):
    backend = system.backend
    assert backend.loaded == set(system.sounds)
    voice = system.play("door_open", (3.0, 1.0), volume=0.5)
    record = backend.plays[-1]
    assert (record.voice, record.name, record.position) == (voice, "door_open", (3.0, 1.0))
    assert record.gain == pytest.approx(0.5 * 0.8 * 0.5) and record.pitch == 1.0 and not record.loop


def test_volumes_apply_to_playing_voices(system):
    fx = system.play("pickup", (0, 0))
    music = system.play_music("music_loop")
    system.set_volumes(master=1.0, music=0.25, effects=0.5)
    assert system.backend.gains[fx] == pytest.approx(0.5)
    assert system.backend.gains[music] == pytest.approx(0.25)
    system.apply_settings(AudioSettings(master=0.0, music=1.0, effects=1.0))
    assert system.backend.gains[fx] == 0.0 and system.backend.gains[music] == 0.0
    system.set_volumes(master=7)  # clamped to 0..1
    assert system.master == 1.0


def test_music_is_not_positional_and_does_not_restart(system):
    voice = system.play_music("music_loop")
    record = system.backend.plays[-1]
    assert record.position is None and record.loop and record.gain == pytest.approx(0.4 * 0.5)
    assert system.play_music("music_loop") == voice and len(system.backend.plays) == 1
    system.update(10.0)  # loops keep playing
    assert system.backend.is_playing(voice) and system.music_name == "music_loop"
    system.stop_music()
    assert not system.backend.is_playing(voice) and system.music_name is None


def test_finished_voices_are_dropped(system):
    voice = system.play("pickup", (0, 0))
    system.update(0.3)
    assert system.backend.is_playing(voice) and system.active_voices == 1
    system.update(0.3)
    assert not system.backend.is_playing(voice) and system.active_voices == 0


def test_variant_groups_alternate(system):
    names = []
    for _ in range(4):
        system.play("footstep", (0, 0))
        system.update(0.2)
        names.append(system.backend.plays[-1].name)
    assert names == ["footstep_1", "footstep_2", "footstep_1", "footstep_2"]


def test_same_sound_in_one_step_is_not_stacked(system):
    assert system.play("guard_shot", (1, 0)) is not None
    assert system.play("guard_shot", (2, 0)) is None
    assert system.play("rifle_shot", (2, 0)) is not None  # another sound is fine
    system.update(REPEAT_GAP)
    assert system.play("guard_shot", (2, 0)) is not None


def test_far_sounds_are_not_started(system):
    system.set_listener(100.0, 0.0)
    assert system.backend.listener == (100.0, 0.0)
    assert system.play("pickup", (0.0, 0.0)) is None
    assert system.play("pickup", (100.0 + MAX_DISTANCE * 0.5, 0.0)) is not None


def test_voice_limit_drops_the_oldest_effect(system):
    system.max_voices = 3
    music = system.play_music("music_loop")
    voices = []
    for name in ["pistol_shot", "rifle_shot", "guard_shot", "impact_metal"]:
        voices.append(system.play(name, (0, 0)))
    assert not system.backend.is_playing(voices[0])
    assert all(system.backend.is_playing(v) for v in voices[1:]) and system.backend.is_playing(music)


def test_unknown_sound_warns_once(system, caplog):
    with caplog.at_level(logging.WARNING):
        assert system.play("kazoo") is None
        assert system.play("kazoo") is None
    assert caplog.text.count("kazoo") == 1 and system.backend.plays == []


def test_pitch_jitter_is_small_and_seeded(system):
    system.play("pistol_shot", (0, 0))
    pitch = system.backend.plays[-1].pitch
    assert pitch != 1.0 and abs(pitch - 1.0) <= 0.03
    again = AudioSystem(SilentBackend(), system.sounds)
    again.play("pistol_shot", (0, 0))
    assert again.backend.plays[-1].pitch == pitch


def event(kind, source=None, **data):
    return SimpleNamespace(kind=kind, source=source, data=data)


def test_world_events_pick_their_sounds(system):
    player = SimpleNamespace(kind="player", inventory=SimpleNamespace(current="rifle"), position=(1.0, 2.0))
    guard = SimpleNamespace(kind="guard", position=(5.0, 2.0))
    system.handle_event(event("shot", player, position=(1.5, 2.5)))
    system.handle_event(event("shot", guard, position=(4.5, 2.5)))
    system.handle_event(event("impact", None, position=(9.0, 1.0)))
    system.handle_event(event("door", SimpleNamespace(position=(7.0, 0.0))))
    system.handle_event(event("guard_state", guard, state="patrol"))  # makes no sound
    played = [(r.name, r.position) for r in system.backend.plays]
    assert played == [
        ("rifle_shot", (1.5, 2.5)),
        ("guard_shot", (4.5, 2.5)),
        ("impact_metal", (9.0, 1.0)),
        ("door_open", (7.0, 0.0)),
    ]


def test_elevator_hum_follows_the_elevator_until_it_stops(system):
    lift = SimpleNamespace(position=(0.0, 0.0))
    voice = system.handle_event(event("elevator_start", lift, position=lift.position))
    assert system.backend.plays[-1].loop
    lift.position = (0.0, 4.0)
    system.update(0.5)
    assert system.backend.positions[voice] == (0.0, 4.0)
    system.handle_event(event("elevator_stop", lift))
    assert not system.backend.is_playing(voice)


def test_close_stops_everything(system):
    system.play_music("music_loop")
    system.play("pickup")
    system.close()
    assert system.backend.closed and system.backend.voices == {} and system.active_voices == 0


def test_open_backend_choices(monkeypatch, caplog):
    assert isinstance(open_backend("silent"), SilentBackend)
    with pytest.raises(ValueError):
        open_backend("speakers")

    def no_device():
        raise audio.AudioUnavailable("no OpenAL device (test)")

    monkeypatch.setattr(audio.OpenALBackend, "create", staticmethod(no_device))
    caplog.clear()  # "silent, asked for" above is caught too when an earlier test left INFO on
    with caplog.at_level(logging.INFO, logger="game.engine.audio"):
        assert isinstance(open_backend("auto"), SilentBackend)
        assert isinstance(open_backend("openal"), SilentBackend)
    levels = [(r.levelname, r.getMessage()) for r in caplog.records]
    assert levels == [
        ("INFO", "audio: silent backend (no OpenAL device (test))"),
        ("WARNING", "audio: silent backend (no OpenAL device (test))"),
    ]


def write_sound_pack(path: Path, sound: Sound, **meta) -> None:
    base = {
        "kind": "sound",
        "sample_rate": sound.sample_rate,
        "channels": sound.channels,
        "frames": sound.frames,
        "loop": sound.loop is not None,
        "loop_start": sound.loop[0] if sound.loop else 0,
        "loop_end": sound.loop[1] if sound.loop else sound.frames,
    }
    base.update(meta)
    write_pack(path, base, {"pcm": sound.pcm})


def test_sound_packs_load_and_bad_ones_are_skipped(tmp_path, caplog):
    reset_bad_data_warnings()
    write_sound_pack(tmp_path / "hum.swpak", tone("hum", 1.0, loop=True))
    write_sound_pack(tmp_path / "badloop.swpak", tone("x"), loop=True, loop_start=5, loop_end=10**9)
    write_pack(tmp_path / "texture.swpak", {"kind": "texture"}, {"rgba": np.zeros((2, 2, 4), np.uint8)})
    (tmp_path / "junk.swpak").write_bytes(b"garbage")
    hum = load_sound(tmp_path / "hum.swpak")
    assert hum.loop == (0, RATE) and hum.duration == pytest.approx(1.0)
    with pytest.raises(SoundError, match="not a sound pack"):
        load_sound(tmp_path / "texture.swpak")
    with caplog.at_level(logging.WARNING):
        sounds = load_sound_dir(tmp_path)
    assert list(sounds) == ["hum"]
    assert "bad loop" in caplog.text and "junk.swpak" in caplog.text and "not a sound pack" in caplog.text


def test_create_audio_system_from_baked_packs(tmp_path):
    write_sound_pack(tmp_path / "pickup.swpak", tone("pickup"))
    system = create_audio_system(tmp_path, AudioSettings(master=1.0, music=1.0, effects=0.5), backend="silent")
    system.play("pickup", (0, 0))
    assert system.backend.plays[-1].gain == pytest.approx(0.5)
    assert create_audio_system(tmp_path / "nothing", backend="silent").sounds == {}


OPENAL_SCRIPT = textwrap.dedent("""
    import sys, time
    import numpy as np
    from game.engine.audio import AudioSystem, Sound, open_backend
    t = np.arange(22050) / 44100
    pcm = (np.sin(2 * np.pi * 440 * t) * 12000).astype(np.int16).reshape(-1, 1)
    backend = open_backend("openal")
    print(backend.name)
    system = AudioSystem(backend, {"tone": Sound("tone", pcm, 44100)}, master=1, effects=1)
    system.set_listener(10.0, 0.0)
    system.play("tone", (10.0 + float(sys.argv[1]), 0.0))
    for _ in range(40):
        time.sleep(1 / 60)
        system.update(1 / 60)
    system.close()
""")


def read_wav_frames(data: bytes) -> np.ndarray:
    """Stereo frames of openal-soft's wave output (PCM 16 or float 32, maybe extensible)."""
    pos, chunks = 12, {}
    while pos + 8 <= len(data):
        size = int.from_bytes(data[pos + 4 : pos + 8], "little")
        chunks[data[pos : pos + 4]] = data[pos + 8 : pos + 8 + size]
        pos += 8 + size + (size & 1)
    channels = int.from_bytes(chunks[b"fmt "][2:4], "little")
    bits = int.from_bytes(chunks[b"fmt "][14:16], "little")
    dtype = {16: "<i2", 32: "<f4"}[bits]
    frames = np.frombuffer(chunks[b"data"][: len(chunks[b"data"]) // (bits // 8) * (bits // 8)], dtype)
    frames = frames[: len(frames) // channels * channels].reshape(-1, channels).astype(float)
    return frames * (32768.0 if bits == 32 else 1.0)


def test_openal_backend_pans_positional_sounds(tmp_path):
    """Real OpenAL (openal-soft's wave-file device): a sound right of the listener is louder on the right."""
    levels = {}
    for side in (6.0, -6.0):
        out = tmp_path / f"out{side}.wav"
        conf = tmp_path / "alsoft.conf"
        conf.write_text(f"[general]\nchannels = stereo\n[wave]\nfile = {out}\n")
        env = {"ALSOFT_CONF": str(conf), "ALSOFT_DRIVERS": "wave", "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
        result = subprocess.run(
            [sys.executable, "-c", OPENAL_SCRIPT, str(side)],
            cwd=REPO,
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert result.returncode == 0, result.stderr[-2000:]
        if result.stdout.split()[:1] != ["openal"] or not out.exists():
            pytest.skip("no openal-soft wave device here")
        pcm = read_wav_frames(out.read_bytes())
        levels[side] = np.sqrt((pcm**2).mean(axis=0))
    right, left = levels[6.0], levels[-6.0]
    assert right[1] > 2 * right[0] and left[0] > 2 * left[1]
    assert right.max() > 100


def test_listener_geometry_constants():
    assert 0 < LISTENER_Z < MAX_DISTANCE


def test_create_audio_reads_the_sounds_folder_of_an_asset_tree(tmp_path):
    (tmp_path / "sounds").mkdir()
    write_sound_pack(tmp_path / "sounds" / "pickup.swpak", tone("pickup"))
    system = audio.create_audio(AudioSettings(), asset_root=tmp_path, backend="silent")
    assert list(system.sounds) == ["pickup"] and system.master == AudioSettings().master
