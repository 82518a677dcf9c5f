"""The sound bake: ``sounds/<name>.wav`` -> 16-bit PCM the game plays as is (layout: game.assets.sound).

Reads RIFF/WAVE itself (PCM 8/16/24/32-bit, 32/64-bit float, WAVE_FORMAT_EXTENSIBLE)
so that a bad file gets one clear line, and so that the ``smpl`` chunk's loop points
survive (Python's ``wave`` drops them). Everything becomes int16 frames x channels;
the meta carries the rate, length and the loop (frames, end exclusive).
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from game.assets.sound import CHANNELS, MAX_RATE, MIN_RATE, SoundData, sound_pack
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob

PCM, IEEE_FLOAT, EXTENSIBLE = 1, 3, 0xFFFE


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    """The registry's entry point: the job's WAV file."""
    return bake_file(Path(job.settings["source"]), warnings)


def _chunks(path: Path, data: bytes, warnings: BuildWarnings) -> dict[bytes, bytes]:
    if len(data) < 12 or data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        raise SourceError(path, None, "not a WAV file (no RIFF/WAVE header)")
    chunks: dict[bytes, bytes] = {}
    pos = 12
    while pos + 8 <= len(data):
        cid, size = data[pos : pos + 4], struct.unpack_from("<I", data, pos + 4)[0]
        body = data[pos + 8 : pos + 8 + size]
        if len(body) < size:
            if cid != b"data":
                raise SourceError(path, None, f"chunk {cid.decode('latin-1')!r} is cut short")
            warnings.warn(path, None, "the data chunk is cut short (a truncated file?); using what is there")
        chunks.setdefault(cid, body)
        pos += 8 + size + (size & 1)
    return chunks


def _format(path: Path, fmt: bytes) -> tuple[int, int, int, int]:
    """(format tag, channels, rate, bits) from the fmt chunk, resolving EXTENSIBLE."""
    if len(fmt) < 16:
        raise SourceError(path, None, "fmt chunk is too short")
    tag, channels, rate, _, block_align, bits = struct.unpack_from("<HHIIHH", fmt)
    if tag == EXTENSIBLE:
        if len(fmt) < 40:
            raise SourceError(path, None, "extensible fmt chunk is too short")
        tag = struct.unpack_from("<H", fmt, 24)[0]
    if tag not in (PCM, IEEE_FLOAT):
        raise SourceError(path, None, f"unsupported WAV encoding {tag} (use PCM or float)")
    allowed = (8, 16, 24, 32) if tag == PCM else (32, 64)
    if bits not in allowed:
        raise SourceError(path, None, f"unsupported sample size {bits} bits")
    if channels not in CHANNELS:
        raise SourceError(path, None, f"{channels} channels (the game plays mono or stereo)")
    if not MIN_RATE <= rate <= MAX_RATE:
        raise SourceError(path, None, f"sample rate {rate} Hz outside {MIN_RATE}..{MAX_RATE}")
    if block_align != channels * bits // 8:
        raise SourceError(path, None, f"block align {block_align} does not match {channels} x {bits} bits")
    return tag, channels, rate, bits


def _to_int16(raw: bytes, tag: int, channels: int, bits: int) -> np.ndarray:
    width = bits // 8
    usable = len(raw) - len(raw) % (width * channels)
    raw = raw[:usable]
    if tag == IEEE_FLOAT:
        x = np.frombuffer(raw, "<f4" if bits == 32 else "<f8").astype(np.float64)
        x = np.nan_to_num(x, nan=0.0, posinf=1.0, neginf=-1.0)
        samples = np.clip(np.round(x * 32767.0), -32768, 32767).astype(np.int16)
    elif bits == 8:
        samples = ((np.frombuffer(raw, np.uint8).astype(np.int16) - 128) << 8).astype(np.int16)
    elif bits == 16:
        samples = np.frombuffer(raw, "<i2").astype(np.int16)
    elif bits == 24:
        b = np.frombuffer(raw, np.uint8).reshape(-1, 3).astype(np.int32)
        value = b[:, 0] | (b[:, 1] << 8) | (b[:, 2] << 16)
        value = np.where(value >= 1 << 23, value - (1 << 24), value)
        samples = np.clip(np.round(value / 256.0), -32768, 32767).astype(np.int16)
    else:
        value = np.frombuffer(raw, "<i4").astype(np.float64)
        samples = np.clip(np.round(value / 65536.0), -32768, 32767).astype(np.int16)
    return samples.reshape(-1, channels)


def _loop(path: Path, smpl: bytes | None, frames: int, warnings: BuildWarnings) -> tuple[int, int] | None:
    """The first forward loop of the smpl chunk as (start, end exclusive), checked."""
    if smpl is None:
        return None
    if len(smpl) < 36:
        raise SourceError(path, None, "smpl chunk is too short")
    count = struct.unpack_from("<I", smpl, 28)[0]
    if count == 0:
        return None
    if len(smpl) < 36 + 24:
        raise SourceError(path, None, "smpl chunk names a loop it does not hold")
    _, kind, start, end, _, _ = struct.unpack_from("<6I", smpl, 36)
    if kind != 0:
        warnings.warn(path, None, f"loop type {kind} is played as a forward loop")
    if count > 1:
        warnings.warn(path, None, f"{count} loops; only the first is used")
    if not start <= end < frames:
        raise SourceError(path, None, f"loop {start}..{end} is outside the {frames} frames")
    return start, end + 1


def bake_file(path: Path, warnings: BuildWarnings | None = None) -> BakeResult:
    """(meta, {"pcm": int16 (frames, channels)}) of one WAV file; bad input raises SourceError."""
    warnings = warnings or BuildWarnings()
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SourceError(path, None, f"cannot read: {exc.strerror}") from None
    chunks = _chunks(path, data, warnings)
    if b"fmt " not in chunks:
        raise SourceError(path, None, "no fmt chunk")
    if b"data" not in chunks:
        raise SourceError(path, None, "no data chunk")
    tag, channels, rate, bits = _format(path, chunks[b"fmt "])
    raw = chunks[b"data"]
    if len(raw) % (channels * bits // 8):
        warnings.warn(path, None, "data ends in a partial frame (dropped)")
    pcm = _to_int16(raw, tag, channels, bits)
    frames = int(pcm.shape[0])
    if frames == 0:
        raise SourceError(path, None, "no audio frames")
    loop = _loop(path, chunks.get(b"smpl"), frames, warnings)
    peak = int(abs(pcm.astype("i4")).max())
    if peak >= 32767:
        warnings.warn(path, None, "the sound reaches full scale (clipping?)")
    elif peak < 328:
        warnings.warn(path, None, "the sound is nearly silent (peak under -40 dBFS)")
    return sound_pack(SoundData(pcm, rate, loop), source=path.name, source_bits=bits, peak=peak)
