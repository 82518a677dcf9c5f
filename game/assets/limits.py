"""The pack container's limits: one table that the writer and the reader both enforce.

A limit that only the reader knows lets the compiler write a pack that the game then
refuses (the 10^7-key particle effect that built "ok"); a limit that only the writer
knows lets a crafted pack through. So both sides import these numbers, and
:func:`over_limits` is the one check of a pack's shape against them. Standard library
only: the compiler's discovery and the state file reader import it without numpy.
"""

from __future__ import annotations

from collections.abc import Iterable

MAX_SECTIONS = 1 << 16  # sections in one pack
MAX_META_BYTES = 64 << 20  # the metadata's UTF-8 JSON
MAX_SECTION_BYTES = 2 << 30  # one section's data (an 8192^2 RGBA8 texture with mips is 358 MB)
MAX_PACK_BYTES = 4 << 30  # the whole file
MAX_DIMS = 4  # dimensions of one section's array
NAME_BYTES = 36  # a section name's UTF-8 bytes (the table entry's field)
MAX_JSON_DEPTH = 64  # arrays and objects nested in the metadata (and in any JSON read as untrusted)
MAX_INT_DIGITS = 18  # digits of an integer in that JSON: fits an int64

LIMITS: dict[str, int] = {
    "sections": MAX_SECTIONS,
    "metadata bytes": MAX_META_BYTES,
    "section bytes": MAX_SECTION_BYTES,
    "pack bytes": MAX_PACK_BYTES,
    "dimensions": MAX_DIMS,
    "section name bytes": NAME_BYTES,
    "JSON depth": MAX_JSON_DEPTH,
    "JSON integer digits": MAX_INT_DIGITS,
}


def size_text(n: int) -> str:
    """A byte count as people read it: ``80.0 MiB``."""
    for unit, shift in (("GiB", 30), ("MiB", 20), ("KiB", 10)):
        if n >= 1 << shift:
            return f"{n / (1 << shift):.1f} {unit}"
    return f"{n} bytes"


def over_limits(section_count: int, meta_bytes: int, section_sizes: Iterable[tuple[str, int]], pack_bytes: int) -> str:
    """Why a pack of this shape breaks a limit (one phrase), or "" when it fits."""
    if section_count > MAX_SECTIONS:
        return f"{section_count} sections, over the limit of {MAX_SECTIONS}"
    if meta_bytes > MAX_META_BYTES:
        return f"metadata is {size_text(meta_bytes)}, over the limit of {size_text(MAX_META_BYTES)}"
    for name, nbytes in section_sizes:
        if nbytes > MAX_SECTION_BYTES:
            return f"section {name!r} is {size_text(nbytes)}, over the limit of {size_text(MAX_SECTION_BYTES)}"
    if pack_bytes > MAX_PACK_BYTES:
        return f"the pack would be {size_text(pack_bytes)}, over the limit of {size_text(MAX_PACK_BYTES)}"
    return ""
