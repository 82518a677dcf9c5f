"""The project's one exception root and its kinds, mapped to exit codes at each program's entry.

Anything raised as a :class:`SweetwaterError` is an expected failure already phrased for
the user: one line, exit 1 (:class:`UsageError`: exit 2). Any other exception is a bug
and is reported as ``internal error`` (``--debug`` shows its traceback).
"""

from __future__ import annotations

import os


class SweetwaterError(Exception):
    """An expected failure; ``str()`` is the one line the user sees."""

    exit_code = 1


class UsageError(SweetwaterError):
    """The command line is wrong (exit 2, like click's own usage errors)."""

    exit_code = 2


class PackError(SweetwaterError):
    """A pack that cannot be trusted: the message names the file and what is wrong."""


class SourceError(SweetwaterError):
    """A source file is wrong: ``path:line: message`` (``path: message`` without a line)."""

    def __init__(self, path: str | os.PathLike[str], line: int | None, message: str) -> None:
        self.path = str(path)
        self.line = line
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        if self.line is None:
            return f"{self.path}: {self.message}"
        return f"{self.path}:{self.line}: {self.message}"


class LimitError(SourceError):
    """A source or pack is over one of the documented limits (``docs/limits.md``)."""
