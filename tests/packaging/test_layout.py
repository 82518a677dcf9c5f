"""The packaging configuration against the tree, without building anything (fast).

pyproject.toml lists the import packages by hand (setuptools' discovery cannot add the
data folders mapped into them), so these checks catch a new package or data file that
would silently miss the wheel, an import of a library no extra declares, and a
constraints.txt that has fallen out of the declared ranges.
"""

from __future__ import annotations

import ast
import fnmatch
import re
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.version import Version

from game.engine.packagedata import data_dir

REPO = Path(__file__).resolve().parents[2]
CONFIG = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
SETUPTOOLS = CONFIG["tool"]["setuptools"]
PROJECT = CONFIG["project"]


def _key(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _names(requirements: list[str]) -> set[str]:
    return {_key(Requirement(r).name) for r in requirements} - {"sweetwater"}


BASE = _names(PROJECT["dependencies"])
EXTRAS = {name: _names(reqs) for name, reqs in PROJECT["optional-dependencies"].items()}


def _source_dir(package: str) -> Path:
    """Where setuptools takes a package from: the longest package-dir mapping, else its path."""
    mapping = SETUPTOOLS.get("package-dir", {})
    parts = package.split(".")
    for n in range(len(parts), 0, -1):
        head = ".".join(parts[:n])
        if head in mapping:
            return REPO / mapping[head] / Path(*parts[n:])
    return REPO / Path(*parts)


def test_every_package_in_the_tree_is_listed():
    code = {
        ".".join(init.parent.relative_to(REPO).parts)
        for top in ("game", "tools")
        for init in (REPO / top).rglob("__init__.py")
    }
    data = {
        ".".join((pkg, *sub.relative_to(REPO / folder).parts))
        for pkg, folder in SETUPTOOLS["package-dir"].items()
        for sub in [REPO / folder, *(p for p in (REPO / folder).rglob("*") if p.is_dir())]
        if sub.name != "__pycache__"
    }
    assert sorted(SETUPTOOLS["packages"]) == sorted(code | data)
    for package in SETUPTOOLS["packages"]:
        assert _source_dir(package).is_dir(), package


def test_every_data_file_is_shipped():
    """Each file in the mapped data folders matches a package-data pattern (a new kind is not dropped)."""
    patterns = SETUPTOOLS["package-data"]
    for package, folder in SETUPTOOLS["package-dir"].items():
        for path in (REPO / folder).rglob("*"):
            if path.is_dir() or "__pycache__" in path.parts or path.suffix == ".py":
                continue  # .py files are modules: setuptools ships them anyway
            owner = ".".join((package, *path.parent.relative_to(REPO / folder).parts))
            assert any(fnmatch.fnmatch(path.name, p) for p in patterns.get(owner, [])), (
                f"{path.relative_to(REPO)} matches no package-data pattern of {owner}"
            )


def test_no_foreign_top_level_packages():
    tops = {p.partition(".")[0] for p in SETUPTOOLS["packages"]}
    assert tops == {"game", "tools"}


BLENDER_MODULES = {"bpy", "mathutils", "gpu", "gpu_extras", "bmesh", "bpy_extras", "blf", "bl_math", "idprop"}


def _third_party_imports(folder: Path) -> dict[str, str]:
    """Top-level module -> first file importing it, for every import (lazy ones too)."""
    found: dict[str, str] = {}
    for path in sorted(folder.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.partition(".")[0]
                if top not in sys.stdlib_module_names and top not in ("game", "tools", "__future__"):
                    found.setdefault(top, str(path.relative_to(REPO)))
    return found


@pytest.mark.parametrize(
    ("folder", "allowed"),
    [
        ("game", BASE),
        ("tools/asset_compiler", BASE | EXTRAS["compiler"] | EXTRAS["distributed"]),
        ("tools", BASE | EXTRAS["compiler"] | EXTRAS["editors"] | EXTRAS["distributed"]),
    ],
)
def test_imports_are_declared(folder: str, allowed: set[str]):
    """game/ imports only the base install's libraries; the compiler adds only [compiler]'s
    (and [distributed]'s, in the modules of builds past one machine)."""
    dists = packages_distributions()
    for module, where in _third_party_imports(REPO / folder).items():
        # the Blender add-on runs inside Blender, whose own modules come with it (bpy as a module)
        owners = {"bpy"} if module in BLENDER_MODULES else {_key(d) for d in dists.get(module, [])}
        assert owners, f"{where} imports {module}, which no installed distribution provides"
        assert owners & allowed, f"{where} imports {module} ({', '.join(sorted(owners))}): not declared for {folder}/"


def test_constraints_pin_every_requirement_in_range():
    pins = {}
    for line in (REPO / "constraints.txt").read_text(encoding="utf-8").splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, version = line.partition("==")
            pins[_key(name)] = Version(version.strip())
    requirements = [*PROJECT["dependencies"], *CONFIG["build-system"]["requires"]]
    requirements += [r for reqs in PROJECT["optional-dependencies"].values() for r in reqs]
    for text in requirements:
        req = Requirement(text)
        if _key(req.name) == "sweetwater":
            continue
        assert _key(req.name) in pins, f"{req.name} is not pinned in constraints.txt (make lock)"
        assert req.specifier.contains(pins[_key(req.name)], prereleases=True), (
            f"constraints.txt pins {req.name}=={pins[_key(req.name)]}, outside {req}"
        )


def test_data_dirs_in_the_source_tree():
    """Run from the tree (editable or PYTHONPATH), the data is the design's folders beside the packages."""
    assert data_dir("game", "shaders", "shaders") == REPO / "shaders"
    assert data_dir("tools.particle_editor", "presets", "assets_src/particles") == REPO / "assets_src" / "particles"
    with pytest.raises(FileNotFoundError, match="no_such"):
        data_dir("game", "no_such", "no_such")


def test_only_the_farm_modules_import_the_distributed_extra():
    """[distributed] is optional: dask and distributed only in remote.py, fsspec only in cache.py
    (docs/architecture.md), so every other module imports without the extra."""
    homes = {"dask": "remote.py", "distributed": "remote.py", "fsspec": "cache.py", "s3fs": "cache.py"}
    for path in sorted((REPO / "tools").rglob("*.py")):
        for module in _third_party_imports_of(path):
            if module in homes:
                assert path == REPO / "tools" / "asset_compiler" / homes[module], f"{path} imports {module}"


def _third_party_imports_of(path: Path) -> set[str]:
    tops = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            tops |= {a.name.partition(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            tops.add(node.module.partition(".")[0])
    return tops
