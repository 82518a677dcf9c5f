"""What a build remembers between runs (``OUT/.sweetwater-cache.json``), read as untrusted.

The state file is checked like a pack: it is read through ``game.assets.jsontext`` (no
deep nesting, no huge numbers), its schema and every type are checked, and every output
it names must be a pack name relative to OUT. Anything wrong makes the whole file
void: the build then rebuilds everything and removes nothing, because a damaged
record of what the build made is no licence to delete.

Stat-based fast paths, with the content hash as the truth (Git's index, Bazel's
output check): an input's content hash is reused while its (size, mtime, inode,
ctime) stay the same, and an output is trusted while its own stat matches the one
recorded when it was written; when a stat differs the file is hashed again
(xxh3-128) and compared. An entry whose times fall within :data:`RACY_NS` before the
state file was written is always hashed again: a write in the same clock tick as the
build's could otherwise go unseen (Git's "racily clean" entries).
"""

from __future__ import annotations

import hashlib
import os
import re
import stat as stat_module
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import xxhash

from game.assets.fileio import read_at_most
from game.assets.jsontext import JsonProblem, parse_json
from game.assets.limits import MAX_STATE_BYTES  # the one table of limits (docs/limits.md)
from tools.asset_compiler.outroot import name_problem

CACHE_NAME = ".sweetwater-cache.json"
STATE_VERSION = 2
RACY_NS = 1_000_000_000  # file times this close to the state's own write are not trusted by stat
_HEX = frozenset("0123456789abcdef")
# stat_key() as text: nanosecond times have 19 digits, more than the JSON reader takes as integers
_STAT = re.compile(r"[0-9]{1,20}(?:-[0-9]{1,20}){2,3}")


class StateProblem(ValueError):
    """Why a state file is void (one phrase)."""


@dataclass
class BuildState:
    """The previous build's record: outputs by pack name, input hashes, remembered scans."""

    outputs: dict[str, dict[str, Any]] = field(default_factory=dict)
    files: dict[str, list] = field(default_factory=dict)  # absolute path -> [stat_key, sha256]
    scans: dict[str, list] = field(default_factory=dict)  # "scan:absolute path" -> [stat_key, value]
    compiler: str = ""
    trusted_before_ns: int = 0  # entries with times from here on are hashed again
    problem: str = ""  # why the file on disk was void ("" when it was good or absent)


def load_state(out_root: str | os.PathLike[str], compiler: str) -> BuildState:
    """The state in ``out_root``; an empty one (with ``problem`` set) when it is damaged."""
    path = Path(out_root) / CACHE_NAME
    try:
        st = os.stat(path)
        if st.st_size > MAX_STATE_BYTES:
            raise StateProblem(f"{st.st_size} bytes, over the limit of {MAX_STATE_BYTES >> 20} MiB")
        with open(path, "rb") as handle:
            raw = read_at_most(handle, st.st_size, MAX_STATE_BYTES)
    except FileNotFoundError:
        return BuildState(compiler=compiler)
    except OSError as exc:
        return BuildState(compiler=compiler, problem=f"{path}: unreadable ({exc.strerror or exc})")
    except StateProblem as exc:
        return BuildState(compiler=compiler, problem=f"{path}: {exc}")
    try:
        state = parse_state(raw)
    except StateProblem as exc:
        return BuildState(compiler=compiler, problem=f"{path}: {exc}")
    state.trusted_before_ns = st.st_mtime_ns - RACY_NS
    if state.compiler != compiler:  # another compiler's scans and hashes may not hold for this one
        state.files, state.scans = {}, {}
    state.compiler = compiler
    return state


def parse_state(raw: bytes) -> BuildState:
    """Check a state file's bytes field by field; StateProblem for anything unexpected."""
    try:
        data = parse_json(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise StateProblem("not UTF-8") from None
    except JsonProblem as exc:
        raise StateProblem(f"not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise StateProblem("not a JSON object")
    version = data.get("version", 1)
    if version not in (1, STATE_VERSION):
        raise StateProblem(f"state version {version!r}, this build reads {STATE_VERSION}")
    unknown = set(data) - {"version", "compiler", "outputs", "files", "scans"}
    if unknown:
        raise StateProblem(f"unknown field {sorted(unknown)[0]!r}")
    outputs = _dict(data.get("outputs", {}), "outputs")
    for name, entry in outputs.items():
        _check_output(name, entry)
    if version == 1:  # the old format's outputs still say what a build made; its hashes are not kept
        return BuildState(outputs=outputs)
    compiler = data.get("compiler", "")
    if not isinstance(compiler, str):
        raise StateProblem("compiler: not a string")
    files = _dict(data.get("files", {}), "files")
    for name, entry in files.items():
        if not (isinstance(entry, list) and len(entry) == 2 and _is_stat(entry[0], 4) and _is_hex(entry[1], 64)):
            raise StateProblem(f"files[{name!r}]: not [stat, sha256]")
    scans = _dict(data.get("scans", {}), "scans")
    for name, entry in scans.items():
        if not (isinstance(entry, list) and len(entry) == 2 and _is_stat(entry[0], 4)):
            raise StateProblem(f"scans[{name!r}]: not [stat, value]")
    return BuildState(outputs=outputs, files=files, scans=scans, compiler=compiler)


def _dict(value: Any, where: str) -> dict:
    if not isinstance(value, dict):
        raise StateProblem(f"{where}: not an object")
    return value


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _is_hex(value: Any, length: int) -> bool:
    return isinstance(value, str) and len(value) == length and _HEX.issuperset(value)


def _is_stat(value: Any, fields: int) -> bool:
    return isinstance(value, str) and _STAT.fullmatch(value) is not None and value.count("-") == fields - 1


def _check_output(name: str, entry: Any) -> None:
    problem = name_problem(name)
    if problem:
        raise StateProblem(f"outputs: {name!r} {problem}")
    if not isinstance(entry, dict):
        raise StateProblem(f"outputs[{name!r}]: not an object")
    if not (entry.get("key") == "" or _is_hex(entry.get("key"), 64)):
        raise StateProblem(f"outputs[{name!r}].key: not a job key")
    if not _is_hex(entry.get("sha256"), 64):
        raise StateProblem(f"outputs[{name!r}].sha256: not a SHA-256")
    if not _is_int(entry.get("size")):
        raise StateProblem(f"outputs[{name!r}].size: not a size")
    if not isinstance(entry.get("kind"), str):
        raise StateProblem(f"outputs[{name!r}].kind: not a string")
    if "xxh3" in entry and not _is_hex(entry["xxh3"], 32):
        raise StateProblem(f"outputs[{name!r}].xxh3: not an XXH3-128")
    if "stat" in entry and not _is_stat(entry["stat"], 3):
        raise StateProblem(f"outputs[{name!r}].stat: not mtime_ns-inode-ctime_ns")


def stat_key(st: os.stat_result) -> str:
    """What says a file is unchanged without reading it: size, mtime, inode, ctime."""
    return f"{st.st_size}-{st.st_mtime_ns}-{st.st_ino}-{st.st_ctime_ns}"


def output_stat(st: os.stat_result) -> str:
    """A pack's recorded stat (its size is recorded beside it): mtime, inode, ctime."""
    return f"{st.st_mtime_ns}-{st.st_ino}-{st.st_ctime_ns}"


class FileHashes:
    """Content hashes of source files, reused while their stat stays the same."""

    def __init__(self, known: dict[str, list], trusted_before_ns: int = 0) -> None:
        self.known = known
        self.trusted_before_ns = trusted_before_ns
        self.seen: dict[str, list] = {}
        self._cwd = os.getcwd()

    def digest(self, path: str | os.PathLike[str]) -> str:
        key = os.path.normpath(os.path.join(self._cwd, path))  # absolute, links not resolved: no syscalls
        entry = self.seen.get(key)
        if entry is not None:
            return entry[1]
        st = os.stat(key)
        now = stat_key(st)
        entry = self.known.get(key)
        if entry and entry[0] == now and max(st.st_mtime_ns, st.st_ctime_ns) < self.trusted_before_ns:
            self.seen[key] = entry
            return entry[1]
        sha = hash_file(key, hashlib.sha256())
        self.seen[key] = [now, sha]
        return sha


def hash_file(path: str | os.PathLike[str], digest: Any) -> str:
    """A file's hex digest, read in blocks (a pack may be large)."""
    with open(path, "rb") as handle:
        while block := handle.read(1 << 20):
            digest.update(block)
    return digest.hexdigest()


def content_hash(data: bytes) -> str:
    """An output's content hash: XXH3-128, cheap enough to check every output that changed."""
    return xxhash.xxh3_128_hexdigest(data)


def output_is_intact(target: Path, entry: dict[str, Any], trusted_before_ns: int) -> tuple[bool, str | None]:
    """Whether the pack on disk is the one the state recorded, and its stat now.

    The stat matching what was recorded (and not racy) is enough; otherwise the file is
    hashed and compared, so a pack corrupted in place at the same size is caught.
    """
    try:
        st = os.lstat(target)
    except OSError:
        return False, None
    if not stat_module.S_ISREG(st.st_mode) or st.st_size != entry.get("size") or "xxh3" not in entry:
        return False, None
    now = output_stat(st)
    if entry.get("stat") == now and max(st.st_mtime_ns, st.st_ctime_ns) < trusted_before_ns:
        return True, now
    try:
        intact = hash_file(target, xxhash.xxh3_128()) == entry["xxh3"]
    except OSError:
        return False, None
    return intact, now


def state_document(
    outputs: dict[str, dict[str, Any]], files: dict[str, list], scans: dict[str, list], compiler: str
) -> dict[str, Any]:
    """The state file's JSON value."""
    return {"version": STATE_VERSION, "compiler": compiler, "outputs": outputs, "files": files, "scans": scans}
