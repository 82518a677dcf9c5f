"""game.engine.jit.KernelLoader: an interrupted load is no answer (the next call loads
again), and a failed one is the numpy fallback, said once."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.engine.jit import KernelLoader


class Interrupted(BaseException):
    """Stands for Ctrl+C or a time limit's signal arriving during the load."""


def _loader(warm) -> KernelLoader:
    # a tiny real module stands for a kernel file: the loader's own logic is under test
    import game.color as module

    return KernelLoader("game.color", Path(module.__file__), warm, "test-loader.stamp")


def test_an_interrupted_load_is_tried_again(monkeypatch, tmp_path) -> None:
    pytest.importorskip("numba")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("SWEETWATER_JIT", raising=False)
    calls = []

    def warm(module) -> None:
        calls.append(module)
        if len(calls) == 1:
            raise Interrupted

    loader = _loader(warm)
    with pytest.raises(Interrupted):
        loader.kernels(wait=True)
    assert "outcome" not in loader.stats
    module = loader.kernels(wait=True)  # not stuck on "no kernels": loads again
    assert module is not None and loader.stats["outcome"] == "ready" and len(calls) == 2


def test_a_failed_load_is_the_numpy_fallback(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("SWEETWATER_JIT", "0")
    loader = _loader(lambda module: None)
    assert loader.kernels(wait=True) is None
    assert str(loader.stats["outcome"]).startswith("numpy fallback")
    assert loader.kernels(wait=True) is None  # answered once: no second attempt
