"""Names and paths from untrusted files: pack names resolved inside the asset root only, and
paths in sources resolved inside the source root only.

A level's materials name their texture packs (``textures/levels/hangar/floor.swpak``).
Packs may come from an untrusted mod, so a reference is a *name*, never a path: relative,
POSIX separators, no ``.``/``..`` or empty components, no backslash or control
character, ending in ``.swpak``. :func:`resolve_pack` joins a checked name to the asset
root and refuses it if the result (symlinks followed) lies outside that root.

Sources name files too (a glTF's buffers and images, a particle effect's sprites):
:func:`resolve_source` keeps each inside its source root the same way, so a mod's source
can never embed ``/etc/passwd`` or ``../../secret`` into a pack.
"""

from __future__ import annotations

import os
from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from game.assets.limits import MAX_PACK_NAME as MAX_NAME_LENGTH  # the one table of limits (docs/limits.md)
from game.errors import PackError


def pack_name_problem(name: object) -> str | None:
    """Why ``name`` is not a pack name, or None when it is one."""
    if not isinstance(name, str) or not name:
        return "must be a non-empty string"
    if len(name) > MAX_NAME_LENGTH:
        return f"is {len(name)} characters long, at most {MAX_NAME_LENGTH}"
    if any(ord(c) < 32 or c in "\\\x7f" for c in name):
        return "holds a backslash or a control character"
    if name.startswith("/"):
        return "is an absolute path; a pack is named relative to the asset root"
    if any(part in ("", ".", "..") for part in name.split("/")):
        return "has an empty, '.' or '..' component"
    if not name.endswith(PACK_SUFFIX):
        return f"does not end in {PACK_SUFFIX}"
    return None


def check_pack_name(name: object, pack: object, where: str) -> str:
    """``name`` when it is a pack name; else PackError naming the pack and the field."""
    problem = pack_name_problem(name)
    if problem is not None:
        raise PackError(f"{pack}: {where}: {name!r} {problem}")
    return str(name)


def resolve_pack(root: str | os.PathLike[str], name: str) -> Path:
    """The file a pack name refers to under ``root``; PackError if it is not a name or
    if it resolves (through symlinks) outside the root."""
    problem = pack_name_problem(name)
    if problem is not None:
        raise PackError(f"{root}: pack name {name!r} {problem}")
    try:
        base = Path(root).resolve()
        target = (base / name).resolve()
    except (OSError, RuntimeError) as exc:  # a symlink loop, a name too long
        raise PackError(f"{root}: pack {name!r} cannot be resolved: {exc}") from None
    if not target.is_relative_to(base):
        raise PackError(f"{root}: pack {name!r} resolves outside the asset root (to {target})")
    return target


class PathRefused(ValueError):
    """A path in a source that leaves its root; ``str()`` says which and why."""


def resolve_source(root: str | os.PathLike[str], base: str | os.PathLike[str], reference: object) -> Path:
    """The file that ``reference``, a relative path written in a source file in folder
    ``base``, names: PathRefused unless it is relative (no leading ``/``, no backslash or
    NUL) and resolves, symlinks followed, inside ``root``."""
    if not isinstance(reference, str) or not reference:
        raise PathRefused(f"{reference!r} is not a file name")
    if "\0" in reference or "\\" in reference or reference.startswith("/"):
        raise PathRefused(f"{reference!r} must be a relative path with '/' separators")
    try:
        top = Path(root).resolve()
        target = (Path(base) / reference).resolve()
    except (OSError, RuntimeError) as exc:  # a symlink loop, a name too long
        raise PathRefused(f"{reference!r} cannot be resolved: {exc}") from None
    if not target.is_relative_to(top):
        raise PathRefused(f"{reference!r} resolves outside {top}")
    return target
