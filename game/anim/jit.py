"""The animation kernels (:mod:`game.anim.kernels`), loaded once per process by the
shared loader (:mod:`game.engine.jit`: background loading, numpy fallback, disk cache).

:func:`kernels` gives the module, or None where numba is missing, broken, disabled
(``SWEETWATER_JIT=0``) or still loading; every caller then runs the numpy code, which
gives the same results (to 1e-6). The game calls :func:`prefer_background` at start and
:func:`start_loading` after its first frame, so no frame waits for numba.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from game.engine import jit as _jit
from game.engine.jit import cache_dir, prefer_background

__all__ = ["cache_dir", "cache_is_warm", "kernels", "prefer_background", "start_loading", "stats", "wait_loaded"]

KERNELS = Path(__file__).with_name("kernels.py")


def _warm(k: ModuleType) -> None:
    """Call every kernel once with the argument types the game passes, so each one is
    read from the cache (or compiled) now rather than on a frame."""
    import numpy as np

    f32, f64, i64 = np.float32, np.float64, np.int64
    tracks = np.zeros((2, 7), f32)
    tracks[:, 6] = 1.0
    layers = np.array([[[0.0, 0.5, 1.0, -1.0]]])
    args = (
        tracks,
        np.zeros((2, 4), f64),
        np.zeros(1, i64),
        np.full(1, 2, i64),
        np.ones(1, f64),
        np.ones(1, bool),
        np.ones((1, 1), bool),
        np.full(1, -1, i64),
        layers,
        np.zeros((1, 1, 4, 4), f32),
    )
    k.evaluate(*args)
    k.evaluate_parallel(*args)
    k.palettes(args[-1], np.zeros((1, 4, 4), f32), np.zeros((1, 1, 4, 4), f32))
    start = np.array([0, 1], i64)
    joint = np.zeros(1, np.int32)
    k.skin_positions(start, joint, np.zeros((1, 4), f64), np.zeros((1, 1, 3, 4), f64), np.zeros((1, 1, 3), f64))
    table = np.zeros((1, 12), f32)
    k.palette_table(np.zeros((1, 4, 4), f32), np.zeros((1, 4, 4), f32), table)
    # the skinning kernel for both layouts (game.anim.skinning.skin_layout): CSR with
    # padded offsets, and dense (V', K) rows
    csr = (np.array([0, 1, 1, 1, 1], i64), np.zeros(1, np.uint16), np.zeros(1, f32))
    dense = (np.zeros(0, i64), np.zeros((4, 1), np.uint16), np.zeros((4, 1), f32))
    bind = (np.zeros((1, 3), f32), np.zeros((1, 3), f32), np.zeros((1, 4), f32))
    out = (np.zeros((1, 3), f32), np.zeros((1, 3), f32), np.zeros((1, 4), f32))
    for layout in (csr, dense):
        k.skin(*layout, table, *bind, *out)
        k.skin_parallel(*layout, table, *bind, *out, 4)


_loader = _jit.KernelLoader("game.anim.kernels", KERNELS, _warm, "sweetwater-kernels.stamp")
stats = _loader.stats  # load timings and outcome, for the benchmarks
start_loading = _loader.start_loading
wait_loaded = _loader.wait_loaded
cache_is_warm = _loader.cache_is_warm


def kernels(wait: bool | None = None) -> ModuleType | None:
    """The kernels module, or None (use numpy); see :meth:`game.engine.jit.KernelLoader.kernels`."""
    return _loader.kernels(wait)
