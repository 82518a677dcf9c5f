"""Crash recovery for the particle editor: one autosave per document, never mixed up.

An autosave is keyed by the *resolved absolute path* of its source (a hash of it is in
the file name), so ``a/fire.particle.json`` and ``b/fire.particle.json`` never share
one; a document without a path yet is keyed by an id of the editor session that made
it. Each autosave records what recovery needs to decide safely:

- ``source``: the path it belongs to; an autosave is only ever offered for that file;
- ``source_hash``: the hash of the file the edits started from (as opened or last
  saved), so that a file changed since (another editor, a checkout) is flagged;
- ``edited_at``: when the last edit was made (the age shown in the dialog);
- ``session``, ``pid``, ``host``: who wrote it, so that an untitled document that a
  running editor is still working on is not taken over by a second one.

Files are written atomically (readers see the old autosave or the new, never half).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import socket
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from game.assets.fileio import atomic_write_bytes
from game.assets.jsontext import parse_json
from game.particles.effect import effect_from_dict
from game.particles.errors import EffectError

FORMAT = "sweetwater-particle-autosave"
VERSION = 1
SUFFIX = ".autosave.json"
MAX_CHANGES = 8  # lines of "what changed" in the dialog; the rest are counted

SESSION_ID = f"{time.strftime('%Y%m%d%H%M%S')}-{uuid.uuid4().hex[:8]}"  # this editor process


def autosave_dir() -> Path:
    """The cache folder (never beside the sources, so the asset compiler never sees them)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sweetwater" / "particle_editor"


def content_hash(data: bytes) -> str:
    return "sha256:" + hashlib.sha256(data).hexdigest()


def file_hash(path: Path) -> str | None:
    """The content hash of a file, or None when it cannot be read."""
    try:
        return content_hash(path.read_bytes())
    except OSError:
        return None


def glob_escape(text: str) -> str:
    """``text`` matched literally by ``Path.glob`` (file names may hold ``[``, ``*``, ``?``)."""
    return "".join(f"[{c}]" if c in "[]*?" else c for c in text)


def resolved(path: str | os.PathLike[str]) -> Path:
    """The one spelling of a path that keys its autosave (symlinks and ``..`` resolved)."""
    return Path(path).expanduser().resolve()


def ago(seconds: float) -> str:
    """A short age for the dialog: ``"just now"``, ``"40 s ago"``, ``"3 min ago"``..."""
    seconds = max(0.0, seconds)
    if seconds < 5:
        return "just now"
    if seconds < 60:
        return f"{int(seconds)} s ago"
    if seconds < 3600:
        return f"{int(seconds // 60)} min ago"
    if seconds < 86400 * 2:
        return f"{int(seconds // 3600)} h ago"
    return f"{int(seconds // 86400)} days ago"


# ----------------------------------------------------------------------------- what changed


def _short(value: Any, limit: int = 40) -> str:
    """A value as an artist reads it: shortest floats, a constant curve as its value."""
    if isinstance(value, list) and len(value) == 1 and isinstance(value[0], list) and len(value[0]) == 2:
        value = value[0][1]  # a constant curve [[0, v]] reads as v
    text = json.dumps(_rounded(value), separators=(", ", ": "))
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _rounded(value: Any) -> Any:
    if isinstance(value, float):
        return int(value) if value.is_integer() and abs(value) < 1e15 else float(f"{value:.6g}")
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    return value


def _name(item: Any) -> str | None:
    """The emitter name of an ``emitters`` entry or a ``children`` entry."""
    if isinstance(item, dict):
        if isinstance(item.get("name"), str):
            return item["name"]
        if isinstance(item.get("emitter"), dict):
            return _name(item["emitter"])
    return None


def _is_leaf(value: Any) -> bool:
    """Curves, colours and vectors compare whole; dicts and lists of dicts are walked."""
    if isinstance(value, dict):
        return False
    return not (isinstance(value, list) and any(isinstance(v, dict) for v in value))


def changes(old: Any, new: Any, path: str = "") -> list[str]:
    """The fields that differ from ``old`` to ``new``, one line each, as
    ``"emitters[0].emission.rate: 20 -> 50"`` (document order)."""
    if old == new:
        return []
    if _is_leaf(old) or _is_leaf(new) or type(old) is not type(new):
        return [f"{path}: {_short(old)} -> {_short(new)}"]
    out: list[str] = []
    prefix = f"{path}." if path else ""
    if isinstance(old, dict):
        for key in list(new) + [k for k in old if k not in new]:
            if key not in old:
                out.append(f"{prefix}{key}: added {_short(new[key])}")
            elif key not in new:
                out.append(f"{prefix}{key}: removed")
            else:
                out += changes(old[key], new[key], prefix + key)
        return out
    names_old, names_new = [_name(v) for v in old], [_name(v) for v in new]
    unique = (
        None not in names_old + names_new
        and len(set(names_old)) == len(names_old)
        and len(set(names_new)) == len(names_new)
    )
    reordered = (
        unique and names_old != names_new and sorted(map(str, names_old)) == sorted(map(str, names_new))
    )  # unique: no None
    if unique and (len(old) != len(new) or reordered):  # match emitters by name, not position
        if reordered:
            out.append(f"{path}: order {', '.join(map(str, names_old))} -> {', '.join(map(str, names_new))}")
        for i, item in enumerate(new):
            name = names_new[i]
            if name in names_old:
                out += changes(old[names_old.index(name)], item, f"{path}[{i}]")
            else:
                out.append(f'{path}[{i}]: added "{name}"')
        out += [f'{path}: removed "{name}"' for name in names_old if name not in names_new]
        return out
    for i in range(max(len(old), len(new))):
        if i >= len(old):
            out.append(f"{path}[{i}]: added" + (f' "{names_new[i]}"' if names_new[i] else ""))
        elif i >= len(new):
            out.append(f"{path}[{i}]: removed" + (f' "{names_old[i]}"' if names_old[i] else ""))
        else:
            out += changes(old[i], new[i], f"{path}[{i}]")
    return out


def summary(lines: list[str], limit: int = MAX_CHANGES) -> list[str]:
    """At most ``limit`` lines, the rest counted."""
    if len(lines) <= limit:
        return lines
    return lines[: limit - 1] + [f"... and {len(lines) - limit + 1} more changes"]


# ----------------------------------------------------------------------------- the store


@dataclass
class Recovery:
    """An autosave found for a document, with what the dialog shows about it."""

    file: Path  # the autosave itself
    document: dict  # the recovered effect (validated)
    source: Path | None  # the effect file it belongs to; None: never saved
    label: str  # the effect's name (what an untitled one is called)
    edited_at: float  # unix time of its last edit
    preset: str | None = None  # an untitled document's starting preset
    stale: bool = False  # the source changed since these edits were made
    source_mtime: float | None = None
    owner_running: bool = False  # the editor that wrote it still runs
    changed: list[str] = field(default_factory=list)

    def age(self, now: float | None = None) -> str:
        return ago((time.time() if now is None else now) - self.edited_at)

    def title(self) -> str:
        if self.source is None:
            return f'Unsaved effect "{self.label}" (never saved)'
        return str(self.source)

    def warnings(self, now: float | None = None) -> list[str]:
        now = time.time() if now is None else now
        out = []
        if self.stale:
            if self.source_mtime is not None and self.source_mtime > self.edited_at:
                out.append(
                    f"The file was saved {ago(now - self.source_mtime)}, after these edits: "
                    "restoring replaces that version."
                )
            else:
                out.append("The file has changed since these edits were made: restoring replaces that version.")
        if self.owner_running:
            out.append("The editor that wrote this autosave is still running: it may still be editing the file.")
        return out


def _alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process: it exists
    except OSError:
        return False
    return True


class AutosaveStore:
    """The autosave folder: write, find and remove the autosaves of documents."""

    def __init__(self, directory: Path | None = None, session: str | None = None) -> None:
        self._directory = directory
        self.session = session or SESSION_ID

    @property
    def directory(self) -> Path:
        return self._directory if self._directory is not None else autosave_dir()

    # ------------------------------------------------------------------ keys
    def _path_key(self, source: Path) -> str:
        """``<name>.<hash of the resolved path>``: the name for people, the hash for keying."""
        where = resolved(source)
        return f"{where.name}.{hashlib.sha256(os.fsencode(where)).hexdigest()[:16]}"

    def key_path(self, source: Path | None, untitled: str | None = None) -> Path:
        """``<name>.<path hash>.<session>.autosave.json`` (an editor per session: two
        editors on one file never overwrite each other's), or for a document that has
        no path yet ``untitled.<session>-<n>.autosave.json``."""
        if source is not None:
            return self.directory / f"{self._path_key(source)}.{self.session}{SUFFIX}"
        if not untitled:
            raise ValueError("an untitled document needs its session id")
        return self.directory / f"untitled.{untitled}{SUFFIX}"

    # ------------------------------------------------------------------ writing
    def write(
        self,
        document: dict,
        source: Path | None,
        *,
        untitled: str | None = None,
        source_hash: str | None = None,
        edited_at: float | None = None,
        preset: str | None = None,
    ) -> Path:
        target = self.key_path(source, untitled)
        record = {
            "format": FORMAT,
            "version": VERSION,
            "source": str(resolved(source)) if source is not None else None,
            "untitled": untitled if source is None else None,
            "label": str(document.get("name") or "effect"),
            "preset": preset if source is None else None,
            "source_hash": source_hash,
            "edited_at": time.time() if edited_at is None else edited_at,
            "written_at": time.time(),
            "session": self.session,
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "document": document,
        }
        atomic_write_bytes(target, (json.dumps(record, indent=1, sort_keys=True) + "\n").encode("utf-8"))
        return target

    def remove(self, file: Path) -> None:
        with contextlib.suppress(FileNotFoundError):
            file.unlink()

    # ------------------------------------------------------------------ reading
    def _read(self, file: Path) -> dict | None:
        """A well-formed autosave record with a valid effect, else None (never raises)."""
        try:
            record = parse_json(file.read_text(encoding="utf-8"))  # a cache file: untrusted input
        except (OSError, ValueError):  # JsonProblem and UnicodeDecodeError are ValueErrors
            return None
        if not isinstance(record, dict) or record.get("format") != FORMAT or record.get("version") != VERSION:
            return None  # includes the old, path-less autosaves: never offered
        if not isinstance(record.get("document"), dict) or not isinstance(record.get("edited_at"), (int, float)):
            return None
        try:
            effect_from_dict(record["document"], str(file))
        except (EffectError, ValueError, TypeError, KeyError):
            return None
        return record

    def _owner_running(self, record: dict) -> bool:
        """Whether another editor process that still runs wrote it (not this one)."""
        if record.get("session") == self.session:
            return False
        pid = record.get("pid")
        if not isinstance(pid, int) or pid == os.getpid() or record.get("host") != socket.gethostname():
            return False
        return _alive(pid)

    def for_file(self, source: Path, current: dict) -> list[Recovery]:
        """The autosaves of exactly this file that hold edits ``current`` (the document as
        just opened) lacks, newest first. An autosave of another path is never returned,
        whatever its name; one equal to the file is removed (nothing to recover)."""
        where = resolved(source)
        directory = self.directory
        if not directory.is_dir():
            return []
        found = []
        try:
            mtime: float | None = where.stat().st_mtime
        except OSError:
            mtime = None
        digest = None
        for file in sorted(directory.glob(f"{glob_escape(self._path_key(where))}.*{SUFFIX}")):
            record = self._read(file)
            if record is None or record.get("source") != str(where):
                continue
            document = record["document"]
            if document == current:
                self.remove(file)
                continue
            if digest is None:
                digest = file_hash(where)
            stored = record.get("source_hash")
            found.append(
                Recovery(
                    file=file,
                    document=document,
                    source=where,
                    label=record.get("label") or where.name,
                    edited_at=float(record["edited_at"]),
                    stale=stored is not None and stored != digest,
                    source_mtime=mtime,
                    owner_running=self._owner_running(record),
                    changed=changes(current, document),
                )
            )
        return sorted(found, key=lambda r: -r.edited_at)

    def untitled(self, base_of: Any = None) -> list[Recovery]:
        """Autosaves of never-saved documents left by editors that no longer run (the
        next start offers them), newest first. ``base_of(preset)`` gives the document a
        preset starts as, to say what changed from it."""
        found = []
        directory = self.directory
        if not directory.is_dir():
            return []
        for file in directory.glob(f"untitled.*{SUFFIX}"):
            record = self._read(file)
            if record is None or record.get("source") is not None:
                continue
            if record.get("session") == self.session or self._owner_running(record):
                continue  # ours, or a running editor's: not a leftover
            preset = record.get("preset")
            base = base_of(preset) if base_of is not None and isinstance(preset, str) else None
            document = record["document"]
            if document == base:
                self.remove(file)  # a new document never edited: nothing to recover
                continue
            found.append(
                Recovery(
                    file=file,
                    document=document,
                    source=None,
                    label=str(record.get("label") or "effect"),
                    edited_at=float(record["edited_at"]),
                    preset=preset if isinstance(preset, str) else None,
                    changed=changes(base, document) if isinstance(base, dict) else [],
                )
            )
        return sorted(found, key=lambda r: -r.edited_at)
