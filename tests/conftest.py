"""Shared fixtures: the real third-party MD5 files (read-only) and baked packs of them."""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import settings

# Property tests explore the same examples on every run: CI is reproducible, and a
# failure seen once is seen again.
settings.register_profile("sweetwater", derandomize=True, deadline=None)
# `make fuzz` (SWEETWATER_FUZZ=600; "long" is 600 too): the fuzz suite's long run with that many
# examples a test (about 10 minutes), still derandomized so that its figures are reproduced
# by the same command (tests/fuzz/helpers.py reads the count)
_FUZZ = os.environ.get("SWEETWATER_FUZZ", "")
settings.register_profile(
    "fuzz", parent=settings.get_profile("sweetwater"), max_examples=int(_FUZZ) if _FUZZ.isdigit() else 600
)
settings.load_profile("fuzz" if os.environ.get("SWEETWATER_FUZZ") else "sweetwater")

# Compiled animation kernels: one cache for the whole run (and the next), not one per
# test's temporary XDG_CACHE_HOME, which would compile them again in every process.
os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(tempfile.gettempdir()) / f"sweetwater-numba-{os.getuid()}"))

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
ASSETS_REAL = SHARED / "assets_real"
REAL_MODELS = ["simplecube", "simplecube_crlf", "bob", "boarman", "unv_telenode", "unv_human"]


def _need_real() -> None:
    if not ASSETS_REAL.is_dir():
        pytest.skip(f"real test assets not found at {ASSETS_REAL}")


@pytest.fixture(scope="session")
def assets_real() -> Path:
    _need_real()
    return ASSETS_REAL


@pytest.fixture(scope="session")
def real_src(tmp_path_factory) -> Path:
    """A writable assets_src-like tree holding copies of the real models."""
    _need_real()
    root = tmp_path_factory.mktemp("real_src")
    for name in REAL_MODELS:
        shutil.copytree(ASSETS_REAL / name, root / "models" / name)
    for path in root.rglob("*"):
        path.chmod(0o755 if path.is_dir() else 0o644)
    return root


@pytest.fixture(scope="session")
def real_packs(real_src, tmp_path_factory) -> dict[str, Path]:
    """Each real model baked once for the whole session."""
    from tools.asset_compiler.build import build

    out = tmp_path_factory.mktemp("real_packs")
    report = build(real_src, out, jobs=1)
    assert report.ok, [r.error for r in report.results if r.error]
    return {name: out / "models" / f"{name}.swpak" for name in REAL_MODELS}


@pytest.fixture(scope="session")
def built_assets(tmp_path_factory) -> Path:
    """Everything under assets_src baked once for the session (levels, models, effects...)."""
    from tools.asset_compiler.build import build

    out = tmp_path_factory.mktemp("built_assets")
    report = build(REPO / "assets_src", out, jobs=2)
    assert report.ok, [r.error for r in report.results if r.error]
    return out


@pytest.fixture(autouse=True)
def _user_dirs(tmp_path, monkeypatch):
    """Keep settings, saves and logs of every test out of the real home folder."""
    for var in ("XDG_CONFIG_HOME", "XDG_DATA_HOME", "XDG_STATE_HOME", "XDG_CACHE_HOME"):
        monkeypatch.setenv(var, str(tmp_path / var.lower()))


@pytest.fixture(autouse=True)
def _game_logging():
    """A test that runs the game's command in-process (click's runner) leaves its console
    handler on a stream the runner closes; later log lines would fail on it."""
    yield
    from game.engine.log import shutdown_logging

    shutdown_logging()
