"""The sRGB transfer curves (IEC 61966-2-1), one home for the compiler, the renderer and the editors.

Low in ``game`` (numpy only) so that the texture baker's mip filtering, the renderer's
tests and the editors' colour swatches all use the same curve.
"""

from __future__ import annotations

import numpy as np


def srgb_to_linear(values: np.ndarray | float) -> np.ndarray:
    """sRGB-encoded floats in [0, 1] to linear light (the exact piecewise curve)."""
    v = np.asarray(values, dtype=np.float32)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(values: np.ndarray | float) -> np.ndarray:
    """Linear light in [0, 1] (clamped) to sRGB-encoded floats."""
    v = np.clip(np.asarray(values, dtype=np.float32), 0.0, 1.0)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * np.power(v, 1.0 / 2.4) - 0.055).astype(np.float32)
