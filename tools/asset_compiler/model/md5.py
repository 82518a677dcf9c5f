"""id Tech 4 MD5 (MD5Version 10) reader: ``.md5mesh`` and ``.md5anim``.

The text is tokenized once (one regex pass); the bulk records (verts, tris, weights,
joints, frames) are then checked and converted with numpy a whole block at a time.
Line numbers are only worked out when something is wrong, so the fast path pays
nothing for them. Every count and index is validated; a count that cannot be true
for the file's size is an error before anything is allocated.

Conventions (ARCHITECTURE.md, "MD5 rules"): mesh joints are absolute (model space),
anim joints parent-relative; quaternions are stored (x, y, z, w) with
w = -sqrt(max(0, 1 - x^2 - y^2 - z^2)) in Hamilton maths.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tools.asset_compiler.errors import SourceError

WarnFn = Callable[[str, int | None, str], None]

# A comment yields an empty group (dropped); a lone '"' is kept so it can be reported.
_TOKEN = re.compile(r'//[^\n]*|("[^"\n]*"|[(){}]|(?:[^\s(){}"/]|/(?!/))+|"|/)')
_INT_TOKEN = re.compile(r"[+-]?\d+\Z")
BIAS_TOLERANCE = 1e-3
MAX_FLAGS = 63


def _no_warn(path: str, line: int | None, message: str) -> None:
    return None


def w_from_xyz(xyz: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) from MD5's stored x, y, z (w <= 0, clamped)."""
    xyz = np.asarray(xyz, dtype=np.float64)
    w = -np.sqrt(np.maximum(0.0, 1.0 - np.einsum("...i,...i->...", xyz, xyz)))
    return np.concatenate([xyz, w[..., None]], axis=-1)


_SPECIAL = re.compile(r'("[^"\n]*"|//[^\n]*)')


def _tokenize(text: str) -> list[str]:
    """All tokens, comments dropped: the same sequence as ``_TOKEN`` finds, faster.

    Only quoted strings and comments need a regex; the rest is padded and split.
    """
    toks: list[str] = []
    parts = _SPECIAL.split(text)
    for i, part in enumerate(parts):
        if i % 2:
            if part[0] == '"':
                toks.append(part)
        elif part:
            for c in '(){}"':
                if c in part:
                    part = part.replace(c, f" {c} ")
            toks.extend(part.split())
    return toks


class _Tokens:
    """The token stream of one file, with a cursor and lazy line numbers."""

    def __init__(self, path: str, text: str) -> None:
        self.path = path
        self.text = text
        self.toks: list[str] = _tokenize(text)
        self.pos = 0
        self._starts: np.ndarray | None = None

    # -- locations -------------------------------------------------------------
    def line_of(self, index: int) -> int:
        """1-based line of token ``index`` (the end of the file past the last)."""
        if self._starts is None:
            starts = [m.start(1) for m in _TOKEN.finditer(self.text) if m.group(1)]
            self._starts = np.asarray(starts, dtype=np.int64)
        if index >= len(self._starts):
            return self.text.count("\n") + 1
        return self.text.count("\n", 0, int(self._starts[index])) + 1

    def error(self, index: int, message: str) -> SourceError:
        return SourceError(self.path, self.line_of(index), message)

    # -- scalar reads ----------------------------------------------------------
    def at_end(self) -> bool:
        return self.pos >= len(self.toks)

    def peek(self) -> str | None:
        return self.toks[self.pos] if self.pos < len(self.toks) else None

    def next(self, what: str) -> str:
        if self.pos >= len(self.toks):
            raise self.error(self.pos, f"unexpected end of file, expected {what}")
        tok = self.toks[self.pos]
        self.pos += 1
        return tok

    def expect(self, literal: str) -> None:
        tok = self.next(f"'{literal}'")
        if tok != literal:
            raise self.error(self.pos - 1, f"expected '{literal}', found '{tok}'")

    def integer(self, what: str) -> int:
        tok = self.next(what)
        if not _INT_TOKEN.match(tok):
            raise self.error(self.pos - 1, f"expected an integer for {what}, found '{tok}'")
        return int(tok)

    def count(self, what: str, per_item_tokens: int) -> int:
        """A declared count, refused when the rest of the file cannot hold that many."""
        index = self.pos
        value = self.integer(what)
        if value < 0:
            raise self.error(index, f"{what} {value} is negative")
        left = len(self.toks) - self.pos
        if value > left:  # each item takes a token at least: refuse absurd counts before allocating
            raise self.error(
                index, f"{what} {value} cannot be true: the file holds at most {left // max(per_item_tokens, 1)} more"
            )
        return value

    def number(self, what: str) -> float:
        tok = self.next(what)
        try:
            value = float(tok)
        except ValueError:
            raise self.error(self.pos - 1, f"expected a number for {what}, found '{tok}'") from None
        if not np.isfinite(value):
            raise self.error(self.pos - 1, f"{what} is not finite")
        return value

    def string(self, what: str) -> str:
        tok = self.next(what)
        if len(tok) < 2 or tok[0] != '"' or tok[-1] != '"':
            if tok == '"':
                raise self.error(self.pos - 1, f"unterminated string for {what}")
            raise self.error(self.pos - 1, f"expected a quoted string for {what}, found '{tok}'")
        return tok[1:-1]

    # -- bulk reads ------------------------------------------------------------
    def records(self, count: int, template: str, what: str) -> np.ndarray:
        """Read ``count`` fixed-shape records in one go.

        ``template`` has one character per token: a literal token is written as itself
        when it is one of ``(){}``, ``k`` is the record keyword (``what``), ``s`` a quoted
        string, ``i`` an integer, ``f`` a number. Returns an object array
        (count, len(template)) of the raw tokens after checking literals and strings;
        numbers are converted by :meth:`numbers`.
        """
        width = len(template)
        start = self.pos
        end = start + count * width
        complete = min(count, (len(self.toks) - start) // width)  # a short file: check what is there first
        block = np.array(self.toks[start : start + complete * width], dtype=object).reshape(complete, width)
        first_bad: tuple[int, str] | None = None  # (token index, what was expected) earliest in the file
        for col, kind in enumerate(template):
            column = block[:, col]
            if kind in "(){}":
                bad = np.flatnonzero(column != kind)
                expected = f"'{kind}'"
            elif kind == "k":
                bad = np.flatnonzero(column != what)
                expected = f"'{what}'"
            elif kind == "s":
                bad = np.array(
                    [r for r, tok in enumerate(column) if len(tok) < 2 or tok[0] != '"' or tok[-1] != '"'],
                    dtype=np.int64,
                )
                expected = "a quoted string"
            else:
                continue
            if bad.size:
                index = start + int(bad[0]) * width + col
                if first_bad is None or index < first_bad[0]:
                    first_bad = (index, expected)
        if first_bad is not None:
            index, expected = first_bad
            self._refuse_non_number_before(start, template, what, index)
            raise self.error(index, f"expected {expected} in {what}, found '{self.toks[index]}'")
        if complete < count:
            self._refuse_non_number_before(start, template, what, len(self.toks))
            raise self.error(len(self.toks), f"unexpected end of file in {what} records")
        self.pos = end
        self._block_start = start
        return block

    def _refuse_non_number_before(self, start: int, template: str, what: str, index: int) -> None:
        """A misplaced literal is usually a bad number earlier on: name that token first."""
        width = len(template)
        for at in range(start, index):
            kind = template[(at - start) % width]
            if kind in "if" and not _parses_as_number(self.toks[at]):
                wanted = "an integer" if kind == "i" else "a number"
                raise self.error(at, f"expected {wanted} in {what}, found '{self.toks[at]}', which is not a number")

    def numbers(
        self,
        block: np.ndarray,
        template: str,
        what: str,
        integer: bool = False,
    ) -> np.ndarray:
        """Convert the ``i`` (``integer``) or ``f`` columns of a record block at once."""
        kind = "i" if integer else "f"
        cols = [c for c, k in enumerate(template) if k == kind]
        sub = block[:, cols]
        try:
            values = sub.astype(np.float64)
        except (ValueError, TypeError):
            values = None
        if values is not None:
            ok = np.isfinite(values)
            if integer:
                ok &= (values == np.round(values)) & (np.abs(values) < 2**31)
            if ok.all():
                return values.astype(np.int64) if integer else values
            row, col = np.argwhere(~ok)[0]
        else:
            row, col = next(
                (r, c) for r in range(sub.shape[0]) for c in range(sub.shape[1]) if not _is_number(sub[r, c])
            )
        width = len(template)
        index = self._block_start + int(row) * width + cols[int(col)]
        expected = "an integer" if integer else "a finite number"
        tok = self.toks[index]
        why = (
            ""
            if _is_number(tok) or tok.lower().lstrip("+-") in ("inf", "nan", "infinity")
            else ", which is not a number"
        )
        raise self.error(index, f"expected {expected} in {what}, found '{tok}'{why}")


def _parses_as_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _is_number(token: str) -> bool:
    try:
        return bool(np.isfinite(float(token)))
    except ValueError:
        return False


# ---------------------------------------------------------------------------
# data
# ---------------------------------------------------------------------------
@dataclass
class Md5Mesh:
    """One ``mesh { }`` block, in the file's own frame and units."""

    name: str
    shader: str
    uvs: np.ndarray  # (V, 2) float64
    weight_start: np.ndarray  # (V,) int64
    weight_count: np.ndarray  # (V,) int64
    triangles: np.ndarray  # (T, 3) int64, as written
    weight_joint: np.ndarray  # (W,) int64
    weight_bias: np.ndarray  # (W,) float64 (renormalized per vertex where needed)
    weight_pos: np.ndarray  # (W, 3) float64, in the joint's frame

    @property
    def num_verts(self) -> int:
        return len(self.uvs)


@dataclass
class Md5Model:
    """A parsed ``.md5mesh``: joints in model space and the meshes."""

    path: str
    commandline: str
    joint_names: list[str]
    parents: np.ndarray  # (J,) int64, -1 for roots
    joint_pos: np.ndarray  # (J, 3) float64
    joint_quat: np.ndarray  # (J, 4) float64 (x, y, z, w)
    meshes: list[Md5Mesh] = field(default_factory=list)

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)


@dataclass
class Md5Anim:
    """A parsed ``.md5anim``: hierarchy, bounds, baseframe and the raw frames."""

    path: str
    frame_rate: float
    joint_names: list[str]
    parents: np.ndarray  # (J,)
    flags: np.ndarray  # (J,) int64, bits Tx Ty Tz Qx Qy Qz
    start_index: np.ndarray  # (J,)
    bounds: np.ndarray  # (F, 2, 3)
    base_pos: np.ndarray  # (J, 3)
    base_xyz: np.ndarray  # (J, 3) quaternion x, y, z
    frames: np.ndarray  # (F, numAnimatedComponents)

    @property
    def num_frames(self) -> int:
        return len(self.frames)

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    def local_tracks(self) -> tuple[np.ndarray, np.ndarray]:
        """Dense parent-relative tracks: positions (F, J, 3) and quaternions (F, J, 4).

        Flagged components replace the baseframe's, read from startIndex in the order
        Tx Ty Tz Qx Qy Qz; the rest come from the baseframe.
        """
        num_frames, joints = self.num_frames, self.num_joints
        comps = np.empty((num_frames, joints, 6), dtype=np.float64)
        comps[:, :, :3] = self.base_pos
        comps[:, :, 3:] = self.base_xyz
        for bit in range(6):
            mask = (self.flags >> bit) & 1 == 1
            if not mask.any():
                continue
            # the component's offset within the joint's run: flagged bits below it
            below = np.zeros(joints, dtype=np.int64)
            for lower in range(bit):
                below += (self.flags >> lower) & 1
            src = (self.start_index + below)[mask]
            comps[:, mask, bit] = self.frames[:, src]
        return comps[:, :, :3].copy(), w_from_xyz(comps[:, :, 3:])


# ---------------------------------------------------------------------------
# parsing
# ---------------------------------------------------------------------------
def _read_text(path: str | os.PathLike[str]) -> str:
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise SourceError(path, None, exc.strerror or str(exc)) from None
    if b"\0" in raw[:4096]:
        raise SourceError(path, None, "binary data, not an MD5 text file")
    return raw.decode("utf-8", errors="replace")


def _header(tokens: _Tokens) -> None:
    tokens.expect("MD5Version")
    index = tokens.pos
    version = tokens.integer("MD5Version")
    if version != 10:
        raise tokens.error(index, f"MD5Version {version} is not supported (only 10)")


def _check_parents(tokens: _Tokens, parents: np.ndarray, first_index: int, width: int) -> None:
    bad = np.flatnonzero((parents < -1) | (parents >= np.arange(len(parents))))
    if bad.size:
        j = int(bad[0])
        raise tokens.error(
            first_index + j * width + 1, f"joint {j}: parent {int(parents[j])} must be -1 or an earlier joint"
        )


def parse_md5mesh(path: str | os.PathLike[str], text: str | None = None, warn: WarnFn = _no_warn) -> Md5Model:
    """Parse and validate an ``.md5mesh`` file; raises SourceError (path:line)."""
    path = str(path)
    tokens = _Tokens(path, _read_text(path) if text is None else text)
    _header(tokens)
    commandline = ""
    num_joints = num_meshes = None
    model: Md5Model | None = None
    meshes: list[Md5Mesh] = []
    while not tokens.at_end():
        index = tokens.pos
        key = tokens.next("a keyword")
        if key == "commandline":
            commandline = tokens.string("commandline")
        elif key == "numJoints":
            num_joints = tokens.count("numJoints", 10)
            if num_joints == 0:
                raise tokens.error(index, "numJoints is 0: a model needs at least one joint")
        elif key == "numMeshes":
            num_meshes = tokens.count("numMeshes", 3)
        elif key == "joints":
            if num_joints is None:
                raise tokens.error(index, "joints block before numJoints")
            if model is not None:
                raise tokens.error(index, "a second joints block")
            model = _joints_block(tokens, num_joints, path, commandline)
        elif key == "mesh":
            if model is None:
                raise tokens.error(index, "mesh block before the joints block")
            meshes.append(_mesh_block(tokens, index, len(meshes), model.num_joints, warn))
            if num_meshes is not None and len(meshes) > num_meshes:
                raise tokens.error(index, f"more mesh blocks than numMeshes {num_meshes}")
        else:
            raise tokens.error(index, f"unknown keyword '{key}'")
    end = len(tokens.toks)
    if num_joints is None:
        raise tokens.error(end, "missing numJoints")
    if model is None:
        raise tokens.error(end, "missing joints block")
    if num_meshes is None:
        raise tokens.error(end, "missing numMeshes")
    if len(meshes) != num_meshes:
        raise tokens.error(end, f"numMeshes is {num_meshes} but the file has {len(meshes)} mesh blocks")
    model.commandline = commandline
    model.meshes = meshes
    return model


def _joints_block(tokens: _Tokens, count: int, path: str, commandline: str) -> Md5Model:
    tokens.expect("{")
    template = "si(fff)(fff)"
    first = tokens.pos
    block = tokens.records(count, template, "joints")
    parents = tokens.numbers(block, template, "joints", integer=True)[:, 0]
    values = tokens.numbers(block, template, "joints")
    close = tokens.pos
    tok = tokens.next("'}'")
    if tok != "}":
        what = "more joints than numJoints" if tok.startswith('"') else f"expected '}}', found '{tok}'"
        raise tokens.error(close, what)
    _check_parents(tokens, parents, first, len(template))
    names = [str(t)[1:-1] for t in block[:, 0]]
    return Md5Model(
        path=path,
        commandline=commandline,
        joint_names=names,
        parents=parents,
        joint_pos=values[:, :3],
        joint_quat=w_from_xyz(values[:, 3:6]),
    )


def _mesh_block(tokens: _Tokens, mesh_index: int, ordinal: int, num_joints: int, warn: WarnFn) -> Md5Mesh:
    tokens.expect("{")
    shader = ""
    name = ""
    uvs = weight_start = weight_count = tris = None
    wj = wb = wp = None
    num_verts_index = num_weights_index = mesh_index
    while True:
        index = tokens.pos
        key = tokens.next("'}' closing the mesh block")
        if key == "}":
            break
        if key == "shader":
            shader = tokens.string("shader")
        elif key == "name":
            name = tokens.string("name")
        elif key == "numverts":
            num_verts_index = index
            n = tokens.count("numverts", 8)
            template = "ki(ff)ii"
            block = tokens.records(n, template, "vert")
            ints = tokens.numbers(block, template, "vert", integer=True)
            floats = tokens.numbers(block, template, "vert")
            _check_sequence(tokens, ints[:, 0], "vert", len(template))
            uvs = floats
            weight_start, weight_count = ints[:, 1], ints[:, 2]
            _check_no_more(tokens, "vert", "numverts", n)
        elif key == "numtris":
            n = tokens.count("numtris", 5)
            template = "kiiii"
            block = tokens.records(n, template, "tri")
            ints = tokens.numbers(block, template, "tri", integer=True)
            _check_sequence(tokens, ints[:, 0], "tri", len(template))
            tris = ints[:, 1:4]
            tri_first = tokens.pos - n * len(template)
            _check_no_more(tokens, "tri", "numtris", n)
        elif key == "numweights":
            num_weights_index = index
            n = tokens.count("numweights", 9)
            template = "kiif(fff)"
            block = tokens.records(n, template, "weight")
            ints = tokens.numbers(block, template, "weight", integer=True)
            floats = tokens.numbers(block, template, "weight")
            _check_sequence(tokens, ints[:, 0], "weight", len(template))
            wj, wb, wp = ints[:, 1], floats[:, 0].copy(), floats[:, 1:4]
            weight_first = tokens.pos - n * len(template)
            bad = np.flatnonzero((wj < 0) | (wj >= num_joints))
            if bad.size:
                w = int(bad[0])
                raise tokens.error(
                    weight_first + w * len(template) + 2,
                    f"weight {w}: joint {int(wj[w])} out of range (numJoints {num_joints})",
                )
            bad = np.flatnonzero(wb < 0)
            if bad.size:
                w = int(bad[0])
                raise tokens.error(weight_first + w * len(template) + 3, f"weight {w}: negative bias {wb[w]}")
            _check_no_more(tokens, "weight", "numweights", n)
        else:
            raise tokens.error(index, f"unknown keyword '{key}' in mesh block")
    if uvs is None or weight_start is None or weight_count is None:  # numverts sets all three
        raise tokens.error(tokens.pos - 1, "mesh block without numverts")
    if tris is None:
        raise tokens.error(tokens.pos - 1, "mesh block without numtris")
    if wj is None or wb is None or wp is None:  # numweights sets all three
        raise tokens.error(tokens.pos - 1, "mesh block without numweights")
    num_verts, num_weights = len(uvs), len(wj)
    if len(tris):
        bad = np.flatnonzero((tris < 0).any(axis=1) | (tris >= num_verts).any(axis=1))
        if bad.size:
            t = int(bad[0])
            raise tokens.error(tri_first + t * 5 + 2, f"tri {t}: vertex index out of range (numverts {num_verts})")
    if num_verts:
        bad = np.flatnonzero((weight_count < 1) | (weight_start < 0) | (weight_start + weight_count > num_weights))
        if bad.size:
            v = int(bad[0])
            raise SourceError(
                tokens.path,
                tokens.line_of(num_verts_index) + 1 + v,
                f"vert {v}: weights {int(weight_start[v])}..+{int(weight_count[v])} "
                f"out of range (numweights {num_weights})",
            )
        sums = _range_sums(wb, weight_start, weight_count)
        zero = np.flatnonzero(sums <= 0)
        if zero.size:
            v = int(zero[0])
            raise SourceError(
                tokens.path, tokens.line_of(num_verts_index) + 1 + v, f"vert {v}: its weights' biases sum to 0"
            )
        off = np.flatnonzero(np.abs(sums - 1.0) > BIAS_TOLERANCE)
        if off.size:
            warn(
                tokens.path,
                tokens.line_of(num_weights_index),
                f"mesh {ordinal}: {off.size} vertices have biases that do not sum to 1 "
                f"(e.g. vert {int(off[0])}: {sums[off[0]]:.6f}); renormalized",
            )
            vertex_of_weight = _vertex_of_weight(weight_start, weight_count, num_weights)
            covered = vertex_of_weight >= 0
            wb[covered] = wb[covered] / sums[vertex_of_weight[covered]]
    return Md5Mesh(
        name=name or _mesh_name(shader, ordinal),
        shader=shader,
        uvs=uvs,
        weight_start=weight_start,
        weight_count=weight_count,
        triangles=tris,
        weight_joint=wj,
        weight_bias=wb,
        weight_pos=wp,
    )


def _mesh_name(shader: str, ordinal: int) -> str:
    stem = shader.replace("\\", "/").rstrip("/").rsplit("/", 1)[-1]
    stem = re.sub(r"\.(png|tga|jpe?g|dds)$", "", stem, flags=re.IGNORECASE)
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", stem).strip("_")
    return stem or f"mesh{ordinal}"


def _range_sums(values: np.ndarray, start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Sum of values[start[i]:start[i]+count[i]] for each i (ranges may overlap)."""
    csum = np.concatenate([[0.0], np.cumsum(values, dtype=np.float64)])
    return csum[start + count] - csum[start]


def _vertex_of_weight(start: np.ndarray, count: np.ndarray, num_weights: int) -> np.ndarray:
    owner = np.full(num_weights, -1, dtype=np.int64)
    for v in np.argsort(start, kind="stable"):  # only on the rare renormalize path
        owner[start[v] : start[v] + count[v]] = v
    return owner


def _check_sequence(tokens: _Tokens, indices: np.ndarray, what: str, width: int) -> None:
    bad = np.flatnonzero(indices != np.arange(len(indices)))
    if bad.size:
        r = int(bad[0])
        first = tokens.pos - len(indices) * width
        raise tokens.error(first + r * width + 1, f"{what} index {int(indices[r])} out of order (expected {r})")


def _check_no_more(tokens: _Tokens, keyword: str, count_name: str, count: int) -> None:
    if tokens.peek() == keyword:
        raise tokens.error(tokens.pos, f"more {keyword} lines than {count_name} {count}")


def parse_md5anim(path: str | os.PathLike[str], text: str | None = None, warn: WarnFn = _no_warn) -> Md5Anim:
    """Parse and validate an ``.md5anim`` file; raises SourceError (path:line)."""
    path = str(path)
    tokens = _Tokens(path, _read_text(path) if text is None else text)
    _header(tokens)
    counts: dict[str, int] = {}
    count_at: dict[str, int] = {}
    frame_rate = None
    hierarchy = bounds = base = None
    frames: np.ndarray | None = None
    frame_seen: np.ndarray | None = None
    while not tokens.at_end():
        index = tokens.pos
        key = tokens.next("a keyword")
        if key == "commandline":
            tokens.string("commandline")
        elif key in ("numFrames", "numJoints", "numAnimatedComponents"):
            per = {"numFrames": 3, "numJoints": 4, "numAnimatedComponents": 0}[key]
            counts[key] = tokens.count(key, per)
            count_at[key] = index
            if key == "numFrames" and counts[key] == 0:
                raise tokens.error(index, "numFrames is 0: an animation needs a frame")
        elif key == "frameRate":
            frame_rate = tokens.number("frameRate")
            if frame_rate <= 0:
                raise tokens.error(index + 1, f"frameRate {frame_rate:g} must be positive")
        elif key == "hierarchy":
            _need(tokens, counts, index, "numJoints", "hierarchy")
            _need(tokens, counts, index, "numAnimatedComponents", "hierarchy")
            hierarchy = _hierarchy_block(tokens, counts["numJoints"])
            _check_components(tokens, hierarchy, counts["numAnimatedComponents"], count_at["numAnimatedComponents"])
        elif key == "bounds":
            _need(tokens, counts, index, "numFrames", "bounds")
            tokens.expect("{")
            template = "(fff)(fff)"
            block = tokens.records(counts["numFrames"], template, "bounds")
            bounds = tokens.numbers(block, template, "bounds").reshape(-1, 2, 3)
            tokens.expect("}")
        elif key == "baseframe":
            _need(tokens, counts, index, "numJoints", "baseframe")
            tokens.expect("{")
            template = "(fff)(fff)"
            block = tokens.records(counts["numJoints"], template, "baseframe")
            base = tokens.numbers(block, template, "baseframe")
            tokens.expect("}")
        elif key == "frame":
            _need(tokens, counts, index, "numFrames", "frame")
            _need(tokens, counts, index, "numAnimatedComponents", "frame")
            num_frames, comps = counts["numFrames"], counts["numAnimatedComponents"]
            if frames is None:
                frames = np.zeros((num_frames, comps))
                frame_seen = np.zeros(num_frames, dtype=bool)
            assert frame_seen is not None  # made with frames
            tokens.pos = index
            _frame_blocks(tokens, frames, frame_seen)
        else:
            raise tokens.error(index, f"unknown keyword '{key}'")
    end = len(tokens.toks)
    for key in ("numFrames", "numJoints", "numAnimatedComponents"):
        if key not in counts:
            raise tokens.error(end, f"missing {key}")
    if frame_rate is None:
        raise tokens.error(end, "missing frameRate")
    for name, found in (("hierarchy", hierarchy), ("bounds", bounds), ("baseframe", base)):
        if found is None:
            raise tokens.error(end, f"missing {name} block")
    assert hierarchy is not None and bounds is not None and base is not None  # each checked just above
    if frames is None or frame_seen is None or not frame_seen.all():
        missing = 0 if frames is None or frame_seen is None else int(np.flatnonzero(~frame_seen)[0])
        raise tokens.error(end, f"frame {missing} is missing (numFrames {counts['numFrames']})")
    names, parents, flags, start, first = hierarchy
    return Md5Anim(
        path=path,
        frame_rate=float(frame_rate),
        joint_names=names,
        parents=parents,
        flags=flags,
        start_index=start,
        bounds=bounds,
        base_pos=base[:, :3],
        base_xyz=base[:, 3:6],
        frames=frames,
    )


def _check_components(tokens: _Tokens, hierarchy, comps: int, comps_index: int) -> None:
    """Each flagged joint's components fit, and the flags account for every component."""
    names, parents, flags, start, first = hierarchy
    popcount = np.zeros(len(flags), dtype=np.int64)
    for bit in range(6):
        popcount += (flags >> bit) & 1
    over = np.flatnonzero((flags != 0) & ((start < 0) | (start + popcount > comps)))
    if over.size:
        j = int(over[0])
        raise tokens.error(
            first + j * 4 + 3,
            f"joint {j}: startIndex {int(start[j])} + {int(popcount[j])} components "
            f"runs past numAnimatedComponents {comps}",
        )
    if int(popcount.sum()) != comps:
        raise tokens.error(
            comps_index,
            f"numAnimatedComponents is {comps} but the hierarchy flags animate {int(popcount.sum())} components",
        )


def _need(tokens: _Tokens, counts: dict[str, int], index: int, key: str, block: str) -> None:
    if key not in counts:
        raise tokens.error(index, f"{block} before {key}")


def _hierarchy_block(tokens: _Tokens, count: int):
    tokens.expect("{")
    template = "siii"
    first = tokens.pos
    block = tokens.records(count, template, "hierarchy")
    ints = tokens.numbers(block, template, "hierarchy", integer=True)
    close = tokens.pos
    tok = tokens.next("'}'")
    if tok != "}":
        what = "more joints than numJoints" if tok.startswith('"') else f"expected '}}', found '{tok}'"
        raise tokens.error(close, what)
    parents, flags, start = ints[:, 0], ints[:, 1], ints[:, 2]
    _check_parents(tokens, parents, first, 4)
    bad = np.flatnonzero((flags < 0) | (flags > MAX_FLAGS))
    if bad.size:
        j = int(bad[0])
        raise tokens.error(first + j * 4 + 2, f"joint {j}: flags {int(flags[j])} out of range 0..63")
    names = [str(t)[1:-1] for t in block[:, 0]]
    return names, parents, flags, start, first


def _frame_blocks(tokens: _Tokens, frames: np.ndarray, seen: np.ndarray) -> None:
    """Read ``frame i { ... }`` blocks: all remaining ones at once when they are regular,
    else one block token by token (which also pinpoints the error)."""
    num_frames, comps = frames.shape
    template = "ki{" + "f" * comps + "}"
    width = len(template)
    remaining = int((~seen).sum())
    end = tokens.pos + remaining * width
    if remaining and end <= len(tokens.toks):
        toks = tokens.toks
        regular = all(
            toks[p] == "frame" and toks[p + 2] == "{" and toks[p + width - 1] == "}"
            for p in range(tokens.pos, end, width)
        )
        if regular:
            first = tokens.pos
            block = tokens.records(remaining, template, "frame")
            indices = tokens.numbers(block, template, "frame", integer=True)[:, 0]
            values = tokens.numbers(block, template, "frame")
            bad = np.flatnonzero((indices < 0) | (indices >= num_frames))
            if bad.size == 0:
                order = np.sort(indices)
                dup = np.flatnonzero(order[1:] == order[:-1])
                if dup.size == 0 and not seen[indices].any():
                    frames[indices] = values
                    seen[indices] = True
                    return
            tokens.pos = first  # irregular indices: report them precisely below
    at = tokens.pos
    tokens.expect("frame")
    at = tokens.pos
    index = tokens.integer("frame index")
    if not 0 <= index < num_frames:
        raise tokens.error(at, f"frame index {index} out of range (numFrames {num_frames})")
    if seen[index]:
        raise tokens.error(at, f"frame {index} appears twice")
    tokens.expect("{")
    values = np.empty(comps)
    for c in range(comps):
        if tokens.peek() == "}":
            raise tokens.error(tokens.pos, f"frame {index} has {c} components, numAnimatedComponents is {comps}")
        values[c] = tokens.number(f"frame {index} component {c}")
    if tokens.next("'}'") != "}":
        raise tokens.error(tokens.pos - 1, f"frame {index} has more than {comps} components")
    frames[index] = values
    seen[index] = True
