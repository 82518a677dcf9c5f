"""The sRGB curves (game/color.py): exact at the known points, inverse of each other."""

import numpy as np
import pytest

from game.color import linear_to_srgb, srgb_to_linear


def test_srgb_curves_invert():
    x = np.linspace(0, 1, 101, dtype=np.float32)
    assert np.allclose(srgb_to_linear(linear_to_srgb(x)), x, atol=1e-5)
    assert abs(float(linear_to_srgb(0.5)) - 0.7354) < 1e-3


def test_srgb_curves_are_float32_and_clamp_linear_input():
    assert srgb_to_linear(np.float64(0.5)).dtype == np.float32
    assert float(linear_to_srgb(2.0)) == pytest.approx(1.0) and float(linear_to_srgb(-1.0)) == 0.0
    assert float(srgb_to_linear(0.04045)) == np.float32(0.04045 / 12.92)
