"""Where the game keeps its user files, and how a bad one is kept aside.

Settings, saves and the log all live under XDG folders (``SWEETWATER_*_DIR`` override
them, for tests and portable installs); a file that fails to load is never deleted,
it is kept as ``<name>.bak-N`` so the player can recover or report it.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from game.assets.limits import MAX_USER_FILE_BYTES  # the one table of limits (docs/limits.md)

APP = "sweetwater"
# what a hostile or damaged file can make a parser raise (deep nesting, 5000-digit integers, inf)
PARSE_ERRORS = (ValueError, RecursionError, OverflowError, UnicodeDecodeError)

_DIRS = {  # kind -> (override env var, XDG env var, fallback under ~)
    "config": ("SWEETWATER_CONFIG_DIR", "XDG_CONFIG_HOME", ".config"),
    "state": ("SWEETWATER_STATE_DIR", "XDG_STATE_HOME", ".local/state"),
    "data": ("SWEETWATER_DATA_DIR", "XDG_DATA_HOME", ".local/share"),
    "cache": ("SWEETWATER_CACHE_DIR", "XDG_CACHE_HOME", ".cache"),
}


def user_dir(kind: str) -> Path:
    """The folder for ``"config"``, ``"state"`` (logs), ``"data"`` (saves) or ``"cache"``
    (compiled kernels: safe to delete); not created."""
    override, xdg, fallback = _DIRS[kind]
    if os.environ.get(override):
        return Path(os.environ[override])
    base = os.environ.get(xdg)
    root = Path(base) if base and os.path.isabs(base) else Path.home() / fallback
    return root / APP


ASSETS_ENV = "SWEETWATER_ASSETS"
DEFAULT_ASSETS = Path("build") / "assets"


def default_assets() -> Path:
    """Where baked packs are read (the game) and written (the editors' saves):
    ``$SWEETWATER_ASSETS``, else ``build/assets`` under the working folder, never the checkout."""
    return Path(os.environ.get(ASSETS_ENV) or DEFAULT_ASSETS)


def keep_backup(path: Path, move: bool = False) -> Path:
    """Copy (or move) a bad user file to the first free ``<name>.bak-N``; returns that path."""
    n = 1
    while (backup := path.with_name(f"{path.name}.bak-{n}")).exists():
        n += 1
    if move:
        os.replace(path, backup)
    else:
        shutil.copy2(path, backup)
    return backup


def read_user_text(path: Path) -> str:
    """A user file's text; ``ValueError`` when it is too large or not UTF-8 (OSError passes)."""
    with open(path, "rb") as f:
        data = f.read(MAX_USER_FILE_BYTES + 1)
    if len(data) > MAX_USER_FILE_BYTES:
        raise ValueError(f"larger than {MAX_USER_FILE_BYTES} bytes")
    return data.decode("utf-8")
