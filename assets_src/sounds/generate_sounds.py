"""Synthesize Sweet Water's sound effects and music loop as 16-bit mono WAV files.

    python assets_src/sounds/generate_sounds.py        # writes assets_src/sounds/*.wav

Deterministic: every random source is seeded, so the same script writes the same
bytes. Each sound is built from a few parts (filtered noise bursts, pitch sweeps,
inharmonic rings, envelopes) and peak-normalized to its own level, so the files
already carry a sensible mix. Loops (music, elevator hum, alarm) are periodic by
construction and carry a WAV ``smpl`` loop chunk that the sound bake reads.
"""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import numpy as np
from scipy import signal

HERE = Path(__file__).resolve().parent
FX_RATE = 44100
LONG_RATE = 22050  # loops and music: their content sits well under 11 kHz


# -- building blocks ---------------------------------------------------------------------
def times(duration: float, rate: int) -> np.ndarray:
    return np.arange(int(round(duration * rate))) / rate


def decay(t: np.ndarray, tau: float, attack: float = 0.001) -> np.ndarray:
    """Exponential decay with a short linear attack (no click at the start)."""
    return np.minimum(1.0, t / attack) * np.exp(-t / tau)


def filtered(x: np.ndarray, rate: int, kind: str, cutoff: float | tuple[float, float], order: int = 2) -> np.ndarray:
    sos = signal.butter(order, cutoff, btype=kind, fs=rate, output="sos")
    return signal.sosfilt(sos, x)


def noise(n: int, rng: np.random.Generator) -> np.ndarray:
    return rng.standard_normal(n)


def sweep(t: np.ndarray, f0: float, f1: float, rate: int, curve: float = 1.0) -> np.ndarray:
    """Sine whose pitch glides from f0 to f1 (exponentially) over the whole span."""
    frac = (t / t[-1]) ** curve if len(t) > 1 else t
    freq = f0 * (f1 / f0) ** frac
    return np.sin(2 * np.pi * np.cumsum(freq) / rate)


def ring(t: np.ndarray, partials: list[tuple[float, float, float]]) -> np.ndarray:
    """Sum of decaying sines: (frequency, amplitude, decay time)."""
    return sum(a * np.sin(2 * np.pi * f * t) * np.exp(-t / tau) for f, a, tau in partials)


def place(total: np.ndarray, part: np.ndarray, at: float, rate: int) -> None:
    start = int(round(at * rate))
    end = min(len(total), start + len(part))
    total[start:end] += part[: end - start]


def fade_out(x: np.ndarray, rate: int, seconds: float = 0.02) -> np.ndarray:
    n = min(len(x), int(seconds * rate))
    x = x.copy()
    x[len(x) - n :] *= np.linspace(1.0, 0.0, n)
    return x


def periodic_noise(n: int, rate: int, low: float, high: float, rng: np.random.Generator) -> np.ndarray:
    """Band-limited noise that loops seamlessly (shaped in the frequency domain)."""
    spectrum = np.fft.rfft(rng.standard_normal(n))
    freqs = np.fft.rfftfreq(n, 1 / rate)
    spectrum[(freqs < low) | (freqs > high)] = 0
    out = np.fft.irfft(spectrum, n)
    return out / np.abs(out).max()


# -- the sounds -----------------------------------------------------------------------------
def gunshot(
    rng: np.random.Generator,
    rate: int,
    crack_band: tuple[float, float],
    thump: tuple[float, float],
    body: float,
    tail: float,
    length: float,
) -> np.ndarray:
    t = times(length, rate)
    n = len(t)
    crack = filtered(noise(n, rng), rate, "bandpass", crack_band) * decay(t, 0.012, 0.0003)
    boom = sweep(t, thump[0], thump[1], rate, 0.3) * decay(t, 0.07, 0.001) * body
    room = filtered(noise(n, rng), rate, "lowpass", 1800) * decay(t, tail, 0.01) * 0.35
    click = np.zeros(n)
    click[: int(0.0015 * rate)] = 1.0
    raw = 2.2 * crack + boom + room + 0.6 * click
    return fade_out(np.tanh(2.5 * raw / np.abs(raw).max()), rate)  # saturation: a denser bang


def pistol_shot(rng):
    return gunshot(rng, FX_RATE, (900, 6500), (170, 55), 0.9, 0.12, 0.5), FX_RATE


def rifle_shot(rng):
    return gunshot(rng, FX_RATE, (1500, 9000), (210, 70), 0.6, 0.08, 0.4), FX_RATE


def guard_shot(rng):
    # darker and heavier than the player's guns, so players hear who fires
    return gunshot(rng, FX_RATE, (500, 3200), (130, 45), 1.1, 0.15, 0.55), FX_RATE


def impact_metal(rng):
    rate = FX_RATE
    t = times(0.55, rate)
    hit = filtered(noise(len(t), rng), rate, "highpass", 2500) * decay(t, 0.006, 0.0002)
    clang = ring(t, [(2150, 0.5, 0.09), (3420, 0.35, 0.06), (5230, 0.25, 0.04), (7110, 0.15, 0.03)])
    whine_t = times(0.38, rate)
    vibrato = 1 + 0.02 * np.sin(2 * np.pi * 38 * whine_t)
    freq = 3400 * (1150 / 3400) ** (whine_t / whine_t[-1]) * vibrato
    whine = np.sin(2 * np.pi * np.cumsum(freq) / rate) * np.sin(np.pi * whine_t / whine_t[-1]) ** 1.5 * 0.45
    out = 1.5 * hit + clang
    place(out, whine, 0.02, rate)
    return fade_out(out, rate), rate


def hit_flesh(rng):
    rate = FX_RATE
    t = times(0.28, rate)
    thud = filtered(noise(len(t), rng), rate, "lowpass", 380) * decay(t, 0.05, 0.002) * 3.0
    body = sweep(t, 120, 60, rate) * decay(t, 0.06, 0.002)
    squelch = filtered(noise(len(t), rng), rate, "bandpass", (600, 1400)) * decay(t, 0.03, 0.004) * 0.8
    return fade_out(thud + body + squelch, rate), rate


def footstep(rng, pitch: float):
    rate = FX_RATE
    t = times(0.22, rate)
    heel = filtered(noise(len(t), rng), rate, "lowpass", 900 * pitch) * decay(t, 0.018, 0.001) * 2.5
    deck = ring(t, [(310 * pitch, 0.5, 0.03), (870 * pitch, 0.35, 0.025), (1630 * pitch, 0.2, 0.015)])
    scuff = filtered(noise(len(t), rng), rate, "bandpass", (2000, 6000)) * decay(t, 0.01, 0.002) * 0.25
    out = heel + deck * decay(t, 1.0, 0.001)
    place(out, scuff[: int(0.05 * rate)], 0.012, rate)
    return fade_out(out, rate), rate


def jump(rng):
    rate = FX_RATE
    t = times(0.3, rate)
    env = np.sin(np.pi * np.clip(t / 0.26, 0, 1)) ** 2
    source = noise(len(t), rng)
    # the air past the body: a low band fading into a high one (a rising whoosh)
    low = filtered(source, rate, "bandpass", (350, 1100))
    high = filtered(source, rate, "bandpass", (1400, 3800))
    rise = np.clip(t / 0.26, 0, 1)
    whoosh = (1 - rise) * low + rise * high * 0.8
    grunt = filtered(noise(len(t), rng), rate, "lowpass", 300) * decay(t, 0.03, 0.002)
    return fade_out(whoosh * env + 0.8 * grunt, rate), rate


def land(rng):
    rate = FX_RATE
    t = times(0.45, rate)
    thud = filtered(noise(len(t), rng), rate, "lowpass", 250) * decay(t, 0.07, 0.002) * 3.0
    boom = sweep(t, 95, 45, rate) * decay(t, 0.09, 0.003)
    clank = ring(t, [(240, 0.5, 0.12), (655, 0.4, 0.08), (1410, 0.25, 0.05), (2630, 0.12, 0.03)])
    return fade_out(thud + boom + 0.8 * clank, rate), rate


def door_open(rng):
    rate = FX_RATE
    t = times(1.3, rate)
    n = len(t)
    # servo: a buzzy saw gliding up, through a resonant low-pass, shaped by the travel
    freq = 95 + 55 * np.clip(t / 0.9, 0, 1) + 4 * np.sin(2 * np.pi * 7 * t)
    phase = np.cumsum(freq) / rate
    saw = 2 * (phase % 1.0) - 1
    servo = filtered(saw, rate, "bandpass", (150, 1400)) * np.clip(t / 0.05, 0, 1) * np.clip((0.95 - t) / 0.08, 0, 1)
    hiss = filtered(noise(n, rng), rate, "bandpass", (3000, 11000)) * decay(t, 0.14, 0.03) * 0.6
    clunk_t = times(0.3, rate)
    clunk = filtered(noise(len(clunk_t), rng), rate, "lowpass", 500) * decay(clunk_t, 0.04, 0.001) * 2 + ring(
        clunk_t, [(180, 0.6, 0.08), (520, 0.3, 0.05)]
    )
    out = 0.8 * servo + hiss
    place(out, clunk, 0.93, rate)
    return fade_out(out, rate), rate


def elevator_hum(rng):
    rate = LONG_RATE
    seconds = 4.0  # every frequency below is a whole number of cycles: it loops
    t = times(seconds, rate)
    hum = ring(t, [(60, 0.6, 1e9), (120, 0.35, 1e9), (180, 0.2, 1e9), (300, 0.08, 1e9)])
    wobble = 1 + 0.25 * np.sin(2 * np.pi * 0.5 * t)
    motor = periodic_noise(len(t), rate, 80, 700, rng) * 0.25
    whine = 0.05 * np.sin(2 * np.pi * 1250 * t) * (1 + 0.5 * np.sin(2 * np.pi * 0.25 * t))
    return hum * wobble + motor + whine, rate


def pickup(rng):
    rate = FX_RATE
    t = times(0.9, rate)
    out = np.zeros(len(t))
    for at, f in ((0.0, 987.8), (0.09, 1318.5), (0.18, 1975.5)):  # B5 E6 B6: a bright chime
        bell = ring(t, [(f, 0.6, 0.25), (f * 2.0, 0.2, 0.12), (f * 2.76, 0.12, 0.07)]) * decay(t, 10, 0.006)
        place(out, bell, at, rate)
    return fade_out(out, rate), rate


def click(rng, rate: int, bright: float, length: float = 0.06) -> np.ndarray:
    t = times(length, rate)
    snap = filtered(noise(len(t), rng), rate, "highpass", bright) * decay(t, 0.004, 0.0002)
    tick = ring(t, [(bright * 0.9, 0.4, 0.012), (bright * 1.7, 0.25, 0.008)])
    return 1.5 * snap + tick


def reload(rng):
    rate = FX_RATE
    t = times(1.05, rate)
    out = np.zeros(len(t))
    place(out, click(rng, rate, 1800), 0.0, rate)  # magazine release
    slide_t = times(0.12, rate)
    slide = filtered(noise(len(slide_t), rng), rate, "bandpass", (1500, 5000)) * np.hanning(len(slide_t)) * 0.3
    place(out, slide, 0.08, rate)  # magazine out
    place(out, click(rng, rate, 1300, 0.08) * 1.2, 0.5, rate)  # magazine in
    place(out, slide, 0.72, rate)  # slide back
    place(out, click(rng, rate, 2400) * 1.3, 0.86, rate)  # slide forward
    return fade_out(out, rate), rate


def dry_fire(rng):
    rate = FX_RATE
    out = click(rng, rate, 3000, 0.1)
    return fade_out(out, rate), rate


def death(rng):
    rate = FX_RATE
    t = times(1.3, rate)
    n = len(t)
    # a falling voiced groan: a saw through two formants, then the body hitting the deck
    voice_t = times(0.8, rate)
    freq = 190 * (85 / 190) ** (voice_t / voice_t[-1])
    phase = np.cumsum(freq) / rate
    saw = 2 * (phase % 1.0) - 1
    formants = filtered(saw, rate, "bandpass", (450, 900)) + 0.5 * filtered(saw, rate, "bandpass", (1100, 1600))
    env = np.clip(voice_t / 0.05, 0, 1) * np.exp(-voice_t / 0.35)
    out = np.zeros(n)
    place(out, formants * env * 1.5, 0.0, rate)
    fall_t = times(0.5, rate)
    fall = filtered(noise(len(fall_t), rng), rate, "lowpass", 300) * decay(fall_t, 0.07, 0.002) * 3 + ring(
        fall_t, [(210, 0.5, 0.1), (560, 0.3, 0.06)]
    )
    place(out, fall, 0.72, rate)
    return fade_out(out, rate), rate


def alarm(rng):
    rate = LONG_RATE
    seconds = 2.0  # two klaxon cycles; whole cycles of every tone, so it loops
    t = times(seconds, rate)
    cycle = t % 1.0
    freq = np.where(cycle < 0.5, 660.0, 520.0)
    phase = np.cumsum(freq) / rate
    square = np.tanh(4 * np.sin(2 * np.pi * phase))
    env = np.clip(np.minimum((cycle % 0.5) / 0.02, (0.5 - cycle % 0.5) / 0.02), 0, 1)
    # keep the filter's start-up out of the loop: filter two periods, keep the second
    tone = filtered(np.tile(square, 2), rate, "lowpass", 3000)[len(t) :] * env
    return tone, rate


def explosion(rng):
    rate = FX_RATE
    t = times(2.4, rate)
    n = len(t)
    crack = filtered(noise(n, rng), rate, "bandpass", (800, 7000)) * decay(t, 0.03, 0.0005) * 1.5
    rumble = filtered(noise(n, rng), rate, "lowpass", 220, order=4) * decay(t, 0.6, 0.008) * 6
    debris = filtered(noise(n, rng), rate, "bandpass", (1500, 5000)) * decay(t, 0.4, 0.05) * 0.35
    grit = (rng.random(n) < 0.003) * rng.standard_normal(n) * decay(t, 0.25, 0.05)
    sub = sweep(t, 55, 28, rate, 0.5) * decay(t, 0.5, 0.01) * 1.2
    return fade_out(crack + rumble + debris + filtered(grit, rate, "bandpass", (1000, 5000)) + sub, rate, 0.3), rate


# -- the music ----------------------------------------------------------------------------
BPM = 80.0
BEAT = 60.0 / BPM
BARS = 8
CHORDS = [  # two bars each, MIDI notes: D minor, Bb, G minor, A (the unresolved dominant)
    (38, [50, 57, 62, 65]),
    (34, [46, 53, 58, 62]),
    (31, [43, 50, 55, 58]),
    (33, [45, 52, 57, 61]),
]


def midi_hz(note: float) -> float:
    return 440.0 * 2 ** ((note - 69) / 12)


def saw_voice(t: np.ndarray, freq: float, detune_cents: float, rate: int) -> np.ndarray:
    out = np.zeros(len(t))
    for cents in (-detune_cents, 0.0, detune_cents):
        f = freq * 2 ** (cents / 1200)
        out += 2 * ((f * t + cents * 0.013) % 1.0) - 1
    return out / 3


def music_loop(rng):
    rate = LONG_RATE
    loop_seconds = BARS * 4 * BEAT  # 24 s
    tail = 3.0  # release tails fold back onto the start
    total = np.zeros(int(round((loop_seconds + tail) * rate)))
    chord_seconds = 2 * 4 * BEAT
    for i, (bass, notes) in enumerate(CHORDS):
        start = i * chord_seconds
        t = times(chord_seconds + tail, rate)
        env = np.clip(t / 1.5, 0, 1) * np.clip((chord_seconds + 1.2 - t) / 1.5, 0, 1) ** 2
        pad = sum(saw_voice(t, midi_hz(n), 9.0, rate) for n in notes)
        # a slow filter sweep opens the pad over each chord
        pad = filtered(pad, rate, "lowpass", 900, order=2) * 0.6 + filtered(pad, rate, "lowpass", 300) * 0.5
        place(total, pad * env, start, rate)
        # the pulse: eighth notes on the bass note, plucked through a closing filter
        for k in range(16):
            pt = times(BEAT / 2 + 0.1, rate)
            f = midi_hz(bass + (12 if k % 8 == 7 else 0))
            pluck = (2 * ((f * pt) % 1.0) - 1) * np.exp(-pt / 0.11) * np.clip(pt / 0.004, 0, 1)
            pluck = filtered(pluck, rate, "lowpass", 700)
            accent = 1.0 if k % 4 == 0 else 0.6
            place(total, pluck * accent * 0.9, start + k * BEAT / 2, rate)
        # a low heartbeat on beats 1 and 3
        for beat in (0, 2, 4, 6):
            kt = times(0.4, rate)
            kick = sweep(kt, 80, 38, rate, 0.4) * decay(kt, 0.12, 0.003)
            place(total, kick * 0.9, start + beat * BEAT, rate)
    # a distant metallic ping every other bar, for the ship
    for bar in range(1, BARS, 2):
        pt = times(2.5, rate)
        ping = ring(pt, [(midi_hz(86), 0.12, 0.6), (midi_hz(86) * 2.76, 0.05, 0.3)]) * np.clip(pt / 0.01, 0, 1)
        place(total, ping, bar * 4 * BEAT + 2.5 * BEAT, rate)
    air = periodic_noise(int(round(loop_seconds * rate)), rate, 200, 1500, rng) * 0.04
    n = int(round(loop_seconds * rate))
    loop = total[:n].copy()
    loop[: len(total) - n] += total[n:]  # fold the tails: the loop is seamless
    return loop + air, rate


# -- writing -------------------------------------------------------------------------------
SOUNDS = {  # name: (maker, peak dBFS, loops)
    "pistol_shot": (pistol_shot, -1.0, False),
    "rifle_shot": (rifle_shot, -1.5, False),
    "guard_shot": (guard_shot, -1.0, False),
    "impact_metal": (impact_metal, -4.0, False),
    "hit_flesh": (hit_flesh, -3.0, False),
    "footstep_1": (lambda rng: footstep(rng, 1.0), -10.0, False),
    "footstep_2": (lambda rng: footstep(rng, 1.12), -10.0, False),
    "jump": (jump, -9.0, False),
    "land": (land, -6.0, False),
    "door_open": (door_open, -5.0, False),
    "elevator_hum": (elevator_hum, -9.0, True),
    "pickup": (pickup, -5.0, False),
    "reload": (reload, -6.0, False),
    "dry_fire": (dry_fire, -8.0, False),
    "death": (death, -3.0, False),
    "alarm": (alarm, -8.0, True),
    "explosion": (explosion, -0.5, False),
    "music_loop": (music_loop, -3.0, True),
}


def to_pcm16(x: np.ndarray, peak_db: float, loop: bool) -> np.ndarray:
    if loop:
        x = x - x.mean()  # no DC in a loop; one-shots keep their silent ends
    x = x / np.abs(x).max() * 10 ** (peak_db / 20)
    return np.clip(np.round(x * 32767), -32768, 32767).astype("<i2")


def wav_bytes(pcm: np.ndarray, rate: int, loop: bool) -> bytes:
    """RIFF/WAVE, PCM 16-bit mono; loops get a ``smpl`` chunk with one forward loop."""
    data = pcm.astype("<i2").tobytes()
    chunks = [
        b"fmt " + struct.pack("<IHHIIHH", 16, 1, 1, rate, rate * 2, 2, 16),
        b"data" + struct.pack("<I", len(data)) + data,
    ]
    if loop:
        smpl = struct.pack("<9I", 0, 0, round(1e9 / rate), 60, 0, 0, 0, 1, 0)
        smpl += struct.pack("<6I", 0, 0, 0, len(pcm) - 1, 0, 0)  # end: last sample played
        chunks.append(b"smpl" + struct.pack("<I", len(smpl)) + smpl)
    body = b"WAVE" + b"".join(chunks)
    return b"RIFF" + struct.pack("<I", len(body)) + body


def main(out_dir: Path = HERE) -> list[Path]:
    written = []
    for index, (name, (maker, peak_db, loop)) in enumerate(SOUNDS.items()):
        rng = np.random.default_rng(1000 + index)
        samples, rate = maker(rng)
        path = out_dir / f"{name}.wav"
        path.write_bytes(wav_bytes(to_pcm16(np.asarray(samples, dtype=np.float64), peak_db, loop), rate, loop))
        written.append(path)
    return written


if __name__ == "__main__":
    for path in main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE):
        print(path)
