"""Source files shared between kinds: the suffixes the importers recognize, and where an image bakes to.

Import-light, for discovery. Levels name the texture packs their materials use by
:func:`output_for_image`, the same rule texture discovery makes those packs by.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from game.assets.fileio import PACK_SUFFIX, read_at_most
from game.errors import LimitError, SourceError

IMAGE_SUFFIXES = (".png", ".tga", ".jpg", ".jpeg")  # what Pillow reads for textures and model skins
GLTF_SUFFIXES = (".gltf", ".glb")  # glTF scene files
LEVEL_SUFFIXES = (*GLTF_SUFFIXES, ".blend")  # a level's one scene file (.blend: exported through Blender)


class SourceFolder:
    """Whether a source file is one the build may read: a regular file inside the source
    folder once symlinks are followed (a mod's tree may link to any file on the machine,
    or hold a FIFO that would block the hashing).

    Cheap enough for every input of every no-op build: the path is normalized as text and
    each folder on it is lstat-ed once per build (a model's files share theirs); only a
    path through a link, or one with a ``..``, is resolved with ``realpath``.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.cwd = os.getcwd()
        self.base = os.path.normpath(os.path.join(self.cwd, root))
        self.prefix = self.base.rstrip(os.sep) + os.sep
        self.real = os.path.realpath(self.base)
        self._linked: dict[str, bool] = {}  # folder -> it or a folder above it (inside base) is a link

    def _through_link(self, folder: str) -> bool:
        known = self._linked.get(folder)
        if known is None:
            if len(folder) <= len(self.base):
                known = False
            else:
                known = os.path.islink(folder) or self._through_link(os.path.dirname(folder))
            self._linked[folder] = known
        return known

    def problem(self, path: str | os.PathLike[str]) -> str | None:
        """Why the build must not read ``path`` (one phrase), or None."""
        raw = os.fspath(path)
        climbs = ".." in raw and ".." in raw.split(os.sep)
        if climbs:
            full = os.path.normpath(os.path.join(self.cwd, raw))
        else:  # string work only: a "." or "//" in it can't lead out, and links are lstat-ed below
            full = raw if raw.startswith(os.sep) else os.path.join(self.cwd, raw)
        inside = full.startswith(self.prefix)
        try:
            if inside and not climbs:  # the common case: text, and one lstat
                info = os.lstat(full)
                linked = stat.S_ISLNK(info.st_mode) or self._through_link(os.path.dirname(full))
            else:
                linked = True  # ".." after a link climbs from where the link points, not from the text
            if linked:
                if not Path(os.path.realpath(raw)).is_relative_to(self.real):
                    return f"resolves outside the source folder {self.real} (a link?); refusing to read it"
                info = os.stat(raw)
        except OSError as exc:
            return exc.strerror or str(exc)
        if not stat.S_ISREG(info.st_mode):  # a FIFO or a device would block the hashing
            return "is not a regular file; refusing to read it"
        return None


def output_for_image(src_root: Path, image: Path, level_folder: Path | None = None) -> str | None:
    """The pack a source image bakes to, or None if it is outside the texture roots.

    Images under textures/ keep their relative name; images in a level's folder go to
    textures/levels/<level folder>/<name> (the level's folder, wherever it is).
    """
    image = image.resolve()
    try:
        rel = image.relative_to((src_root / "textures").resolve())
        return f"textures/{rel.with_suffix('').as_posix()}{PACK_SUFFIX}"
    except ValueError:
        pass
    folders = [level_folder.resolve()] if level_folder is not None else []
    levels = (src_root / "levels").resolve()
    if image.is_relative_to(levels) and len(image.relative_to(levels).parts) >= 2:
        folders.append(levels / image.relative_to(levels).parts[0])
    for folder in folders:
        if image.is_relative_to(folder):
            rel = image.relative_to(folder)
            return f"textures/levels/{folder.name}/{rel.with_suffix('').as_posix()}{PACK_SUFFIX}"
    return None


def read_source_bytes(path: str | os.PathLike[str], limit: int, what: str) -> bytes:
    """A source file's bytes; refused before reading when it is not a regular file (a FIFO
    or a device would block or never end) or is over ``limit`` bytes (LimitError)."""
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            raise SourceError(path, None, f"{what} must be a regular file")
        if info.st_size > limit:
            raise LimitError(
                path, None, f"{what} of {info.st_size} bytes is over the limit of {limit} (docs/limits.md)"
            )
        with open(path, "rb") as handle:
            data = read_at_most(handle, info.st_size, limit)
    except OSError as exc:
        raise SourceError(path, None, exc.strerror or str(exc)) from None
    if len(data) > limit:  # it grew since
        raise LimitError(path, None, f"{what} is over the limit of {limit} bytes (docs/limits.md)")
    return data
