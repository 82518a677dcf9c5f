"""No unused imports, undefined names or other pyflakes findings anywhere in the project."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def test_pyflakes_is_clean():
    api = pytest.importorskip("pyflakes.api")
    from pyflakes.reporter import Reporter

    out, err = io.StringIO(), io.StringIO()
    files = [
        p for folder in ("game", "tools", "bench", "tests", "assets_src") for p in sorted((REPO / folder).rglob("*.py"))
    ]
    count = sum(api.checkPath(str(p), Reporter(out, err)) for p in files)
    assert count == 0, out.getvalue() + err.getvalue()
