"""Every ``path:line`` of an MD5 error names the offending token's line (issue 11, item 8).

Mutations of every line kind in every real third-party file: a record whose numbers are
garbage, and an animation whose hierarchy disagrees with its mesh.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from game.errors import SourceError
from tools.asset_compiler.model.bake import bake_folder
from tools.asset_compiler.model.md5 import parse_md5anim, parse_md5mesh

REAL = Path(__file__).resolve().parents[4].parent / "shared" / "assets_real"
FILES = sorted(REAL.rglob("*.md5mesh")) + sorted(REAL.rglob("*.md5anim")) if REAL.is_dir() else []
# the first token of each record kind: joints and hierarchy lines start with a quoted name
LINE_KINDS = {".md5mesh": ("vert", "tri", "weight", '"'), ".md5anim": ('"', "(")}
HEAD = re.compile(r'\s*("[^"]*"|\S+)')


def mutations(path: Path):
    lines = path.read_text(errors="replace").splitlines(keepends=True)
    for kind in LINE_KINDS[path.suffix]:
        where = [i for i, line in enumerate(lines) if line.lstrip().startswith(kind)]
        if where:
            i = where[len(where) // 2]
            head = HEAD.match(lines[i]).group(1)
            yield kind, i + 1, "".join([*lines[:i], f"{head} garbage here @@@ ###\n", *lines[i + 1 :]])


CASES = [(f, kind, line, text) for f in FILES for kind, line, text in mutations(f)]


@pytest.mark.skipif(not FILES, reason="needs ../shared/assets_real")
@pytest.mark.parametrize("path,kind,line,text", CASES, ids=[f"{c[0].parent.name}/{c[0].name}:{c[1]}" for c in CASES])
def test_garbage_in_a_record_names_its_line_and_token(path, kind, line, text):
    parse = parse_md5mesh if path.suffix == ".md5mesh" else parse_md5anim
    with pytest.raises(SourceError) as info:
        parse(str(path), text=text)
    assert info.value.line == line, str(info.value)
    assert "'garbage', which is not a number" in info.value.message


def test_inserted_garbage_vert_line(assets_real):
    """The issue's own case: ``vert garbage here @@@ ###`` inserted among the verts."""
    path = assets_real / "bob" / "Bob.md5mesh"
    lines = path.read_text().splitlines(keepends=True)
    i = next(i for i, line in enumerate(lines) if line.lstrip().startswith("vert ")) + 3
    text = "".join([*lines[:i], "\tvert garbage here @@@ ###\n", *lines[i:]])
    with pytest.raises(SourceError) as info:
        parse_md5mesh(str(path), text=text)
    assert info.value.line == i + 1
    assert "found 'garbage', which is not a number" in info.value.message


ANIMATED = (
    [p.parent.name for p in sorted(REAL.glob("*/*.md5anim")) if any(p.parent.glob("*.md5mesh"))]
    if REAL.is_dir()
    else []
)


@pytest.mark.parametrize("model", sorted(set(ANIMATED)))
def test_hierarchy_disagreeing_with_the_mesh_names_the_joint_line(tmp_path, assets_real, model):
    folder = tmp_path / model
    shutil.copytree(assets_real / model, folder)
    for extra in folder.glob("*.anim.toml"):
        extra.unlink()
    anim = sorted(folder.glob("*.md5anim"))[0]
    for other in sorted(folder.glob("*.md5anim"))[1:]:
        other.unlink()
    lines = anim.read_text().splitlines(keepends=True)
    start = next(i for i, line in enumerate(lines) if line.strip().startswith("hierarchy"))
    joint = start + 3  # the third joint: its parent is made the first joint's
    head = HEAD.match(lines[joint])
    parent, flags, first = lines[joint][head.end() :].split()[:3]
    lines[joint] = f"\t{head.group(1)} {'0' if parent != '0' else '-1'} {flags} {first}\n"
    anim.write_text("".join(lines))
    with pytest.raises(SourceError) as info:
        bake_folder(folder)
    assert info.value.path == str(anim)
    assert info.value.line == joint + 1, str(info.value)
    assert "has parent" in info.value.message
