"""The .swpak container: one format for every asset kind, written and read here only.

Layout (all little-endian; byte by byte in docs/pack-format.md):

    header   64 bytes   magic, version, flags, sizes, hashes of table and metadata
    table    96 bytes per section: name, dtype, shape, offset, size, XXH3-64 hash
    metadata UTF-8 JSON (sorted keys), zero-padded to 64 bytes
    data     each section aligned to 64 bytes, gaps zero-filled

Reading is mmap + bounds checks + ``np.frombuffer`` views: no parsing, no copies.
Every offset, size and count read from a file is checked before it is used, so a
corrupt or truncated pack raises :class:`PackError` naming the file, never garbage.
"""

from __future__ import annotations

import contextlib
import json
import math
import mmap
import os
import struct
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xxhash

from game.assets.fileio import PackError as PackError  # re-exported: the kinds' modules import it from here
from game.assets.fileio import atomic_write_bytes as atomic_write_bytes  # re-exported
from game.assets.jsontext import JsonProblem, parse_json

MAGIC = b"SWPAK\r\n\x1a"
FORMAT_VERSION = 1
ALIGN = 64
HEADER_SIZE = 64
ENTRY_SIZE = 96
NAME_SIZE = 36
MAX_DIMS = 4
MAX_SECTIONS = 1 << 16
MAX_META = 64 << 20

# magic, version, flags, file_size, section_count, table_offset, meta_offset,
# meta_size, meta_hash, table_hash -> header_hash (of bytes 0..56) at byte 56
_HEADER = struct.Struct("<8sIIQIIIIQQ")
_HEADER_HASH = struct.Struct("<Q")
HEADER_HASHED = 56
# name, dtype code, ndim, reserved(2), hash, offset, nbytes, shape[4]
_ENTRY = struct.Struct("<36sBBHQQQ4Q")
assert _HEADER.size == HEADER_HASHED and _ENTRY.size == ENTRY_SIZE

DTYPES: dict[int, np.dtype] = {
    1: np.dtype("<f4"),
    2: np.dtype("<f8"),
    3: np.dtype("i1"),
    4: np.dtype("<i2"),
    5: np.dtype("<i4"),
    6: np.dtype("<i8"),
    7: np.dtype("u1"),
    8: np.dtype("<u2"),
    9: np.dtype("<u4"),
    10: np.dtype("<u8"),
    11: np.dtype("<f2"),
}
_CODES = {dt: code for code, dt in DTYPES.items()}


def _align(n: int) -> int:
    return (n + ALIGN - 1) // ALIGN * ALIGN


def _hash(data: bytes | memoryview) -> int:
    """XXH3-64: ten times faster than CRC32 here, so checking every byte stays cheap."""
    return xxhash.xxh3_64_intdigest(data)


def _dtype_code(array: np.ndarray, name: str) -> int:
    code = _CODES.get(array.dtype.newbyteorder("<"))
    if code is None:
        raise ValueError(f"section {name!r}: dtype {array.dtype} cannot be stored in a pack")
    return code


def encode_pack(meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> bytes:
    """Serialize metadata and named arrays into pack bytes (deterministic).

    Sections are written in sorted name order so the same inputs give the same bytes.
    """
    names = sorted(arrays)
    if len(names) > MAX_SECTIONS:
        raise ValueError("too many sections")
    meta_bytes = json.dumps(meta, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode(
        "utf-8"
    )
    table_offset = HEADER_SIZE
    meta_offset = table_offset + ENTRY_SIZE * len(names)
    data_offset = _align(meta_offset + len(meta_bytes))

    entries: list[bytes] = []
    blobs: list[tuple[int, bytes]] = []
    cursor = data_offset
    for name in names:
        raw_name = name.encode("utf-8")
        if not raw_name or len(raw_name) > NAME_SIZE or b"\0" in raw_name:
            raise ValueError(f"section name {name!r} must be 1..{NAME_SIZE} bytes, no NUL")
        array = np.asarray(arrays[name])
        if array.ndim > MAX_DIMS:
            raise ValueError(f"section {name!r}: at most {MAX_DIMS} dimensions")
        code = _dtype_code(array, name)
        data = np.ascontiguousarray(array, dtype=DTYPES[code]).tobytes()
        shape = list(array.shape) + [0] * (MAX_DIMS - array.ndim)
        entries.append(_ENTRY.pack(raw_name, code, array.ndim, 0, _hash(data), cursor, len(data), *shape))
        blobs.append((cursor, data))
        cursor = _align(cursor + len(data))
    file_size = cursor

    out = bytearray(file_size)
    table = b"".join(entries)
    out[table_offset:meta_offset] = table
    out[meta_offset : meta_offset + len(meta_bytes)] = meta_bytes
    for offset, data in blobs:
        out[offset : offset + len(data)] = data
    header = _HEADER.pack(
        MAGIC,
        FORMAT_VERSION,
        0,
        file_size,
        len(names),
        table_offset,
        meta_offset,
        len(meta_bytes),
        _hash(meta_bytes),
        _hash(table),
    )
    out[0:HEADER_HASHED] = header
    out[HEADER_HASHED:HEADER_SIZE] = _HEADER_HASH.pack(_hash(header))
    return bytes(out)


def write_pack(path: str | os.PathLike[str], meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> bytes:
    """Encode and atomically write a pack; returns the bytes written."""
    data = encode_pack(meta, arrays)
    atomic_write_bytes(path, data)
    return data


class SectionInfo:
    """One table entry, already checked against the file."""

    __slots__ = ("name", "dtype", "shape", "offset", "nbytes", "hash")

    def __init__(self, name: str, dtype: np.dtype, shape: tuple[int, ...], offset: int, nbytes: int, hash: int) -> None:
        self.name, self.dtype, self.shape = name, dtype, shape
        self.offset, self.nbytes, self.hash = offset, nbytes, hash

    def __repr__(self) -> str:
        return f"SectionInfo({self.name!r}, {self.dtype}, {self.shape}, @{self.offset})"


class Pack(Mapping[str, np.ndarray]):
    """An open pack: ``meta`` (dict) and read-only zero-copy array views by name."""

    def __init__(
        self, path: Path, buffer: Any, meta: dict[str, Any], sections: dict[str, SectionInfo], mapped: mmap.mmap | None
    ) -> None:
        self.path = path
        self.meta = meta
        self.sections = sections
        self._buffer = buffer
        self._mmap = mapped
        self._views: dict[str, np.ndarray] = {}

    def __getitem__(self, name: str) -> np.ndarray:
        view = self._views.get(name)
        if view is None:
            info = self.sections[name]
            count = math.prod(info.shape)
            view = np.frombuffer(self._buffer, dtype=info.dtype, count=count, offset=info.offset).reshape(info.shape)
            self._views[name] = view
        return view

    def __iter__(self) -> Iterator[str]:
        return iter(self.sections)

    def __len__(self) -> int:
        return len(self.sections)

    @property
    def kind(self) -> str:
        return str(self.meta.get("kind", ""))

    @property
    def file_size(self) -> int:
        return len(self._buffer)

    def close(self) -> None:
        """Drop the views and unmap (views handed out keep the mapping alive)."""
        self._views.clear()
        self._buffer = None
        if self._mmap is not None:
            with contextlib.suppress(BufferError):  # a caller still holds a view; the map is freed with it
                self._mmap.close()
            self._mmap = None

    def __enter__(self) -> Pack:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _fail(path: Path, message: str) -> PackError:
    return PackError(f"{path}: {message}")


def parse_pack(path: Path, buf: Any, verify: bool = True) -> tuple[dict[str, Any], dict[str, SectionInfo]]:
    """Check the structure of pack bytes and return (metadata, sections).

    ``verify`` also checks every section's CRC and that all padding is zero, so that
    every byte of the file is covered. Header, table and metadata are always checked.
    """
    size = len(buf)
    if size < HEADER_SIZE:
        raise _fail(path, f"truncated: {size} bytes, a pack header needs {HEADER_SIZE}")
    view = memoryview(buf)
    if bytes(view[0:8]) != MAGIC:
        raise _fail(path, "not a Sweet Water pack (bad magic)")
    (_, version, flags, file_size, count, table_offset, meta_offset, meta_size, meta_hash, table_hash) = (
        _HEADER.unpack_from(view, 0)
    )
    if version != FORMAT_VERSION:
        raise _fail(path, f"pack format version {version}, this build reads {FORMAT_VERSION}")
    (header_hash,) = _HEADER_HASH.unpack_from(view, HEADER_HASHED)
    if _hash(view[0:HEADER_HASHED]) != header_hash:
        raise _fail(path, "header checksum mismatch (corrupt header)")
    if flags != 0:
        raise _fail(path, f"unknown header flags 0x{flags:x}")
    if file_size != size:
        what = "truncated" if size < file_size else "has trailing bytes"
        raise _fail(path, f"{what}: header says {file_size} bytes, file has {size}")
    if count > MAX_SECTIONS:
        raise _fail(path, f"section count {count} is implausible")
    table_end = table_offset + count * ENTRY_SIZE
    if table_offset != HEADER_SIZE or meta_offset != table_end:
        raise _fail(path, "table or metadata offset out of place")
    if meta_size > MAX_META or meta_offset + meta_size > size:
        raise _fail(path, "metadata runs past the end of the file")
    if _hash(view[table_offset:table_end]) != table_hash:
        raise _fail(path, "section table checksum mismatch")
    meta_bytes = view[meta_offset : meta_offset + meta_size]
    if _hash(meta_bytes) != meta_hash:
        raise _fail(path, "metadata checksum mismatch")
    try:
        meta = parse_json(bytes(meta_bytes).decode("utf-8"))
    except (UnicodeDecodeError, JsonProblem) as exc:
        raise _fail(path, f"metadata is not valid JSON: {exc}") from None
    if not isinstance(meta, dict):
        raise _fail(path, "metadata is not a JSON object")

    sections = _parse_table(path, view, count, table_offset, meta_offset + meta_size, size, verify)
    return meta, sections


def _parse_table(
    path: Path, view: memoryview, count: int, table_offset: int, meta_end: int, size: int, verify: bool
) -> dict[str, SectionInfo]:
    """Check every table entry: dtype, shape against size, alignment, order, bounds."""
    sections: dict[str, SectionInfo] = {}
    cursor = _align(meta_end)  # the earliest offset the next section may have
    used_end = meta_end  # the end of the last meaningful byte so far
    gaps = []
    table = view[table_offset : table_offset + count * ENTRY_SIZE]
    for index, raw in enumerate(_ENTRY.iter_unpack(table)):
        raw_name, code, ndim, reserved, entry_hash, offset, nbytes = raw[:7]
        dims = raw[7:]
        where = f"section {index}"
        if reserved:
            raise _fail(path, f"{where}: reserved bytes are not zero")
        name_bytes = raw_name.rstrip(b"\0")
        if not name_bytes or b"\0" in name_bytes:
            raise _fail(path, f"{where}: bad name")
        try:
            name = name_bytes.decode("utf-8")
        except UnicodeDecodeError:
            raise _fail(path, f"{where}: name is not UTF-8") from None
        if name in sections:
            raise _fail(path, f"section {name!r}: duplicate name")
        dtype = DTYPES.get(code)
        if dtype is None:
            raise _fail(path, f"{where}: unknown dtype code {code}")
        if ndim > MAX_DIMS or any(dims[ndim:]):
            raise _fail(path, f"{where}: bad shape")
        shape = dims[:ndim]
        if math.prod(shape) * dtype.itemsize != nbytes:
            raise _fail(path, f"{where}: size {nbytes} does not match its shape {shape}")
        if offset % ALIGN:
            raise _fail(path, f"{where}: misaligned offset {offset}")
        if offset > size or nbytes > size - offset:
            raise _fail(path, f"{where}: offset {offset} size {nbytes} runs past the end of the file")
        if offset < cursor:
            raise _fail(path, f"{where}: overlaps the previous section or the metadata")
        gaps.append((used_end, offset))
        used_end = offset + nbytes
        cursor = _align(used_end)
        sections[name] = SectionInfo(name, dtype, shape, offset, nbytes, entry_hash)
    if cursor != size:
        raise _fail(path, f"file size {size} does not end at the last section ({cursor})")
    gaps.append((used_end, size))
    if verify:
        for info in sections.values():
            if _hash(view[info.offset : info.offset + info.nbytes]) != info.hash:
                raise _fail(path, f"section {info.name!r}: checksum mismatch (corrupt data)")
        for start, stop in gaps:
            if stop > start and bytes(view[start:stop]).strip(b"\0"):
                raise _fail(path, f"padding at bytes {start}..{stop} is not zero")
    return sections


def open_pack(path: str | os.PathLike[str], verify: bool = True) -> Pack:
    """Memory-map a pack and check it; arrays are zero-copy read-only views."""
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            if size == 0:
                raise _fail(path, "empty file")
            mapped = mmap.mmap(handle.fileno(), 0, access=mmap.ACCESS_READ)
    except OSError as exc:
        raise _fail(path, exc.strerror or str(exc)) from None
    try:
        meta, sections = parse_pack(path, mapped, verify=verify)
    except BaseException:
        with contextlib.suppress(BufferError):  # a view made while checking is still referenced; freed with it
            mapped.close()
        raise
    return Pack(path, mapped, meta, sections, mapped)


def load_pack_bytes(data: bytes, name: str = "<bytes>", verify: bool = True) -> Pack:
    """Open pack bytes held in memory (tests, network, embedded packs)."""
    meta, sections = parse_pack(Path(name), data, verify=verify)
    return Pack(Path(name), data, meta, sections, None)
