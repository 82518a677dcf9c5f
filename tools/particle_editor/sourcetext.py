"""Saving what the artist wrote: edits patched into the effect file's own text.

The editor works on the canonical document (every field filled in, for validation and
the preview), but a file written from it would list every default and reformat the
whole source, so a one-value edit would show in version control as a rewrite. Saving
instead:

1. works out the *authored* document (:func:`authored`): the source as written, with
   only the values that changed replaced, fields the artist never set left out unless
   they now differ from their default, and nothing that equals its default added;
2. patches that into the source text (:func:`patch`): unchanged values keep their exact
   text (layout, number spelling, key order), a changed value replaces just its own
   text, a new field goes next to its neighbours in the schema's order, in the
   object's own layout (one member per line, or flowing on the line).

Numbers are written in their shortest form (``repr`` of the float: 0.3, not
0.30000001192092896) and the key order never changes, so a save with no edits gives the
source back byte for byte and one edit gives a one-line diff. Documents without a
source text (or with one this parser cannot follow) are written fresh by :func:`dumps`,
in the presets' layout and again without defaults.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from difflib import SequenceMatcher
from typing import Any

WIDTH = 120  # lines a patch or a fresh layout keeps within, where it can


class SourceSyntaxError(ValueError):
    """The text is not JSON this module can follow (the caller writes a fresh file)."""


# ----------------------------------------------------------------------------- spans


@dataclass
class Node:
    """One JSON value and where its text lies (``text[start:end]``)."""

    kind: str  # "object", "array" or "scalar"
    start: int
    end: int
    value: Any
    keys: list[str] = field(default_factory=list)  # object: member keys in order
    key_starts: list[int] = field(default_factory=list)  # object: where each "key" starts
    children: list[Node] = field(default_factory=list)  # object: member values; array: items


_NUMBER = re.compile(r"-?(?:0|[1-9]\d*)(?:\.\d+)?(?:[eE][-+]?\d+)?")
_SPACE = re.compile(r"[ \t\n\r]*")
_STRING = json.JSONDecoder()  # raw_decode at a '"': the string and where it ends


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text

    def skip(self, i: int) -> int:
        m = _SPACE.match(self.text, i)
        return m.end() if m else i  # the pattern matches empty: always a match

    def value(self, i: int) -> Node:
        i = self.skip(i)
        if i >= len(self.text):
            raise SourceSyntaxError("unexpected end of text")
        c = self.text[i]
        if c == "{":
            return self.object(i)
        if c == "[":
            return self.array(i)
        if c == '"':
            s, end = self.string(i)
            return Node("scalar", i, end, s)
        for word, val in (("true", True), ("false", False), ("null", None)):
            if self.text.startswith(word, i):
                return Node("scalar", i, i + len(word), val)
        m = _NUMBER.match(self.text, i)
        if not m:
            raise SourceSyntaxError(f"unexpected {c!r} at offset {i}")
        token = m.group()
        number = float(token) if any(ch in token for ch in ".eE") else int(token)
        return Node("scalar", i, m.end(), number)

    def string(self, i: int) -> tuple[str, int]:
        """The JSON string starting at ``i`` (its opening quote) and the offset after it."""
        try:
            s, end = _STRING.raw_decode(self.text, i)
        except json.JSONDecodeError as exc:
            raise SourceSyntaxError(f"{exc.msg} at offset {exc.pos}") from None
        return str(s), end

    def object(self, i: int) -> Node:
        node = Node("object", i, i, {})
        i = self.skip(i + 1)
        if self.text.startswith("}", i):
            node.end = i + 1
            return node
        while True:
            i = self.skip(i)
            if not self.text.startswith('"', i):
                raise SourceSyntaxError(f"expected a key at offset {i}")
            key, after = self.string(i)
            if key in node.value:
                raise SourceSyntaxError(f"duplicate key {key!r}")
            colon = self.skip(after)
            if not self.text.startswith(":", colon):
                raise SourceSyntaxError(f"expected ':' at offset {colon}")
            child = self.value(colon + 1)
            node.keys.append(key)
            node.key_starts.append(i)
            node.children.append(child)
            node.value[key] = child.value
            i = self.skip(child.end)
            if self.text.startswith(",", i):
                i += 1
                continue
            if self.text.startswith("}", i):
                node.end = i + 1
                return node
            raise SourceSyntaxError(f"expected ',' or '}}' at offset {i}")

    def array(self, i: int) -> Node:
        node = Node("array", i, i, [])
        i = self.skip(i + 1)
        if self.text.startswith("]", i):
            node.end = i + 1
            return node
        while True:
            child = self.value(i)
            node.children.append(child)
            node.value.append(child.value)
            i = self.skip(child.end)
            if self.text.startswith(",", i):
                i += 1
                continue
            if self.text.startswith("]", i):
                node.end = i + 1
                return node
            raise SourceSyntaxError(f"expected ',' or ']' at offset {i}")


def parse(text: str) -> Node:
    """The span tree of a JSON text (raises :class:`SourceSyntaxError`)."""
    parser = _Parser(text)
    root = parser.value(0)
    if parser.skip(root.end) != len(text):
        raise SourceSyntaxError("text after the document")
    return root


# ----------------------------------------------------------------------------- values


def same(a: Any, b: Any) -> bool:
    """Equal as JSON values (1 == 1.0, but True is not 1)."""
    if isinstance(a, bool) or isinstance(b, bool):
        return type(a) is type(b) and a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


@dataclass(frozen=True)
class ListOf:
    """The defaults of a list's elements (``element`` None: nothing is a default)."""

    element: Any = None


REQUIRED = frozenset({"version", "emitters", "trigger", "emitter"})  # written even when empty or default


def is_default(value: Any, default: Any) -> bool:
    """Whether a file may leave ``value`` out (an empty list is a :class:`ListOf`'s default)."""
    if isinstance(default, ListOf):
        return value == []
    return default is not None and same(value, default)


def compact(value: Any) -> Any:
    """A canonical value in its shortest spelling: a one-key curve is its number."""
    if (
        isinstance(value, list)
        and len(value) == 1
        and isinstance(value[0], list)
        and len(value[0]) == 2
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value[0])
    ):
        return value[0][1]
    return value


def fresh(value: Any, default: Any) -> Any:
    """``value`` (canonical) without what equals ``default``: what a new file says."""
    if isinstance(value, dict):
        out = {}
        for key, v in value.items():
            d = default.get(key) if isinstance(default, dict) else None
            if v is None or (key not in REQUIRED and is_default(v, d)):
                continue
            written = fresh(v, d)
            if written == {} and key not in REQUIRED:
                continue
            out[key] = written
        return out
    if isinstance(value, list):
        element = default.element if isinstance(default, ListOf) else None
        return compact([fresh(v, element) for v in value])
    return value


def _merged_order(src_keys: list[str], canonical_keys: list[str], added: set[str]) -> list[str]:
    """The source's keys in their order, each added key right after the last key that
    comes before it in the canonical order (so new fields sit where the schema lists them)."""
    order = list(src_keys)
    for key in canonical_keys:
        if key not in added:
            continue
        rank = canonical_keys.index(key)
        at = 0
        for i, existing in enumerate(order):
            if existing in canonical_keys and canonical_keys.index(existing) < rank:
                at = i + 1
        order.insert(at, key)
    return order


def _element_key(value: Any) -> str:
    return json.dumps(value, sort_keys=True)


def _leaves(value: Any, prefix: str = "") -> dict[str, Any]:
    """Every scalar of a value by its path (``a.b.0``)."""
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for key, v in value.items():
            out.update(_leaves(v, f"{prefix}.{key}"))
        return out
    if isinstance(value, list):
        out = {}
        for i, v in enumerate(value):
            out.update(_leaves(v, f"{prefix}.{i}"))
        return out
    return {prefix: value}


def _most_like(candidates: list[Any], value: Any, least: float = 0.6) -> int | None:
    """The index of the candidate most like ``value`` (a duplicated or moved element's
    original), or None when none shares at least ``least`` of its values. Compare
    written (sparse) forms: two canonical emitters share every default."""
    if not isinstance(value, (dict, list)):
        return None
    mine = _leaves(value)
    best, best_score = None, least
    for i, candidate in enumerate(candidates):
        if type(candidate) is not type(value):
            continue
        theirs = _leaves(candidate)
        shared = sum(1 for k, v in mine.items() if k in theirs and same(v, theirs[k]))
        score = 2 * shared / max(1, len(mine) + len(theirs))
        if score >= best_score:
            best, best_score = i, score
    return best


def authored(src: Any, old: Any, new: Any, default: Any) -> Any:
    """What the file should say now.

    ``src``: the source document as written; ``old``: its canonical form; ``new``: the
    canonical document now; ``default``: the canonical defaults (dicts of defaults,
    :class:`ListOf` for lists, None where nothing is a default)."""
    if same(old, new):
        return src
    if isinstance(new, dict) and isinstance(old, dict) and isinstance(src, dict):
        written: dict[str, Any] = {}
        added: set[str] = set()
        for key, value in new.items():
            d = default.get(key) if isinstance(default, dict) else None
            if key in src:
                if value is not None:
                    written[key] = authored(src[key], old.get(key), value, d)
            elif value is not None and (key in REQUIRED or not is_default(value, d)) and not same(value, old.get(key)):
                piece = fresh(value, d)
                if piece != {} or key in REQUIRED:
                    written[key] = piece
                    added.add(key)
        order = _merged_order([k for k in src if k in written], list(new), added)
        return {key: written[key] for key in order}
    if isinstance(new, list) and isinstance(old, list) and isinstance(src, list) and len(src) == len(old):
        element = default.element if isinstance(default, ListOf) else None
        out: list[Any] = []
        matcher = SequenceMatcher(None, [_element_key(x) for x in old], [_element_key(x) for x in new], autojunk=False)
        for op, i1, i2, j1, j2 in matcher.get_opcodes():
            if op == "equal":
                out.extend(src[i1:i2])
            elif op == "replace" and i2 - i1 == j2 - j1:
                out.extend(
                    authored(src[i], old[i], new[j], element) for i, j in zip(range(i1, i2), range(j1, j2), strict=True)
                )
            elif op in ("replace", "insert"):
                sparse = [fresh(x, element) for x in old]
                for j in range(j1, j2):  # a moved or duplicated element keeps what its original says
                    like = _most_like(sparse, fresh(new[j], element))
                    out.append(
                        fresh(new[j], element) if like is None else authored(src[like], old[like], new[j], element)
                    )
        return out
    return fresh(new, default)


# ----------------------------------------------------------------------------- writing


def dumps_scalar(value: Any) -> str:
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e16:
        return repr(value)  # 1.0: a float stays a float
    return json.dumps(value, ensure_ascii=False)


def dumps_inline(value: Any) -> str:
    if isinstance(value, dict):
        return (
            "{" + ", ".join(f"{json.dumps(k, ensure_ascii=False)}: {dumps_inline(v)}" for k, v in value.items()) + "}"
        )
    if isinstance(value, list):
        return "[" + ", ".join(dumps_inline(v) for v in value) + "]"
    return dumps_scalar(value)


_STRUCTURE = frozenset(
    {"emitters", "emission", "shape", "start", "forces", "over_lifetime", "flipbook", "render", "collision", "emitter"}
)


def _must_break(value: Any) -> bool:
    """The effect, its emitters and sub-emitter entries take one member per line."""
    if isinstance(value, dict):
        return bool(_STRUCTURE & value.keys())
    if isinstance(value, list):
        return any(_must_break(v) for v in value)
    return False


def dumps(value: Any, indent: str = "", column: int = 0) -> str:
    """A value laid out as the presets are: inline when it fits, else one member per line."""
    inline = dumps_inline(value)
    if not isinstance(value, (dict, list)) or not value or (not _must_break(value) and column + len(inline) <= WIDTH):
        return inline
    inner = indent + "  "
    if isinstance(value, dict):
        lines = []
        for key, v in value.items():
            head = f"{json.dumps(key, ensure_ascii=False)}: "
            lines.append(inner + head + dumps(v, inner, len(inner) + len(head)))
        return "{\n" + ",\n".join(lines) + "\n" + indent + "}"
    return "[\n" + ",\n".join(inner + dumps(v, inner, len(inner)) for v in value) + "\n" + indent + "]"


def _number_text(old_text: str, value: Any) -> str:
    """A changed number, spelt like the one it replaces where that loses nothing
    (an integer literal stays one when the new value is whole)."""
    if (
        isinstance(value, float)
        and value.is_integer()
        and abs(value) < 1e16
        and not any(ch in old_text for ch in ".eE")
    ):
        return str(int(value))
    return dumps_scalar(value)


class _Patcher:
    def __init__(self, text: str) -> None:
        self.text = text
        self.edits: list[tuple[int, int, str]] = []

    # layout helpers
    def line_start(self, i: int) -> int:
        return self.text.rfind("\n", 0, i) + 1

    def column(self, i: int) -> int:
        return i - self.line_start(i)

    def indent_at(self, i: int) -> str:
        """The whitespace before ``i`` on its line (``i`` starts the line's text)."""
        return self.text[self.line_start(i) : i]

    def line_indent(self, i: int) -> str:
        """The leading whitespace of the line holding ``i``."""
        start = self.line_start(i)
        m = _SPACE.match(self.text, start)
        return m.group().split("\n")[0] if m else ""

    def line_end(self, i: int) -> int:
        end = self.text.find("\n", i)
        return len(self.text) if end < 0 else end

    def starts_line(self, i: int) -> bool:
        return not self.text[self.line_start(i) : i].strip()

    def vertical(self, starts: list[int]) -> bool:
        """Each element on a line of its own, the first perhaps right after the opening
        bracket (else they flow along the lines)."""
        if len(starts) == 1:
            return self.starts_line(starts[0])
        return all(self.starts_line(s) for s in starts[1:])

    def replace(self, node: Node, value: Any) -> None:
        if node.kind == "scalar" and isinstance(value, (int, float)) and not isinstance(value, bool):
            text = _number_text(self.text[node.start : node.end], value)
        else:
            text = dumps(value, self.line_indent(node.start), self.column(node.start))
        self.edits.append((node.start, node.end, text))

    def like(self, siblings: list[Node], value: Any, indent: str, column: int) -> str:
        """The text of a new element: a sibling's text patched to say ``value`` when one is
        much alike (a duplicate or a moved element keeps its layout), else a fresh layout."""
        like = _most_like([s.value for s in siblings], value)
        if like is None:
            return dumps(value, indent, column)
        node = siblings[like]
        sub = _Patcher(self.text)
        sub.diff(node, value)
        text = self.text[node.start : node.end]
        for start, end, piece in sorted(sub.edits, key=lambda e: (e[0], e[1]), reverse=True):
            text = text[: start - node.start] + piece + text[end - node.start :]
        return text

    def _insert(
        self, starts: list[int], ends: list[int], index: int, piece: str, value: Any, siblings: list[Node] | None = None
    ) -> None:
        """Insert ``piece`` (a member's key, or nothing for an item) and ``value`` as element
        ``index`` of a container whose elements start at ``starts``."""
        if self.vertical(starts):
            indent = self.indent_at(starts[-1]) if len(starts) > 1 or self.starts_line(starts[0]) else ""
            column = len(indent) + len(piece)
            text = piece + (self.like(siblings, value, indent, column) if siblings else dumps(value, indent, column))
            if index < len(starts):
                self.edits.append((starts[index], starts[index], text + ",\n" + indent))
            else:
                self.edits.append((ends[-1], ends[-1], ",\n" + indent + text))
            return
        align = self.column(starts[0])
        text = piece + dumps(value, " " * align, align + len(piece))
        if index < len(starts):
            self.edits.append((starts[index], starts[index], text + ", "))
            return
        end = ends[-1]
        if self.column(self.line_end(end)) + 2 + len(text) > WIDTH and "\n" not in text:
            self.edits.append((end, end, ",\n" + " " * align + text))  # wrap as the source does
        else:
            self.edits.append((end, end, ", " + text))

    def _remove(self, starts: list[int], ends: list[int], index: int) -> None:
        if index + 1 < len(starts):
            self.edits.append((starts[index], starts[index + 1], ""))
        elif index > 0:
            self.edits.append((ends[index - 1], ends[index], ""))
        else:
            self.edits.append((starts[index], ends[index], ""))

    def diff(self, node: Node, value: Any) -> None:
        if same(node.value, value):
            return
        if node.kind == "object" and isinstance(value, dict) and node.keys:
            self.diff_object(node, value)
        elif node.kind == "array" and isinstance(value, list) and node.children:
            self.diff_array(node, value)
        else:
            self.replace(node, value)

    def diff_object(self, node: Node, value: dict) -> None:
        starts, ends = node.key_starts, [c.end for c in node.children]
        for i, key in enumerate(node.keys):
            if key not in value:
                self._remove(starts, ends, i)
        kept = [k for k in node.keys if k in value]
        if not kept:
            self.replace(node, value)
            return
        for key, child in zip(node.keys, node.children, strict=True):
            if key in value:
                self.diff(child, value[key])
        # new keys: before the next kept key that follows them in ``value``'s order
        order = list(value)
        for key in order:
            if key in node.keys:
                continue
            later = [k for k in order[order.index(key) + 1 :] if k in kept]
            index = node.keys.index(later[0]) if later else len(node.keys)
            self._insert(starts, ends, index, f"{json.dumps(key, ensure_ascii=False)}: ", value[key])

    def diff_array(self, node: Node, value: list) -> None:
        starts, ends = [c.start for c in node.children], [c.end for c in node.children]
        old = node.value
        if all(not isinstance(x, (dict, list)) for x in old + value) and len(old) != len(value):
            self.replace(node, value)
            return
        matcher = SequenceMatcher(
            None, [_element_key(x) for x in old], [_element_key(x) for x in value], autojunk=False
        )
        opcodes = matcher.get_opcodes()
        if not any(op == "equal" for op, *_ in opcodes) and len(old) != len(value):
            self.replace(node, value)
            return
        for op, i1, i2, j1, j2 in opcodes:
            if op == "equal":
                continue
            if op == "replace" and i2 - i1 == j2 - j1:
                for i, j in zip(range(i1, i2), range(j1, j2), strict=True):
                    self.diff(node.children[i], value[j])
                continue
            for i in range(i1, i2):
                self._remove(starts, ends, i)
            for j in range(j1, j2):
                self._insert(starts, ends, i2 if i2 > i1 else i1, "", value[j], node.children)

    def result(self) -> str:
        text = self.text
        for start, end, piece in sorted(self.edits, key=lambda e: (e[0], e[1]), reverse=True):
            text = text[:start] + piece + text[end:]
        return text


def patch(text: str, root: Node, value: Any) -> str:
    """``text`` (whose span tree is ``root``) changed to say ``value``, touching only what differs."""
    patcher = _Patcher(text)
    patcher.diff(root, value)
    return patcher.result()
