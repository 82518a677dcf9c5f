"""The player's progress: level, checkpoint, inventory, lives, levels completed.

Saved as JSON in the user's data dir (``progress.json``), written atomically, so a crash
mid-save leaves the previous save. A save that cannot be trusted (unparsable, wrong
types, a newer format) is never half-used: the game starts fresh with a warning and
the bad file is kept as ``progress.json.bak-N``.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from game.assets.fileio import atomic_write_bytes
from game.assets.jsontext import parse_json
from game.engine.userfiles import PARSE_ERRORS, keep_backup, read_user_text, user_dir

log = logging.getLogger(__name__)

FILE_NAME = "progress.json"
FORMAT_VERSION = 1
FIRST_LEVEL = "cellblock"
START_LIVES = 3
MAX_LIVES = 99


@dataclass
class Progress:
    level: str = FIRST_LEVEL
    checkpoint: tuple[float, float] | None = None  # None: the level's start
    inventory: dict[str, Any] = field(default_factory=dict)  # Inventory.to_dict(); {} = starting kit
    lives: int = START_LIVES
    levels_completed: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "version": FORMAT_VERSION,
            "level": self.level,
            "checkpoint": list(self.checkpoint) if self.checkpoint is not None else None,
            "inventory": self.inventory,
            "lives": self.lives,
            "levels_completed": list(self.levels_completed),
        }

    def make_inventory(self) -> Any:
        """The saved inventory as a game.gameplay.inventory.Inventory (the starting kit when empty)."""
        from game.gameplay.inventory import Inventory

        return Inventory.from_dict(self.inventory) if self.inventory else Inventory.starting()


class ProgressError(ValueError):
    pass


def progress_path() -> Path:
    return user_dir("data") / FILE_NAME


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check_inventory(data: Any) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ProgressError(f"inventory: expected an object, got {data!r}")
    if not data:
        return {}
    from game.gameplay.inventory import WEAPONS, Inventory

    weapons, order = data.get("weapons"), data.get("order")
    if not isinstance(weapons, dict) or not isinstance(order, list) or not order:
        raise ProgressError("inventory: needs weapons and a non-empty order")
    for name in order:
        if name not in WEAPONS or name not in weapons:
            raise ProgressError(f"inventory: unknown or missing weapon {name!r}")
        ammo = weapons[name]
        if (
            not isinstance(ammo, list)
            or len(ammo) != 2
            or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in ammo)
        ):
            raise ProgressError(f"inventory: weapon {name!r} ammo must be [loaded, reserve] counts")
    keys = data.get("keys", [])
    if not isinstance(keys, list) or not all(isinstance(k, str) for k in keys):
        raise ProgressError("inventory: keys must be a list of names")
    packs = data.get("health_packs", 0)
    if not isinstance(packs, int) or isinstance(packs, bool) or packs < 0:
        raise ProgressError("inventory: health_packs must be a count")
    try:
        return Inventory.from_dict(data).to_dict()
    except (KeyError, TypeError, ValueError) as exc:
        raise ProgressError(f"inventory: {exc}") from None


def parse_progress(data: Any) -> Progress:
    """A Progress from saved JSON data; anything wrong raises ProgressError (one line)."""
    if not isinstance(data, dict):
        raise ProgressError("expected a JSON object")
    if data.get("version") != FORMAT_VERSION:
        raise ProgressError(f"format version {data.get('version')!r}, this game reads {FORMAT_VERSION}")
    unknown = set(data) - {"version", "level", "checkpoint", "inventory", "lives", "levels_completed"}
    if unknown:
        raise ProgressError(f"unknown fields {sorted(unknown)}")
    level = data.get("level")
    if not isinstance(level, str) or not level:
        raise ProgressError(f"level: expected a level name, got {level!r}")
    checkpoint = data.get("checkpoint")
    if checkpoint is not None:
        if not (isinstance(checkpoint, list) and len(checkpoint) == 2 and all(map(_number, checkpoint))):
            raise ProgressError(f"checkpoint: expected [x, y] or null, got {checkpoint!r}")
        checkpoint = (float(checkpoint[0]), float(checkpoint[1]))
    lives = data.get("lives")
    if not isinstance(lives, int) or isinstance(lives, bool) or not 0 <= lives <= MAX_LIVES:
        raise ProgressError(f"lives: expected a count 0..{MAX_LIVES}, got {lives!r}")
    done = data.get("levels_completed", [])
    if not isinstance(done, list) or not all(isinstance(n, str) and n for n in done):
        raise ProgressError("levels_completed: expected a list of level names")
    return Progress(level, checkpoint, _check_inventory(data.get("inventory", {})), lives, list(done))


@dataclass
class ProgressLoad:
    progress: Progress
    problem: str | None = None
    backup: Path | None = None
    found: bool = False  # a usable save existed


def read_progress(path: Path | None = None) -> ProgressLoad:
    """The saved progress, or a fresh start with the problem and the kept bad file."""
    path = Path(path) if path is not None else progress_path()
    if not path.exists():
        return ProgressLoad(Progress())
    try:
        progress = parse_progress(parse_json(read_user_text(path)))
        return ProgressLoad(progress, found=True)
    except ProgressError as exc:
        problem = str(exc)
    except OSError as exc:
        return ProgressLoad(Progress(), f"cannot be read ({exc.strerror})")
    except RecursionError:
        problem = "not valid JSON (nested too deeply)"
    except PARSE_ERRORS as exc:  # game.assets.jsontext's JsonProblem is a ValueError
        problem = f"not valid JSON ({str(exc).splitlines()[0][:200]})"
    try:
        backup = keep_backup(path, move=True)
    except OSError as exc:
        return ProgressLoad(Progress(), f"{problem}; could not keep a backup ({exc})")
    return ProgressLoad(Progress(), problem, backup)


def load_progress(path: Path | None = None) -> Progress:
    """The saved progress; a bad save is a logged warning and a fresh start."""
    path = Path(path) if path is not None else progress_path()
    result = read_progress(path)
    if result.problem:
        kept = f"; the bad save is kept as {result.backup}" if result.backup else ""
        log.warning("%s: %s; starting fresh%s", path, result.problem, kept)
    return result.progress


def save_progress(progress: Progress, path: Path | None = None) -> Path:
    """Write the save atomically; data that would not load back raises ProgressError."""
    data = progress.to_dict()
    parse_progress(json.loads(json.dumps(data)))
    path = Path(path) if path is not None else progress_path()
    atomic_write_bytes(path, (json.dumps(data, indent=2, sort_keys=True) + "\n").encode("utf-8"))
    return path


def clear_progress(path: Path | None = None) -> None:
    """Forget the save (a new game)."""
    path = Path(path) if path is not None else progress_path()
    path.unlink(missing_ok=True)
