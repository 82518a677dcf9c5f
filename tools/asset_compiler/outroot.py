"""The output folder as the build's own ground: every write and removal stays inside it.

Bazel's rule: outputs are written or removed only under the output root, checked after
resolving symbolic links, so a name from a state file (``../x``, ``/etc/x``) or a link
inside OUT pointing elsewhere can never make a build touch a file outside OUT. The build
also removes the temporaries that a killed build left (only the atomic writer's, and only
for names it writes), holds a lock so that two builds never write one folder at once, and
makes its packs durable together before it records them.
"""

from __future__ import annotations

import contextlib
import errno
import os
import queue
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path

from game.assets.fileio import PACK_SUFFIX, fsync_path, temporary_target
from tools.asset_compiler.errors import BuildError

DISK_FULL = {errno.ENOSPC, errno.EDQUOT}  # a write that fails so fails every later one too


def name_problem(name: object) -> str:
    """Why ``name`` is not a pack name relative to OUT ("" when it is one).

    A name is a relative POSIX path of plain components ending in ``.swpak``: no
    absolute path, no ``..`` or ``.``, no empty component, no backslash or NUL.
    """
    if not isinstance(name, str) or not name:
        return "not a file name"
    if "\0" in name or "\\" in name:
        return "has a NUL or a backslash"
    if name.startswith("/") or (len(name) > 1 and name[1] == ":"):
        return "is an absolute path"
    if any(part in ("", ".", "..") for part in name.split("/")):
        return "has an empty, '.' or '..' component"
    if not name.endswith(PACK_SUFFIX):
        return f"is not a {PACK_SUFFIX} file"
    return ""


class OutputRoot:
    """OUT, resolved once; answers where a name may be written or removed."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.real = os.path.realpath(self.path)

    def contains(self, path: str | os.PathLike[str]) -> bool:
        """Whether ``path``, every symbolic link resolved, is OUT or inside it."""
        real = os.path.realpath(path)
        return real == self.real or real.startswith(self.real + os.sep)

    def writable(self, name: str) -> Path:
        """The file to write for pack ``name``; BuildError if it would land outside OUT.

        The folder is resolved, not the file: replacing a link inside OUT replaces the
        link itself (``os.replace``), never the file it points to.
        """
        problem = name_problem(name)
        if problem:
            raise BuildError(f"{self.path / str(name)}: refusing to write: the name {problem}")
        target = self.path / name
        if not self.contains(target.parent):
            raise BuildError(
                f"{target}: refusing to write outside the output folder "
                f"({target.parent} resolves to {os.path.realpath(target.parent)})"
            )
        return target

    def removable(self, name: str) -> tuple[Path | None, str]:
        """(the file to remove for stale pack ``name``, "") or (None, why it stays)."""
        problem = name_problem(name)
        if problem:
            return None, f"the name {problem}"
        target = self.path / name
        if not self.contains(target):
            return None, f"it resolves to {os.path.realpath(target)}, outside the output folder"
        try:
            if not target.is_file() or target.is_symlink():
                return None, "it is not a regular file"
        except OSError as exc:
            return None, exc.strerror or str(exc)
        return target, ""

    def remove_stale_temporaries(self, names: Iterable[str]) -> list[str]:
        """Remove what a killed build left: the atomic writer's temporaries of ``names``.

        Only regular files named like ``atomic_write_bytes``' temporaries of a file the
        build writes, in a folder inside OUT; anything else in OUT is left alone.
        """
        by_folder: dict[str, set[str]] = {}
        for name in names:
            folder, _, base = name.rpartition("/")
            by_folder.setdefault(folder, set()).add(base)
        removed = []
        for folder, bases in sorted(by_folder.items()):
            where = self.path / folder if folder else self.path
            if not self.contains(where):
                continue
            try:
                entries = list(os.scandir(where))
            except OSError:
                continue
            for entry in entries:
                if temporary_target(entry.name) in bases and entry.is_file(follow_symlinks=False):
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(entry.path)
                        removed.append(f"{folder}/{entry.name}" if folder else entry.name)
        return removed

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold OUT for one build: a second build of the same folder is refused at once."""
        try:
            import fcntl
        except ImportError:  # not a POSIX system: no lock
            yield
            return
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path, os.O_RDONLY)
        except OSError as exc:
            raise BuildError(f"{self.path}: cannot use the output folder: {exc.strerror or exc}") from None
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise BuildError(f"{self.path}: another build is writing this folder; try again when it ends") from None
            yield
        finally:
            os.close(fd)  # closing releases the lock


class Syncer:
    """Makes written packs durable in the background, while the next ones bake.

    One fsync per pack on the build's critical path made two workers wait on the disk
    instead of overlapping; here one thread flushes each pack as its result arrives, and
    :meth:`finish` waits for them all and flushes their folders (the renames) once,
    before the state file records any of them.
    """

    def __init__(self) -> None:
        self._queue: queue.SimpleQueue[str | None] = queue.SimpleQueue()
        self._failed: dict[str, OSError] = {}
        self._folders: set[str] = set()
        self._thread: threading.Thread | None = None

    def add(self, path: str | os.PathLike[str]) -> None:
        path = os.fspath(path)
        self._folders.add(os.path.dirname(path) or ".")
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="fsync", daemon=True)
            self._thread.start()
        self._queue.put(path)

    def _run(self) -> None:
        while (path := self._queue.get()) is not None:
            try:
                fsync_path(path)
            except OSError as exc:
                self._failed[path] = exc

    def finish(self) -> dict[str, OSError]:
        """Wait for every flush; the files that could not be made durable, with why."""
        if self._thread is not None:
            self._queue.put(None)
            self._thread.join()
            self._thread = None
        for folder in sorted(self._folders):
            with contextlib.suppress(OSError):  # some file systems cannot sync a folder; the files are
                fsync_path(folder)
        return dict(self._failed)
