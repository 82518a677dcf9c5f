"""The one error type of the particle runtime: bad effect data, said in one line."""

from __future__ import annotations

from game.errors import SweetwaterError


class EffectError(SweetwaterError):
    """An effect file or pack is wrong. ``str()`` is ``path: field: message``."""

    def __init__(self, path: str, field: str, message: str) -> None:
        self.path = str(path)
        self.field = field
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        if self.field:
            return f"{self.path}: {self.field}: {self.message}"
        return f"{self.path}: {self.message}"
