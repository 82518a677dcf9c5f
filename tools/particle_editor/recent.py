"""The particle editor's recent files, kept in the user's config folder (most recent first)."""

from __future__ import annotations

import json
from pathlib import Path

from game.assets.fileio import atomic_write_bytes
from game.engine.userfiles import PARSE_ERRORS, read_user_text, user_dir

MAX_RECENT = 8


def recent_file() -> Path:
    return user_dir("config") / "particle_editor" / "recent.json"


def load_recent() -> list[Path]:
    """The remembered files that still exist (a missing or broken list is empty)."""
    try:
        data = json.loads(read_user_text(recent_file()))
    except (OSError, *PARSE_ERRORS):
        return []
    if not isinstance(data, dict) or not isinstance(data.get("files"), list):
        return []
    return [Path(p) for p in data["files"] if isinstance(p, str) and Path(p).is_file()][:MAX_RECENT]


def remember(path: str | Path) -> list[Path]:
    """Put ``path`` (resolved) first in the list, save it, and return it; a list that
    cannot be written is still returned (recent files are a convenience)."""
    path = Path(path).resolve()
    files = [path] + [p for p in load_recent() if p.resolve() != path]
    files = files[:MAX_RECENT]
    try:
        text = json.dumps({"files": [str(p) for p in files]}, indent=2) + "\n"
        atomic_write_bytes(recent_file(), text.encode("utf-8"))
    except OSError:
        pass
    return files
