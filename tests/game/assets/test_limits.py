"""One table of limits: the pack writer refuses exactly what the reader would refuse."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import game.assets.limits as limits
from game.assets.pack import encode_pack, load_pack_bytes
from game.errors import LimitError, PackError

SMALL = {"MAX_SECTIONS": 3, "MAX_META_BYTES": 300, "MAX_SECTION_BYTES": 2048, "MAX_PACK_BYTES": 6000}


def _nested(depth: int) -> object:
    value: object = 0
    for _ in range(depth):
        value = [value]
    return value


def test_writer_refuses_metadata_over_the_readers_limit():
    meta = {"kind": "particle", "effect": "x" * (limits.MAX_META_BYTES + 1)}
    with pytest.raises(LimitError) as caught:
        encode_pack(meta, {}, source="particles/huge.particle.json")
    assert str(caught.value).startswith("particles/huge.particle.json: cannot be packed: metadata is 64.0 MiB")


def test_writer_refuses_what_json_rules_refuse():
    with pytest.raises(LimitError, match="integer with 30 digits"):
        encode_pack({"n": 10**29}, {}, source="a.json")
    with pytest.raises(LimitError, match="nested more than 64"):
        encode_pack({"n": _nested(limits.MAX_JSON_DEPTH + 1)}, {}, source="a.json")
    assert load_pack_bytes(encode_pack({"n": _nested(limits.MAX_JSON_DEPTH - 1)}, {})).meta["n"]


@settings(max_examples=60, deadline=None)
@given(
    meta_len=st.integers(0, 400),
    sections=st.lists(st.integers(0, 700), max_size=5),
    depth=st.integers(1, 70),
)
def test_writer_and_reader_agree_on_every_limit(meta_len, sections, depth):
    """Over small limits, a pack the writer makes opens, and one it refuses is refused by the reader."""
    meta = {"pad": "m" * meta_len, "deep": _nested(depth)}
    arrays = {f"s{i}": np.zeros(n, np.float32) for i, n in enumerate(sections)}
    made = encode_pack(meta, arrays) if depth <= limits.MAX_JSON_DEPTH - 1 else None  # under the real limits
    saved = {name: getattr(limits, name) for name in SMALL}
    try:
        for name, value in SMALL.items():
            setattr(limits, name, value)
        try:
            data = encode_pack(meta, arrays, source="x")
        except LimitError:
            if made is not None:  # a writer without the check would have made it: the reader must refuse it
                with pytest.raises(PackError):
                    load_pack_bytes(made)
        else:
            assert load_pack_bytes(data).meta["pad"] == meta["pad"]
    finally:
        for name, value in saved.items():
            setattr(limits, name, value)


def test_reader_refuses_a_section_over_the_limit(monkeypatch):
    data = encode_pack({}, {"big": np.zeros(1024, np.float32)})
    monkeypatch.setattr(limits, "MAX_SECTION_BYTES", 1000)
    with pytest.raises(PackError, match="section 'big' is 4.0 KiB, over the limit"):
        load_pack_bytes(data)
    with pytest.raises(LimitError, match="section 'big' is 4.0 KiB"):
        encode_pack({}, {"big": np.zeros(1024, np.float32)}, source="x")
