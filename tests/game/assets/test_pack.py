"""The pack container: round trips, determinism, and refusal of every corruption."""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from game.assets.pack import (
    ALIGN,
    FORMAT_VERSION,
    HEADER_SIZE,
    MAGIC,
    PackError,
    encode_pack,
    load_pack_bytes,
    open_pack,
    write_pack,
)


def sample_arrays() -> dict[str, np.ndarray]:
    return {
        "a.f32": np.arange(12, dtype=np.float32).reshape(3, 4),
        "b.u16": np.array([1, 2, 65535], dtype=np.uint16),
        "c.i8": np.array([-5], dtype=np.int8),
        "d.empty": np.zeros((0, 3), dtype=np.float32),
        "e.scalar": np.array(7.5, dtype=np.float64),
    }


def test_round_trip_zero_copy(tmp_path):
    path = tmp_path / "x.swpak"
    write_pack(path, {"kind": "test", "name": "x", "nested": {"k": [1, 2]}}, sample_arrays())
    with open_pack(path) as pack:
        assert pack.meta == {"kind": "test", "name": "x", "nested": {"k": [1, 2]}}
        assert set(pack) == set(sample_arrays())
        for name, want in sample_arrays().items():
            got = pack[name]
            assert got.dtype == want.dtype and got.shape == want.shape
            np.testing.assert_array_equal(got, want)
        view = pack["a.f32"]
        assert not view.flags.writeable  # a view over the read-only map
        assert not view.flags.owndata
        assert pack.sections["a.f32"].offset % ALIGN == 0


def test_deterministic_bytes():
    arrays = sample_arrays()
    first = encode_pack({"z": 1, "a": 2}, arrays)
    second = encode_pack({"a": 2, "z": 1}, dict(reversed(list(arrays.items()))))
    assert first == second
    assert first[:8] == MAGIC
    assert len(first) % ALIGN == 0


def test_big_endian_input_is_stored_little_endian():
    data = encode_pack({}, {"x": np.array([1.5, 2.5], dtype=">f4")})
    pack = load_pack_bytes(data)
    assert pack["x"].dtype == np.dtype("<f4")
    np.testing.assert_array_equal(pack["x"], [1.5, 2.5])


def test_every_flipped_bit_is_refused():
    data = encode_pack({"kind": "t"}, {"v": np.arange(5, dtype=np.float32), "w": np.arange(3, dtype=np.uint8)})
    for index in range(len(data)):
        for bit in (0, 7):
            bad = bytearray(data)
            bad[index] ^= 1 << bit
            with pytest.raises(PackError):
                load_pack_bytes(bytes(bad), "bad.swpak")


def test_every_truncation_is_refused():
    data = encode_pack({"kind": "t"}, {"v": np.arange(40, dtype=np.float32)})
    for size in range(len(data)):
        with pytest.raises(PackError):
            load_pack_bytes(data[:size])
    with pytest.raises(PackError, match="trailing"):
        load_pack_bytes(data + b"\0" * 64)


def _rehash_header(buf: bytearray) -> bytes:
    import xxhash

    struct.pack_into("<Q", buf, 56, xxhash.xxh3_64_intdigest(bytes(buf[:56])))
    return bytes(buf)


def test_clear_errors_for_magic_and_version(tmp_path):
    data = bytearray(encode_pack({}, {"v": np.zeros(2, np.float32)}))
    not_pack = tmp_path / "n.swpak"
    not_pack.write_bytes(b"PNG" + bytes(data[3:]))
    with pytest.raises(PackError, match=r"n\.swpak: not a Sweet Water pack"):
        open_pack(not_pack)
    struct.pack_into("<I", data, 8, FORMAT_VERSION + 1)
    newer = tmp_path / "v.swpak"
    newer.write_bytes(_rehash_header(data))
    with pytest.raises(PackError, match="version 2"):
        open_pack(newer)


def test_out_of_bounds_offsets_refused_even_with_valid_checksums():
    """A writer bug (bad offsets but consistent hashes) must still be caught."""
    import xxhash

    data = bytearray(encode_pack({}, {"v": np.zeros(4, np.float32)}))
    entry = HEADER_SIZE
    struct.pack_into("<Q", data, entry + 48, 10_000_000)  # offset past the end
    table = bytes(data[HEADER_SIZE : HEADER_SIZE + 96])
    struct.pack_into("<Q", data, 48, xxhash.xxh3_64_intdigest(table))
    with pytest.raises(PackError, match="runs past the end"):
        load_pack_bytes(_rehash_header(data))


def test_missing_empty_and_directory(tmp_path):
    with pytest.raises(PackError, match="No such file"):
        open_pack(tmp_path / "missing.swpak")
    (tmp_path / "empty.swpak").write_bytes(b"")
    with pytest.raises(PackError, match="empty"):
        open_pack(tmp_path / "empty.swpak")
    with pytest.raises(PackError):
        open_pack(tmp_path)


def test_atomic_write_keeps_old_file_on_failure(tmp_path):
    path = tmp_path / "p.swpak"
    write_pack(path, {"n": 1}, {"v": np.zeros(1, np.float32)})
    before = path.read_bytes()
    with pytest.raises(ValueError):
        write_pack(path, {"n": 2}, {"v": np.zeros(1, dtype=np.complex64)})
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["p.swpak"]  # no temp files left behind


def test_unsupported_inputs_rejected():
    with pytest.raises(ValueError):
        encode_pack({}, {"x" * 37: np.zeros(1, np.float32)})
    with pytest.raises(ValueError):
        encode_pack({}, {"x": np.zeros((1, 1, 1, 1, 1), np.float32)})
    with pytest.raises(ValueError):
        encode_pack({"bad": float("nan")}, {})


dtypes = st.sampled_from(["<f4", "<f8", "i1", "<i2", "<i4", "<i8", "u1", "<u2", "<u4", "<u8", "<f2"])


@settings(max_examples=40, deadline=None)
@given(
    st.dictionaries(
        st.text("abcdefgh.", min_size=1, max_size=12),
        st.tuples(dtypes, st.lists(st.integers(0, 5), max_size=3)),
        max_size=5,
    )
)
def test_round_trip_property(spec):
    rng = np.random.default_rng(1)
    arrays = {name: (rng.random(shape) * 100).astype(dt) for name, (dt, shape) in spec.items()}
    pack = load_pack_bytes(encode_pack({"n": len(arrays)}, arrays))
    assert set(pack) == set(arrays)
    for name, want in arrays.items():
        np.testing.assert_array_equal(pack[name], want)
