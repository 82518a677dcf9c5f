"""A growable structure of arrays: named columns sharing one length.

The particle pool keeps its live rows packed at the front; removing rows moves
the last live rows into the holes (cost proportional to the removed count, not
to the pool size). Everything is deterministic, so stepping is reproducible.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


class Columns:
    def __init__(self, spec: Mapping[str, tuple[tuple[int, ...], str]], capacity: int = 256) -> None:
        self.spec = dict(spec)
        self.n = 0
        self.capacity = max(16, int(capacity))
        self.data = {name: np.zeros((self.capacity, *tail), dtype) for name, (tail, dtype) in self.spec.items()}

    def __getitem__(self, name: str) -> np.ndarray:
        """The live rows of a column (a view)."""
        return self.data[name][: self.n]

    def reserve(self, capacity: int) -> None:
        if capacity <= self.capacity:
            return
        new = max(capacity, self.capacity * 2)
        for name, old in self.data.items():
            grown = np.zeros((new, *old.shape[1:]), old.dtype)
            grown[: self.n] = old[: self.n]
            self.data[name] = grown
        self.capacity = new

    def append(self, values: Mapping[str, np.ndarray], count: int) -> slice:
        """Add ``count`` rows; columns missing from ``values`` are zero. Returns their slice."""
        start = self.n
        self.reserve(start + count)
        end = start + count
        for name, column in self.data.items():
            value = values.get(name)
            column[start:end] = 0 if value is None else value
        self.n = end
        return slice(start, end)

    def remove(self, rows: np.ndarray) -> None:
        """Drop the given live rows (unique, sorted ascending) by moving tail rows into them."""
        k = len(rows)
        if not k:
            return
        keep_n = self.n - k
        holes = rows[rows < keep_n]
        if len(holes):
            tail = np.ones(self.n - keep_n, bool)
            tail[rows[rows >= keep_n] - keep_n] = False
            movers = np.flatnonzero(tail) + keep_n
            for column in self.data.values():
                column[holes] = column[movers]
        self.n = keep_n

    def snapshot(self) -> dict[str, np.ndarray]:
        return {name: column[: self.n].copy() for name, column in self.data.items()}

    def restore(self, snap: Mapping[str, np.ndarray]) -> None:
        n = len(next(iter(snap.values()))) if snap else 0
        self.n = 0
        self.reserve(n)
        for name, column in self.data.items():
            column[:n] = snap[name]
        self.n = n
