"""Counter-based random numbers: a value is a pure function of (seed, particle, stream).

Each particle's random draws depend only on its emitter instance's seed and its
serial number within that instance, never on what else is in the shared pool, so
an emitter looks the same whatever else plays and seeking re-creates it bit for bit.
"""

from __future__ import annotations

import numpy as np

_M1 = np.uint32(0x7FEB352D)
_M2 = np.uint32(0x846CA68B)
_GOLD = np.uint32(0x9E3779B1)
_MIX = np.uint32(0x85EBCA77)


def hash_u32(x: np.ndarray) -> np.ndarray:
    """A well-mixed 32-bit integer hash (lowbias32), vectorized, wrapping arithmetic."""
    x = np.asarray(x, dtype=np.uint32).copy()
    x ^= x >> np.uint32(16)
    x *= _M1
    x ^= x >> np.uint32(15)
    x *= _M2
    x ^= x >> np.uint32(16)
    return x


def combine(seed: np.ndarray | int, counter: np.ndarray | int) -> np.ndarray:
    """A new 32-bit seed from a seed and a counter (for child instances, streams)."""
    s = np.asarray(seed, dtype=np.uint32)
    c = np.asarray(counter, dtype=np.uint32)
    return hash_u32(hash_u32(s ^ (c * _GOLD)) + c * _MIX)


def uniforms(seed: np.ndarray, serial: np.ndarray, streams: int) -> np.ndarray:
    """(len(serial), streams) float32 in [0, 1): stream k of particle i."""
    base = combine(seed, serial)[:, None]
    k = np.arange(streams, dtype=np.uint32)[None, :]
    h = hash_u32(base ^ hash_u32(k * _GOLD + np.uint32(0x632BE5AB)))
    return (h >> np.uint32(8)).astype(np.float32) * np.float32(1.0 / 16777216.0)
