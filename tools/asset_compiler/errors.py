"""Errors for bad source input: one line, ``path:line: message``, never a traceback."""
from __future__ import annotations

import os


class SourceError(Exception):
    """A source file is wrong. ``str()`` is the one line the user sees."""

    def __init__(self, path: str | os.PathLike[str], line: int | None, message: str) -> None:
        self.path = str(path)
        self.line = line
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        if self.line is None:
            return f"{self.path}: {self.message}"
        return f"{self.path}:{self.line}: {self.message}"


class BuildWarnings:
    """Collects ``path:line: warning`` lines during one bake, so workers can return them."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def warn(self, path: str | os.PathLike[str], line: int | None, message: str) -> None:
        where = f"{path}:{line}" if line is not None else f"{path}"
        self.lines.append(f"{where}: warning: {message}")
