"""Curves (keys of time and value) and colour gradients, and their lookup tables.

Both are evaluated with linear interpolation between keys and held flat outside
them. The simulation never evaluates them directly: it reads tables of
``LUT_SIZE`` evenly spaced samples over [0, 1], made once per emitter (and baked
into packs), so a curve costs one gather per particle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

LUT_SIZE = 256


@dataclass
class Curve:
    """A piecewise-linear function given by (t, value) keys sorted by t."""

    keys: list[tuple[float, float]] = field(default_factory=lambda: [(0.0, 1.0)])

    @classmethod
    def constant(cls, value: float) -> Curve:
        return cls([(0.0, float(value))])

    def evaluate(self, t: np.ndarray | float) -> np.ndarray:
        ts = np.array([k[0] for k in self.keys], dtype=np.float64)
        vs = np.array([k[1] for k in self.keys], dtype=np.float64)
        return np.interp(np.asarray(t, dtype=np.float64), ts, vs)

    def lut(self, start: float = 0.0, end: float = 1.0, size: int = LUT_SIZE) -> np.ndarray:
        """Samples at ``size`` evenly spaced times from start to end, float32."""
        return self.evaluate(np.linspace(start, end, size)).astype(np.float32)

    def is_constant(self, value: float | None = None) -> bool:
        values = {k[1] for k in self.keys}
        return len(values) == 1 and (value is None or values == {value})

    def to_json(self) -> list[list[float]]:
        return [[float(t), float(v)] for t, v in self.keys]


@dataclass
class Gradient:
    """Colour stops (t, RGBA) sorted by t; linear RGBA interpolation between them."""

    stops: list[tuple[float, tuple[float, float, float, float]]] = field(
        default_factory=lambda: [(0.0, (1.0, 1.0, 1.0, 1.0))]
    )

    def evaluate(self, t: np.ndarray | float) -> np.ndarray:
        ts = np.array([s[0] for s in self.stops], dtype=np.float64)
        cs = np.array([s[1] for s in self.stops], dtype=np.float64)
        t = np.asarray(t, dtype=np.float64)
        return np.stack([np.interp(t, ts, cs[:, c]) for c in range(4)], axis=-1)

    def lut(self, size: int = LUT_SIZE) -> np.ndarray:
        """(size, 4) float32 samples over [0, 1]."""
        return self.evaluate(np.linspace(0.0, 1.0, size)).astype(np.float32)

    def to_json(self) -> list[dict]:
        return [{"t": float(t), "color": [float(c) for c in col]} for t, col in self.stops]
