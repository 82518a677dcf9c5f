"""Errors for bad source input: one line, ``path:line: message``, never a traceback."""

from __future__ import annotations

import os

from game.errors import SourceError, SweetwaterError

__all__ = ["BuildError", "BuildWarnings", "SourceError"]


class BuildWarnings:
    """Collects ``path:line: warning`` lines during one bake, so workers can return them."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def warn(self, path: str | os.PathLike[str], line: int | None, message: str) -> None:
        where = f"{path}:{line}" if line is not None else f"{path}"
        self.lines.append(f"{where}: warning: {message}")


class BuildError(SweetwaterError):
    """A build that cannot start or finish as a whole (its output folder is locked or
    unusable): one line, exit 1. A bad source is a :class:`SourceError` of its job instead."""
