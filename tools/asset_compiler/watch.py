"""``build --watch``: rebuild when anything under the source folder changes (watchdog).

Changes arriving close together (an editor saving several files, a generator rewriting
a folder) are gathered for a short quiet period and built once.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

QUIET_SECONDS = 0.3
CHANGES = {"created", "modified", "moved", "deleted", "closed"}  # watchdog event types that change a source


def report_failure(exc: Exception) -> None:
    """One line on stderr, as the command line shows any failure."""
    from game.engine.cli import error_line

    print(error_line("sweetwater-assets", exc), file=sys.stderr, flush=True)


def watch_sources(
    src: Path,
    rebuild: Callable[[], object],
    stop: threading.Event | None = None,
    quiet: float = QUIET_SECONDS,
    on_error: Callable[[Exception], None] = report_failure,
) -> None:
    """Call ``rebuild`` after each burst of changes under ``src`` until ``stop`` is set
    (or Ctrl+C). A rebuild that fails in any way is reported (``on_error``) and watching
    goes on: a bad source, a half-made folder or a bug never ends watch mode."""
    from watchdog.events import FileSystemEvent, FileSystemEventHandler
    from watchdog.observers import Observer

    changed = threading.Event()

    class Handler(FileSystemEventHandler):
        def on_any_event(self, event: FileSystemEvent) -> None:
            if event.event_type not in CHANGES:  # reads (opened, closed without writing) change nothing
                return
            path = str(getattr(event, "dest_path", "") or event.src_path)
            name = Path(path).name
            if event.is_directory and event.event_type == "modified":  # its files' own events follow
                return
            if name.startswith(".") or name.endswith((".tmp", "~")):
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
                try:
                    rebuild()
                except Exception as exc:  # noqa: BLE001 - reported, and the next change is built
                    on_error(exc)
    except KeyboardInterrupt:
        pass
    finally:
        observer.stop()
        observer.join()
