"""Every limit on untrusted input, in one table that the writers and the readers share.

A limit that only the reader knows lets the compiler write a pack that the game then
refuses (the 10^7-key particle effect that built "ok"); a limit that only the writer
knows lets a crafted pack through. So every side imports these numbers from here, and
:func:`over_limits` is the one check of a pack's shape against them. The numbers for
sources (file sizes, nesting, counts), images (checked on the header) and each pack
kind's reader live here as well: docs/limits.md documents them, and its table of all
limits is :func:`markdown_table` (a test keeps the two the same). Standard library only:
the compiler's discovery and the state file reader import it without numpy.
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

# ---------------------------------------------------------------- text formats
MAX_TOML_DEPTH = 32  # tables and arrays nested in a TOML file (anim.toml, textures.toml)
MAX_TOML_INT = (1 << 63) - 1  # a TOML integer: an int64, anything larger is not a count, an index or a size
MAX_USER_FILE_BYTES = 1 << 20  # settings.toml, progress.json: a few KiB; anything larger is not ours
MAX_STATE_BYTES = 256 << 20  # the build's OUT/.sweetwater-cache.json

# ---------------------------------------------------------------- sources (the compiler)
MAX_MD5_BYTES = 256 << 20  # a .md5mesh or .md5anim file
MAX_ANIM_TOML_BYTES = 1 << 20  # a model's anim.toml
MAX_TEXTURE_SETTINGS_BYTES = 1 << 20  # textures/textures.toml
MAX_GLTF_BYTES = 256 << 20  # a .gltf or .glb file, and each external buffer it names
MAX_DATA_URI_CHARS = 64 << 20  # a glTF buffer or image embedded as base64 text (about 48 MiB of data)
MAX_ACCESSOR_BYTES = 256 << 20  # a glTF accessor with no bufferView (zeros the file does not pay for)
MAX_PLACED_NODES = 100_000  # glTF nodes placed in the scene (a node listed under many parents counts each time)
MAX_GLTF_NAME = 1024  # characters of a glTF node's name (the level pack keeps node names)
MAX_COORDINATE = 1e9  # metres: a transform or position beyond this is not a level (float32 overflows)
MAX_EFFECT_BYTES = 16 << 20  # a .particle.json (the editor writes a few KiB)
MAX_CURVE_KEYS = 1024  # keys of one particle curve (sampled into 256 entries)
MAX_GRADIENT_STOPS = 1024  # stops of one colour gradient
MAX_BURSTS = 1024  # bursts of one emitter
MAX_EMITTERS = 256  # emitters of one effect, sub-emitters included
MAX_PARTICLES = 1_000_000  # an emitter's max_particles
MAX_WAV_BYTES = 256 << 20  # a sound source

# ---------------------------------------------------------------- images (checked on the header)
MAX_IMAGE_BYTES = 256 << 20  # the image file itself
MAX_IMAGE_SIDE = 16384  # texels on a side
MAX_IMAGE_PIXELS = 12288 * 12288  # 144 Mpixel: 576 MiB decoded to RGBA8
MAX_SPRITE_SIZE = 4096  # a particle sprite's texels on a side

# ---------------------------------------------------------------- each pack kind's reader
MAX_PACK_NAME = 1024  # characters of a pack name one pack gives for another (a level's texture)
MAX_META_NAME = 256  # characters of any name in a pack's metadata (joints, meshes, entities ...)
MAX_COUNT = 1 << 31  # counts and offsets in metadata: a section can't hold more rows than this
MAX_JOINTS = 1 << 16  # a model's joints (skin joints are u2)
MAX_FRAME_RATE = 1000.0  # an animation clip's frames per second
MAX_FADE = 60.0  # seconds of an animation clip's fade
MAX_CELL_COUNT = 1 << 26  # cells of a level's collision grid
MAX_PROPERTY = 1e6  # metres, seconds or kilograms in a level entity's property (level/schema.py PROPERTY_MAX)
MAX_TEXTURE_SIDE = 16384  # texels on a side of a texture pack's level (GL_MAX_TEXTURE_SIZE of current GPUs)
MAX_LUT_SIZE = 1 << 16  # entries of a particle pack's sampled tables


class Limit:
    """One row of the table: the constant, its value as people read it, what it bounds."""

    def __init__(self, name: str, shown: str, what: str) -> None:
        self.name, self.shown, self.what = name, shown, what

    def __repr__(self) -> str:
        return f"Limit({self.name}={self.shown})"


def _shown(name: str, value: float) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if name.endswith("_BYTES") and value >= 1 << 10:
        return size_text(value).replace(".0 ", " ")
    if value >= 1 << 20 and (value + 1).bit_count() == 1:
        return f"2^{(value + 1).bit_length() - 1} - 1"
    if value >= 1 << 20 and value.bit_count() == 1:
        return f"2^{value.bit_length() - 1}"
    return f"{value:,}"


def table() -> list[Limit]:
    """Every limit in this module, in its order, with the comment beside it as its meaning."""
    rows = []
    with open(__file__, encoding="utf-8") as handle:
        lines = handle.read().splitlines()
    for line in lines:
        name, _, rest = line.partition(" = ")
        if not (name.startswith("MAX_") or name == "NAME_BYTES") or "#" not in rest:
            continue
        rows.append(Limit(name, _shown(name, globals()[name]), rest.split("#", 1)[1].strip()))
    return rows


def markdown_table() -> str:
    """The table of docs/limits.md's "Every limit" section."""
    lines = ["| constant | limit | what it bounds |", "|---|---|---|"]
    lines += [f"| `{row.name}` | {row.shown} | {row.what} |" for row in table()]
    return "\n".join(lines) + "\n"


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


if __name__ == "__main__":  # python -m game.assets.limits: the table docs/limits.md holds
    print(markdown_table(), end="")
