"""The preview's frame budget: the window keeps at least 30 frames a second.

The preview draws in the window's own GL context, so a frame that draws it waits for
llvmpipe to rasterize it (tools/preview_texture.py): at 512x512 on a loaded machine
that was 50-150 ms, and the panels ran at 6-10 frames a second. So the preview draws
only as often, and at as many pixels, as the budget allows:

- while a frame with a draw still fits ``frame_ms`` it draws every frame; otherwise
  it skips as many frames as bring the average frame time back to ``frame_ms`` (a draw
  frame of 39 ms and others of 12: every other frame); when the window alone is slower
  than ``frame_ms`` (a loaded machine), the preview keeps at most ``share`` of the
  wall-clock time; it draws at least 4 times a second;
- when a frame with a draw takes longer than ``slow_ms`` it draws at the next lower
  scale (fewer pixels: 1, 0.75, 0.5, 0.375, 0.25 a side), and back up when the
  predicted cost at the higher scale fits ``frame_ms``.

The costs are moving averages of what the frames really took (the time between frame
starts), so the budget follows the machine's load. An upload (a model just opened)
is not a frame cost and is not counted.
"""

from __future__ import annotations

from dataclasses import dataclass, field

SCALES = (1.0, 0.75, 0.5, 0.375, 0.25)
SMOOTHING = 0.25  # weight of the newest frame in the moving averages
SETTLE_DRAWS = 3  # draws at a scale before it may change again
MAX_WAIT_MS = 250.0  # the preview draws at least 4 times a second


@dataclass
class PreviewBudget:
    frame_ms: float = 1000.0 / 30.0  # the window's frame-time goal
    share: float = 0.35  # most of the wall-clock time the preview may take
    slow_ms: float = 1.5 * 1000.0 / 30.0  # a frame with a draw longer than this: fewer pixels
    ui_ms: float = 12.0  # moving average: frames without a draw
    preview_ms: float = 0.0  # moving average: the extra time of frames with a draw
    scale_index: int = 0
    next_draw: float = 0.0  # perf_counter seconds
    draws_at_scale: int = 0
    history: list[tuple[float, bool]] = field(default_factory=list)  # (frame ms, drew), the last 240

    @classmethod
    def unlimited(cls) -> PreviewBudget:
        """Draw every frame at full size (screenshots, which want every frame drawn)."""
        return cls(frame_ms=float("inf"), share=1.0, slow_ms=float("inf"))

    @property
    def scale(self) -> float:
        return SCALES[self.scale_index]

    def due(self, now: float) -> bool:
        """May the preview draw in the frame starting at ``now``?"""
        return now >= self.next_draw

    def record(self, frame_ms: float, drew: bool, now: float, counted: bool = True) -> None:
        """The frame that just ended took ``frame_ms`` (start to start) and drew the
        preview or not; ``counted`` False for an upload (not a steady cost)."""
        self.history.append((frame_ms, drew))
        del self.history[:-240]
        if not drew:
            self.ui_ms += SMOOTHING * (frame_ms - self.ui_ms)
            return
        if not counted:
            return
        extra = max(frame_ms - self.ui_ms, 0.5)
        self.preview_ms = extra if self.draws_at_scale == 0 else self.preview_ms + SMOOTHING * (extra - self.preview_ms)
        self.draws_at_scale += 1
        self.next_draw = now + self.wait_ms() / 1000.0
        if self.draws_at_scale < SETTLE_DRAWS:
            return
        if self.ui_ms + self.preview_ms > self.slow_ms and self.scale_index < len(SCALES) - 1:
            self._rescale(self.scale_index + 1)
        elif self.scale_index > 0:
            up = SCALES[self.scale_index - 1]
            predicted = self.preview_ms * (up / self.scale) ** 2
            if self.ui_ms + predicted < self.frame_ms:
                self._rescale(self.scale_index - 1)

    def wait_ms(self) -> float:
        """How long after a draw the next may come: none while a frame with a draw meets
        ``frame_ms``; else long enough that the frames in between bring the average frame
        back to ``frame_ms``; when the window alone is slower than that, the preview keeps
        at most ``share`` of the time."""
        ui, cost, goal = self.ui_ms, self.preview_ms, self.frame_ms
        if ui + cost <= goal:
            return 0.0
        if ui < goal:
            return min(ui * (ui + cost - goal) / (goal - ui), MAX_WAIT_MS)
        return min(cost * (1.0 / self.share - 1.0), MAX_WAIT_MS)

    def _rescale(self, index: int) -> None:
        ratio = (SCALES[index] / self.scale) ** 2
        self.scale_index = index
        self.preview_ms *= ratio  # the estimate at the new scale, until measured
        self.draws_at_scale = 0

    def frame_rate(self) -> float:
        """Frames a second over the recorded frames (0 when none)."""
        total = sum(ms for ms, _ in self.history)
        return 1000.0 * len(self.history) / total if total > 0 else 0.0
