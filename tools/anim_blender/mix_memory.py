"""The mix each model was last previewed with, kept across opens and sessions.

Reopening a model (from another one, or in a later session) shows the animations
that were in its mix, with their speeds and paused states, instead of idle alone.
Stored per resolved model folder in ``<state dir>/anim_blender/mixes.json`` (the
user's state folder, never beside the sources); the file is read as untrusted JSON, and
a bad one is ignored with the defaults kept.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from game.assets.fileio import atomic_write_bytes
from game.engine.userfiles import PARSE_ERRORS, read_user_text, user_dir

log = logging.getLogger(__name__)
MAX_MODELS = 64  # the most recently used models are kept


@dataclass
class MixChoice:
    """One model's remembered mix: the animations in it, in the order they joined."""

    active: list[str] = field(default_factory=list)
    speeds: dict[str, float] = field(default_factory=dict)
    paused: list[str] = field(default_factory=list)


def memory_path() -> Path:
    return user_dir("state") / "anim_blender" / "mixes.json"


class MixMemory:
    def __init__(self, path: Path | None = None) -> None:
        self.path = path if path is not None else memory_path()
        self.models: dict[str, MixChoice] = {}
        self._read()

    def _read(self) -> None:
        from game.assets.jsontext import parse_json

        if not self.path.exists():
            return
        try:
            data = parse_json(read_user_text(self.path))
        except (OSError, *PARSE_ERRORS) as exc:
            log.warning("%s: ignored (%s)", self.path, exc)
            return
        if not isinstance(data, dict):
            return
        for key, value in data.items():
            if not isinstance(value, dict):
                continue
            active = [n for n in value.get("active", []) if isinstance(n, str)]
            speeds = {
                n: float(s)
                for n, s in (value.get("speeds") or {}).items()
                if isinstance(n, str) and isinstance(s, (int, float)) and not isinstance(s, bool) and 0 <= s <= 3
            }
            paused = [n for n in value.get("paused", []) if isinstance(n, str)]
            self.models[str(key)] = MixChoice(active, speeds, paused)

    @staticmethod
    def key(folder: Path) -> str:
        return str(Path(folder).resolve())

    def get(self, folder: Path, names: list[str]) -> MixChoice | None:
        """The remembered mix of a model, limited to the animations it still has."""
        choice = self.models.get(self.key(folder))
        if choice is None:
            return None
        known = set(names)
        active = [n for n in choice.active if n in known]
        if not active:
            return None
        return MixChoice(
            active, {n: s for n, s in choice.speeds.items() if n in known}, [n for n in choice.paused if n in known]
        )

    def remember(self, folder: Path, choice: MixChoice) -> None:
        """Keep ``choice`` for the model and write the file (a failure is one logged line)."""
        key = self.key(folder)
        self.models.pop(key, None)
        self.models[key] = choice  # most recent last
        while len(self.models) > MAX_MODELS:
            self.models.pop(next(iter(self.models)))
        data: dict[str, Any] = {
            k: {"active": c.active, "speeds": c.speeds, "paused": c.paused} for k, c in self.models.items()
        }
        try:
            atomic_write_bytes(self.path, (json.dumps(data, indent=1) + "\n").encode("utf-8"))
        except OSError as exc:
            log.warning("%s: mix not remembered (%s)", self.path, exc)
