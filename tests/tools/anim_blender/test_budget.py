"""The preview's frame budget without a window: it keeps the average frame at 1/30 s
where it can, gives way on a loaded machine, and draws fewer pixels when a draw is slow."""

from __future__ import annotations

from tools.anim_blender.budget import MAX_WAIT_MS, PreviewBudget


def run(budget: PreviewBudget, ui_ms: float, draw_ms_at_full: float, frames: int = 600) -> tuple[float, float]:
    """Simulate frames: (average frame ms, draws a second) once settled."""
    now, drew, times, draws = 0.0, False, [], 0
    for i in range(frames):
        drew = budget.due(now)
        ms = ui_ms + (draw_ms_at_full * budget.scale**2 if drew else 0.0)
        now += ms / 1000.0
        budget.record(ms, drew, now)
        if i >= frames // 2:
            times.append(ms)
            draws += drew
    return sum(times) / len(times), draws / (sum(times) / 1000.0)


def test_a_cheap_preview_draws_every_frame() -> None:
    budget = PreviewBudget()
    frame, rate = run(budget, 10.0, 15.0)
    assert abs(frame - 25.0) < 0.5 and rate > 39 and budget.scale == 1.0


def test_a_dearer_preview_skips_frames_to_keep_30_a_second() -> None:
    budget = PreviewBudget()
    frame, rate = run(budget, 12.0, 27.0)  # 39 ms with a draw, 12 without: every other frame
    assert frame <= 1000 / 30 + 1.0 and rate > 15 and budget.scale == 1.0


def test_a_slow_preview_draws_fewer_pixels() -> None:
    budget = PreviewBudget()
    frame, rate = run(budget, 12.0, 150.0)
    assert budget.scale < 1.0 and frame <= 1000 / 30 + 2.0 and rate >= 4


def test_a_loaded_window_keeps_the_preview_to_its_share() -> None:
    budget = PreviewBudget()
    run(budget, 45.0, 40.0)  # the window alone is slower than 30 a second
    assert budget.wait_ms() <= MAX_WAIT_MS
    share = budget.preview_ms / (budget.preview_ms + budget.ui_ms + budget.wait_ms())
    assert share <= budget.share + 0.05


def test_unlimited_draws_every_frame_at_full_size() -> None:
    budget = PreviewBudget.unlimited()
    frame, rate = run(budget, 12.0, 150.0, frames=60)
    assert budget.scale == 1.0 and abs(frame - 162.0) < 1.0
