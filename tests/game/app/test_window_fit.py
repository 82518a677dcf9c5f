"""``fit_to_screen``: a window never opens larger than the screen (issue 17 item 15)."""

from __future__ import annotations

from game.app.window import fit_to_screen


def test_a_window_that_fits_is_left_alone() -> None:
    assert fit_to_screen((1280, 720), (1920, 1080)) == (1280, 720)


def test_a_larger_window_shrinks_keeping_its_shape() -> None:
    assert fit_to_screen((1920, 1080), (1600, 1000)) == (1600, 900)
    assert fit_to_screen((2560, 1440), (1366, 768), margin=(0, 64)) == (1251, 704)
    w, h = fit_to_screen((1000, 3000), (1920, 1080))
    assert h <= 1080 - 64 and abs(w / h - 1 / 3) < 0.01
