"""The wheel as a user gets it: built, installed non-editable into fresh venvs, run elsewhere.

One venv gets ``sweetwater[compiler]``: from an unrelated folder it bakes assets_src/,
renders a preview and plays the headless demo. A second gets the base install only (the
game) and plays those packs. Both are made without the system's site-packages and with
``-c constraints.txt``; every program runs with PYTHONPATH cleared, so nothing of the
source tree can leak in. Marked ``packaging`` (select or skip with ``-m``); about two
minutes on two cores, once the wheels are cached.

Downloads go to a wheelhouse (``$SWEETWATER_WHEELHOUSE``, else
``$XDG_CACHE_HOME/sweetwater/wheelhouse``): installs try it offline first and fetch from
the package index only what it lacks, so later runs need no network.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CONSTRAINTS = REPO / "constraints.txt"
BUILD_REQUIRES = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["build-system"]["requires"]

pytestmark = [pytest.mark.packaging, pytest.mark.xdist_group("packaging")]


def _wheelhouse() -> Path:
    if os.environ.get("SWEETWATER_WHEELHOUSE"):
        return Path(os.environ["SWEETWATER_WHEELHOUSE"])
    cache = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache) / "sweetwater" / "wheelhouse"


def _clean_env(home: Path) -> dict[str, str]:
    """The environment a user's shell would give: no PYTHONPATH, user files in ``home``."""
    drop = ("VIRTUAL_ENV", "SWEETWATER_ASSETS")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") and k not in drop}
    for kind in ("CONFIG", "STATE", "DATA"):
        env[f"SWEETWATER_{kind}_DIR"] = str(home / kind.lower())
    return env


def _run(args: list[str | Path], cwd: Path, env: dict[str, str], timeout: float = 600) -> str:
    proc = subprocess.run(
        [str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert proc.returncode == 0, f"{' '.join(map(str, args))} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout + proc.stderr


def _pip(
    command: str, args: list[str | Path], fetch: list[str], cwd: Path, env: dict[str, str], python: Path | None = None
) -> None:
    """pip ``command`` (for the venv of ``python``) from the wheelhouse alone; on a miss, download
    ``fetch`` into it and retry."""
    house = _wheelhouse()
    house.mkdir(parents=True, exist_ok=True)
    pip = [sys.executable, "-m", "pip"]
    compile_ = ["--no-compile"] if command == "install" else []  # bytecode is written on first import anyway
    base = [
        *pip,
        *(["--python", python] if python else []),
        command,
        "-q",
        *compile_,
        "--find-links",
        house,
        "-c",
        CONSTRAINTS,
        "--build-constraint",
        CONSTRAINTS,
    ]
    offline = subprocess.run([str(a) for a in [*base, "--no-index", *args]], cwd=cwd, env=env, capture_output=True)
    if offline.returncode == 0:
        return
    _run([*pip, "download", "-q", "-d", house, "-c", CONSTRAINTS, *fetch], cwd, env)
    for own in house.glob("sweetwater-*"):  # the project itself comes from the fresh build, never the cache
        own.unlink()
    _run([*base, "--no-index", *args], cwd, env)


def _venv(path: Path, requirement: str, cwd: Path, env: dict[str, str]) -> Path:
    """A fresh venv (no system site-packages, no pip of its own) holding ``requirement``."""
    venv.create(path, system_site_packages=False, with_pip=False, symlinks=True)
    python = path / "bin" / "python"
    _pip("install", [requirement], [requirement], cwd, env, python)
    return path / "bin"


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> dict[str, Path]:
    """A copy of the tree (the build writes build/ and egg-info beside it), a home, a folder to run in."""
    root = tmp_path_factory.mktemp("packaging")
    tree = root / "src"
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=REPO,
        capture_output=True,
        check=False,
    )
    if listed.returncode == 0:
        for name in filter(None, listed.stdout.decode().split("\0")):
            source = REPO / name
            if source.is_file():
                (tree / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, tree / name)
    else:  # not a git checkout: everything but what is built or installed
        skip = shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", ".*_cache")
        shutil.copytree(REPO, tree, ignore=skip)
    (root / "elsewhere").mkdir()
    (root / "home").mkdir()
    return {"root": root, "tree": tree, "cwd": root / "elsewhere", "home": root / "home"}


@pytest.fixture(scope="module")
def wheel(work) -> Path:
    env = _clean_env(work["home"])
    _pip("wheel", ["--no-deps", "-w", work["root"] / "dist", work["tree"]], BUILD_REQUIRES, work["root"], env)
    (built,) = (work["root"] / "dist").glob("sweetwater-*.whl")
    return built


@pytest.fixture(scope="module")
def gl_available() -> bool:
    try:
        from game.render.context import create_headless_context

        create_headless_context(shared=False).release()  # never the shared one the gl tests use
    except Exception:  # no EGL here: the rendering runs are skipped, as the gl tests are
        return False
    return True


def test_wheel_holds_only_the_packages_and_their_data(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names}
    assert tops == {"game", "tools", wheel.name.split("-py3")[0] + ".dist-info"}, sorted(tops)
    shaders = sorted(p.relative_to(REPO / "shaders").as_posix() for p in (REPO / "shaders").rglob("*") if p.is_file())
    assert shaders, "no shaders in the tree"
    assert {f"game/shaders/{s}" for s in shaders} <= set(names)
    presets = REPO / "assets_src" / "particles"
    for path in [*presets.glob("*.particle.json"), *presets.glob("textures/*.png")]:
        assert f"tools/particle_editor/presets/{path.relative_to(presets).as_posix()}" in names
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]


@pytest.fixture(scope="module")
def compiler_bin(work, wheel) -> Path:
    return _venv(work["root"] / "venv-compiler", f"{wheel}[compiler]", work["cwd"], _clean_env(work["home"]))


@pytest.fixture(scope="module")
def baked(work, compiler_bin) -> Path:
    """assets_src/ baked by the installed compiler, run from an unrelated folder."""
    out = work["cwd"] / "build" / "assets"
    env = _clean_env(work["home"])
    _run(
        [compiler_bin / "sweetwater-assets", "build", work["tree"] / "assets_src", "-o", out, "-j", "2"],
        work["cwd"],
        env,
    )
    return out


def test_installed_not_from_the_tree(work, compiler_bin):
    where = _run(
        [compiler_bin / "python", "-c", "import game, tools; print(game.__file__); print(tools.__file__)"],
        work["cwd"],
        _clean_env(work["home"]),
    )
    site = str(work["root"] / "venv-compiler" / "lib")
    assert all(line.startswith(site) for line in where.split()), where


def test_compiler_bakes_assets_src(baked):
    for pack in ("models/soldier.swpak", "levels/cellblock.swpak", "levels/hangar.swpak"):
        assert (baked / pack).is_file(), pack
    assert list((baked / "particles").glob("*.swpak"))


def test_preview_renders(work, compiler_bin, baked, gl_available):
    if not gl_available:
        pytest.skip("no headless OpenGL context (EGL)")
    shot = work["cwd"] / "shot.png"
    _run(
        [compiler_bin / "sweetwater-assets", "preview", baked / "models" / "soldier.swpak", "-o", shot],
        work["cwd"],
        _clean_env(work["home"]),
    )
    assert shot.stat().st_size > 1000


def _play(bin_dir: Path, cwd: Path, home: Path, shots: Path, *assets: str | Path) -> list[Path]:
    """The headless demo for 3 s, rendering a screenshot a second (the installed shaders in use)."""
    args = [bin_dir / "sweetwater", "--headless", "--demo", "--seconds", "3", "--size", "480x270", *assets]
    _run([*args, "--screenshots", shots, "--shot-every", "1"], cwd, _clean_env(home))
    return sorted(shots.glob("*.png"))


def test_game_plays_the_baked_packs(work, compiler_bin, baked, gl_available):
    if not gl_available:
        pytest.skip("no headless OpenGL context (EGL)")
    shots = _play(compiler_bin, work["cwd"], work["home"], work["root"] / "shots-compiler", "--assets", baked)
    assert len(shots) >= 3


@pytest.fixture(scope="module")
def base_bin(work, wheel) -> Path:
    return _venv(work["root"] / "venv-base", str(wheel), work["cwd"], _clean_env(work["home"]))


def test_base_install_is_the_game_alone(work, base_bin):
    """No extra's library is installed, and every game module imports without them."""
    script = (
        "import importlib, importlib.metadata as m, pkgutil, game\n"
        "extras = ['trimesh', 'pymeshlab', 'etcpak', 'watchdog', 'dearpygui', 'dask', 'distributed', 'fsspec']\n"
        "print([d for d in extras if any(x.metadata['Name'].lower() == d for x in m.distributions())])\n"
        "for info in pkgutil.walk_packages(game.__path__, 'game.'):\n"
        "    importlib.import_module(info.name)\n"
    )
    out = _run([base_bin / "python", "-c", script], work["cwd"], _clean_env(work["home"]))
    assert out.strip() == "[]", out


def test_base_install_plays_the_baked_packs(work, base_bin, baked, gl_available):
    """The documented default --assets: build/assets under the working folder."""
    if not gl_available:
        pytest.skip("no headless OpenGL context (EGL)")
    assert baked == work["cwd"] / "build" / "assets"
    shots = _play(base_bin, work["cwd"], work["home"], work["root"] / "shots-base")
    assert len(shots) >= 3


def test_editable_install_finds_the_data(work, base_bin):
    """``pip install -e`` (what make uses): the data is the tree's own shaders/ and presets, from anywhere.

    Runs last: it turns the base venv into an editable install of the copied tree.
    """
    env = _clean_env(work["home"])
    _pip("install", ["--no-deps", "-e", work["tree"]], BUILD_REQUIRES, work["cwd"], env, base_bin / "python")
    script = (
        "from game.render.shaders import SHADER_ROOT\n"
        "from tools.particle_editor.document import PRESETS_DIR\n"
        "print(SHADER_ROOT); print(PRESETS_DIR)\n"
    )
    out = _run([base_bin / "python", "-c", script], work["cwd"], env).split()
    tree = work["tree"].resolve()
    assert [str(Path(p).resolve()) for p in out] == [str(tree / "shaders"), str(tree / "assets_src" / "particles")]
