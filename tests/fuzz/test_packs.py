"""Mutated packs of every kind (real baked ones, re-encoded so the checksums hold and the
mutation reaches the kind's reader): each is refused in one line, or validates and is then
used by the game without any error; inspect and validate never show a traceback."""

from __future__ import annotations

import contextlib
import copy
import io
import tempfile
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from game.assets.pack import DTYPES, MAX_DIMS, encode_pack
from game.errors import LimitError
from tests.fuzz.exercise import use_file
from tests.fuzz.helpers import EXPECTED, examples, mutate_tree, within
from tools.asset_compiler.validate import validate_file

STORABLE = sorted({dt.str for dt in DTYPES.values()})
EXTRA_SECTIONS = ["tex.0.color", "tex.0.normal", "mip.9", "e9.rate", "tex.5", "mesh.positions", "junk"]


def _hostile_element(data: st.DataObject, dtype: np.dtype) -> object:
    if dtype.kind == "f":
        return data.draw(st.sampled_from([np.nan, np.inf, -np.inf, 1e30, -1e30, 0.0, 65504.0]), label="float")
    info = np.iinfo(dtype)
    return data.draw(st.sampled_from(sorted({info.max, info.min, 0, 1, info.max // 2, -1 if info.min else 2})))


def mutate_arrays(data: st.DataObject, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """One edit of the sections: a hostile element, another dtype, another shape, one dropped or added."""
    arrays = dict(arrays)
    op = data.draw(st.sampled_from(["element", "element", "dtype", "shape", "drop", "add"]), label="array op")
    if op == "add" or not arrays:
        name = data.draw(st.sampled_from(EXTRA_SECTIONS), label="new section")
        shape = data.draw(st.lists(st.integers(0, 5), min_size=1, max_size=3), label="shape")
        dtype = data.draw(st.sampled_from(STORABLE), label="dtype")
        arrays[name] = np.zeros(shape, dtype)
        return arrays
    name = data.draw(st.sampled_from(sorted(arrays)), label="section")
    array = arrays[name]
    if op == "element" and array.size:
        array = array.copy()
        index = data.draw(st.integers(0, array.size - 1), label="index")
        array.reshape(-1)[index] = _hostile_element(data, array.dtype)
    elif op == "dtype":
        array = array.astype(data.draw(st.sampled_from(STORABLE), label="as"))
    elif op == "shape":
        how = data.draw(st.sampled_from(["shorter", "longer", "flat", "extra axis", "empty"]), label="reshape")
        if how == "shorter" and len(array):
            array = array[:-1]
        elif how == "longer" and len(array):
            array = np.concatenate([array, array[-1:]])
        elif how == "flat":
            array = array.reshape(-1)
        elif how == "extra axis" and array.ndim < MAX_DIMS:
            array = array[..., None]
        elif how == "empty":
            array = array[:0]
    elif op == "drop":
        del arrays[name]
        return arrays
    arrays[name] = array
    return arrays


def _no_traceback(argv: list[str]) -> None:
    from tools.asset_compiler.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:  # validate's own exit status, as the console script would exit
            code = exc.code
    assert code in (0, 1), (code, err.getvalue())
    assert "internal error" not in err.getvalue() and "Traceback" not in err.getvalue(), err.getvalue()


def _hostile_encode(meta: Any, arrays: dict[str, np.ndarray]) -> bytes:
    """The pack bytes, as a hostile tool would write them: our writer refuses metadata that
    breaks the reader's JSON rules (a 19-digit integer, deep nesting), and a crafted pack
    need not come from our writer, so those are written anyway for the reader to refuse."""
    try:
        return encode_pack(meta, arrays)
    except LimitError:
        with mock.patch("game.assets.pack.parse_json"):  # skip only the writer's own JSON check
            return encode_pack(meta, arrays)


@examples(40)
@given(data=st.data())
def test_a_mutated_pack_is_refused_in_one_line_or_plays(good_packs, data) -> None:
    name = data.draw(st.sampled_from(sorted(good_packs)), label="pack")
    meta, arrays = good_packs[name]
    meta = copy.deepcopy(meta)
    how = data.draw(st.sampled_from(["meta", "meta", "arrays", "both", "bytes"]), label="mutate")
    if how in ("meta", "both"):
        meta = mutate_tree(data, meta)
    if how in ("arrays", "both"):
        arrays = mutate_arrays(data, arrays)
    try:
        blob = bytearray(_hostile_encode(meta, arrays))
    except (TypeError, ValueError, LimitError):
        return  # the writer refuses it (not JSON, not storable, over a size limit): nothing reaches a reader
    if how == "bytes":
        for _ in range(data.draw(st.integers(1, 4), label="flips")):
            blob[data.draw(st.integers(0, len(blob) - 1), label="byte")] ^= data.draw(st.integers(1, 255))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "mutated.swpak"
        path.write_bytes(bytes(blob))
        with within():
            try:
                validate_file(path)
            except EXPECTED:
                pass
            else:
                with contextlib.suppress(EXPECTED):  # the game refusing it in one line (no player_start)
                    use_file(path)
            if data.draw(st.booleans(), label="cli"):
                _no_traceback(["inspect", str(path)])
                _no_traceback(["validate", str(path)])
