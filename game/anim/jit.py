"""The numba kernels, loaded once per process, compiled code cached on disk.

:func:`kernels` gives :mod:`game.anim.kernels`, or None where numba is missing, broken,
disabled (``SWEETWATER_JIT=0``) or still loading; every caller then runs the numpy
code, which gives the same results (to 1e-6). The first load in a process imports
numba and reads each kernel from the cache (about 1 s here; a first run ever compiles,
about 10 s once). Library use (tools, tests, benchmarks) loads on the first call. The
game calls :func:`prefer_background` at start and :func:`start_loading` after its first
frame, so neither its cold start nor any frame waits for numba.

The cache goes to ``$NUMBA_CACHE_DIR`` when set, else ``<user cache>/sweetwater/numba``
(``$SWEETWATER_CACHE_DIR``, else ``$XDG_CACHE_HOME``, else ``~/.cache``): never beside
the installed sources, which may be read-only, and the same folder for the game and the
editors, so whichever starts first compiles for both.
"""

from __future__ import annotations

import atexit
import contextlib
import logging
import os
import threading
import time
from pathlib import Path
from types import ModuleType

from game.engine.userfiles import user_dir

log = logging.getLogger(__name__)

_lock = threading.Lock()
_done = threading.Event()
_kernels: ModuleType | None = None
_background = False
_thread: threading.Thread | None = None
stats: dict[str, float | str] = {}  # load timings and outcome, for the benchmarks


def cache_dir() -> Path:
    """Where compiled kernels are kept: ``$NUMBA_CACHE_DIR``, else the user cache folder."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    return user_dir("cache") / "numba"


def kernels(wait: bool | None = None) -> ModuleType | None:
    """The kernels module, or None (use numpy). ``wait`` (default: unless background mode
    is on) loads them now if needed; otherwise None is returned until they are ready."""
    if _done.is_set():
        return _kernels
    if wait is None:
        wait = not _background
    if not wait:
        return None
    _load()
    return _kernels


def prefer_background() -> None:
    """From now on never block on loading: :func:`kernels` answers None until ready."""
    global _background
    _background = True


def start_loading() -> None:
    """Load the kernels on a background thread (idempotent)."""
    global _thread
    with _lock:
        if _thread is not None or _done.is_set():
            return
        _thread = threading.Thread(target=_load, name="sweetwater-jit", daemon=True)
        atexit.register(_at_exit)
        _thread.start()


_phase = ["idle"]  # what the loader thread is doing: "child" (waiting for a compile) or "import"
_exiting = [False]


def _at_exit() -> None:
    """Let an in-process import finish before the interpreter stops: a daemon thread
    frozen inside an import keeps that module's lock and can hang the shutdown. A
    child still compiling is left to finish on its own (it fills the cache)."""
    _exiting[0] = True
    thread = _thread
    if thread is not None and thread.is_alive() and _phase[0] == "import":
        thread.join(30.0)


def wait_loaded(timeout: float | None = None) -> bool:
    """Block until a load (started by anyone) has finished; True if it has."""
    if not _done.is_set() and _thread is None:
        _load()
    return _done.wait(timeout)


def _load() -> None:
    global _kernels
    with _lock:
        if _done.is_set():
            return
        started = time.perf_counter()
        try:
            if os.environ.get("SWEETWATER_JIT", "1").strip() in ("0", "off", "false", "no"):
                raise ImportError("disabled by SWEETWATER_JIT")
            os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_dir()))
            # OpenMP first: numba probes TBB first by default and warns when the installed
            # TBB is too old, then takes OpenMP anyway
            os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp workqueue tbb")
            background = threading.current_thread() is _thread
            if background and not cache_is_warm():
                _phase[0] = "child"
                _compile_in_subprocess()  # a first run: compiling here would hold the GIL for seconds
                stats["compile_subprocess_s"] = time.perf_counter() - started
                if _exiting[0]:
                    raise ImportError("the game quit while the kernels compiled")
            _phase[0] = "import"
            import numba  # the import alone is most of the time

            stats["numba"] = numba.__version__

            imported = time.perf_counter()
            from game.anim import kernels as module

            _warm(module)
            with contextlib.suppress(OSError):  # a read-only cache: numba will have said so
                _marker().write_text(_stamp(), encoding="utf-8")
            stats.update(
                import_s=imported - started,
                load_s=time.perf_counter() - started,
                cache=os.environ["NUMBA_CACHE_DIR"],
                outcome="ready",
            )
            _kernels = module
        except Exception as exc:  # numba missing or unusable here: numpy does the work
            stats.update(load_s=time.perf_counter() - started, outcome=f"numpy fallback: {exc}")
            log.info("animation kernels unavailable, using numpy: %s", exc)
        finally:
            _done.set()


KERNELS = Path(__file__).with_name("kernels.py")


def _stamp() -> str:
    """What the cached code depends on: kernels.py (path, mtime, size), numba, Python."""
    import sys
    from importlib.metadata import version

    st = KERNELS.stat()
    return f"{KERNELS.resolve()} {st.st_mtime_ns} {st.st_size} numba {version('numba')} {sys.version}"


def _marker() -> Path:
    return cache_dir() / "sweetwater-kernels.stamp"


def cache_is_warm() -> bool:
    """Whether a process has loaded every kernel of this kernels.py into this cache
    folder (a stamp written after the load), so loading will not compile."""
    try:
        return _marker().read_text(encoding="utf-8") == _stamp()
    except (OSError, ImportError):  # importlib.metadata's PackageNotFoundError is an ImportError
        return False


def _compile_in_subprocess() -> None:
    """Fill the cache from a child process (another core, no GIL shared with the game).
    If the game quits first, the child still finishes, for the next start."""
    import subprocess
    import sys

    root = str(KERNELS.parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
    code = (
        "import os\n"
        "if hasattr(os, 'nice'): os.nice(5)\n"
        "from game.anim import jit\n"
        "raise SystemExit(0 if jit.kernels(wait=True) else 1)"
    )
    subprocess.run([sys.executable, "-c", code], env=env, check=False, capture_output=True)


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
