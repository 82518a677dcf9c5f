"""``WIDTHxHEIGHT`` sizes, parsed in one place for the command lines and the settings file."""

from __future__ import annotations


def parse_size(
    text: str, smallest: tuple[int, int] = (1, 1), largest: tuple[int, int] = (8192, 8192)
) -> tuple[int, int]:
    """``"1280x720"`` -> ``(1280, 720)``; ``ValueError`` with a one-line reason otherwise."""
    parts = text.strip().lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise ValueError(f"{text!r} is not WIDTHxHEIGHT (e.g. 1280x720)")
    w, h = int(parts[0]), int(parts[1])
    if not (smallest[0] <= w <= largest[0] and smallest[1] <= h <= largest[1]):
        raise ValueError(f"{text!r} is outside {smallest[0]}x{smallest[1]}..{largest[0]}x{largest[1]}")
    return w, h
