"""The one loader of numba kernel modules: once per process, compiled code cached on disk.

Each package with kernels (``game.anim.kernels``, ``game.particles.kernels``) owns a
:class:`KernelLoader` for its module. :meth:`KernelLoader.kernels` gives the module, or
None where numba is missing, broken, disabled (``SWEETWATER_JIT=0``) or still loading;
every caller then runs its numpy code, which gives the same results (to 1e-6 or the
tolerance its kernels state). The first load in a process imports numba and reads each
kernel from the cache (about 1 s; a first run ever compiles, about 10 s once). Library
use (tools, tests, benchmarks) loads on the first call. The game calls
:func:`prefer_background` at start and each loader's ``start_loading`` after its first
frame, so neither its cold start nor any frame waits for numba.

The cache goes to ``$NUMBA_CACHE_DIR`` when set, else ``<user cache>/sweetwater/numba``
(``$SWEETWATER_CACHE_DIR``, else ``$XDG_CACHE_HOME``, else ``~/.cache``): never beside
the installed sources, which may be read-only, and the same folder for the game and the
editors, so whichever starts first compiles for both.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import logging
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

from game.engine.userfiles import user_dir

log = logging.getLogger(__name__)

_background = [False]  # shared by every loader: the game never blocks on any of them


def cache_dir() -> Path:
    """Where compiled kernels are kept: ``$NUMBA_CACHE_DIR``, else the user cache folder."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    return user_dir("cache") / "numba"


def prefer_background() -> None:
    """From now on never block on loading: every loader answers None until ready."""
    _background[0] = True


class KernelLoader:
    """Loads one kernel module (``module``, the file ``source``) and warms its kernels
    with ``warm`` (called with the module: each kernel once, with the game's argument
    types, so none is read from the cache or compiled on a frame)."""

    def __init__(self, module: str, source: Path, warm: Callable[[ModuleType], None], stamp_name: str) -> None:
        self.module, self.source, self.warm, self.stamp_name = module, source, warm, stamp_name
        self.stats: dict[str, float | str] = {}  # load timings and outcome, for the benchmarks
        self._lock = threading.Lock()
        self._done = threading.Event()
        self._kernels: ModuleType | None = None
        self._thread: threading.Thread | None = None
        self._phase = "idle"  # what the loader thread is doing: "child" (a compile) or "import"
        self._exiting = False

    def kernels(self, wait: bool | None = None) -> ModuleType | None:
        """The kernels module, or None (use numpy). ``wait`` (default: unless background
        mode is on) loads them now if needed; otherwise None until they are ready."""
        if self._done.is_set():
            return self._kernels
        if wait is None:
            wait = not _background[0]
        if not wait:
            return None
        self._load()
        return self._kernels

    def start_loading(self) -> None:
        """Load the kernels on a background thread (idempotent)."""
        with self._lock:
            if self._thread is not None or self._done.is_set():
                return
            self._thread = threading.Thread(target=self._load, name=f"sweetwater-jit-{self.module}", daemon=True)
            atexit.register(self._at_exit)
            self._thread.start()

    def wait_loaded(self, timeout: float | None = None) -> bool:
        """Block until a load (started by anyone) has finished; True if it has."""
        if not self._done.is_set() and self._thread is None:
            self._load()
        return self._done.wait(timeout)

    def _at_exit(self) -> None:
        """Let an in-process import finish before the interpreter stops: a daemon thread
        frozen inside an import keeps that module's lock and can hang the shutdown. A
        child still compiling is left to finish on its own (it fills the cache)."""
        self._exiting = True
        thread = self._thread
        if thread is not None and thread.is_alive() and self._phase == "import":
            thread.join(30.0)

    def _load(self) -> None:
        with self._lock:
            if self._done.is_set():
                return
            started = time.perf_counter()
            try:
                if os.environ.get("SWEETWATER_JIT", "1").strip() in ("0", "off", "false", "no"):
                    raise ImportError("disabled by SWEETWATER_JIT")
                os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_dir()))
                # OpenMP first: numba probes TBB first by default and warns when the installed
                # TBB is too old, then takes OpenMP anyway
                os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp workqueue tbb")
                background = threading.current_thread() is self._thread
                if background and not self.cache_is_warm():
                    self._phase = "child"
                    self._compile_in_subprocess()  # a first run: compiling here would hold the GIL for seconds
                    self.stats["compile_subprocess_s"] = time.perf_counter() - started
                    if self._exiting:
                        raise ImportError("the game quit while the kernels compiled")
                self._phase = "import"
                import numba  # the import alone is most of the time

                self.stats["numba"] = numba.__version__
                imported = time.perf_counter()
                module = importlib.import_module(self.module)
                self.warm(module)
                with contextlib.suppress(OSError):  # a read-only cache: numba will have said so
                    self._marker().write_text(self._stamp(), encoding="utf-8")
                self.stats.update(
                    import_s=imported - started,
                    load_s=time.perf_counter() - started,
                    cache=os.environ["NUMBA_CACHE_DIR"],
                    outcome="ready",
                )
                self._kernels = module
            except Exception as exc:  # numba missing or unusable here: numpy does the work
                self.stats.update(load_s=time.perf_counter() - started, outcome=f"numpy fallback: {exc}")
                log.info("%s unavailable, using numpy: %s", self.module, exc)
            except BaseException:  # interrupted (Ctrl+C, a time limit's signal): not an answer
                self._phase = "idle"
                raise  # not done: the next call loads again
            self._done.set()

    def _stamp(self) -> str:
        """What the cached code depends on: the kernel file (path, mtime, size), numba, Python."""
        import sys
        from importlib.metadata import version

        st = self.source.stat()
        return f"{self.source.resolve()} {st.st_mtime_ns} {st.st_size} numba {version('numba')} {sys.version}"

    def _marker(self) -> Path:
        return cache_dir() / self.stamp_name

    def cache_is_warm(self) -> bool:
        """Whether a process has loaded every kernel of this kernel file into this cache
        folder (a stamp written after the load), so loading will not compile."""
        try:
            return self._marker().read_text(encoding="utf-8") == self._stamp()
        except (OSError, ImportError):  # importlib.metadata's PackageNotFoundError is an ImportError
            return False

    def _compile_in_subprocess(self) -> None:
        """Fill the cache from a child process (another core, no GIL shared with the game).
        If the game quits first, the child still finishes, for the next start."""
        import subprocess
        import sys

        root = str(Path(__file__).resolve().parents[2])
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
        package = self.module.rsplit(".", 1)[0]
        code = (
            "import os\n"
            "if hasattr(os, 'nice'): os.nice(5)\n"
            f"from {package} import jit\n"
            "raise SystemExit(0 if jit.kernels(wait=True) else 1)"
        )
        subprocess.run([sys.executable, "-c", code], env=env, check=False, capture_output=True)
