"""``build --watch``: rebuild when anything under the source folder changes (watchdog).

Changes arriving close together (an editor saving several files, a generator rewriting
a folder) are gathered for a short quiet period and built once.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path

QUIET_SECONDS = 0.3


def watch_sources(
    src: Path, rebuild: Callable[[], object], stop: threading.Event | None = None, quiet: float = QUIET_SECONDS
) -> None:
    """Call ``rebuild`` after each burst of changes under ``src`` until ``stop`` is set
    (or Ctrl+C)."""
    from watchdog.events import FileSystemEventHandler
    from watchdog.observers import Observer

    changed = threading.Event()

    class Handler(FileSystemEventHandler):
        def on_any_event(self, event) -> None:
            path = str(getattr(event, "dest_path", "") or event.src_path)
            name = Path(path).name
            if event.is_directory or name.startswith(".") or name.endswith((".tmp", "~")):
                return
            changed.set()

    stop = stop or threading.Event()
    observer = Observer()
    observer.schedule(Handler(), str(src), recursive=True)
    observer.start()
    try:
        while not stop.is_set():
            if changed.wait(0.1):
                while changed.is_set():  # wait for the burst to end
                    changed.clear()
                    time.sleep(quiet)
                rebuild()
    except KeyboardInterrupt:
        pass
    finally:
        observer.stop()
        observer.join()
