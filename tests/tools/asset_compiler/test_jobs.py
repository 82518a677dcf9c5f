"""The registry of asset kinds (tools/asset_compiler/jobs.py): one folder per kind with a light
discover and a bake, no module importing its discoverer back, and a build that discovers once."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH
from tools.asset_compiler import jobs

REPO = Path(__file__).resolve().parents[3]
COMPILER = REPO / "tools" / "asset_compiler"
HEAVY = ("numpy", "trimesh", "pymeshlab", "PIL", "etcpak")


@pytest.mark.parametrize("kind", sorted(jobs.IMPORTERS))
def test_every_kind_is_a_folder_with_discover_and_bake(kind: str) -> None:
    package = jobs.IMPORTERS[kind]
    discover = importlib.import_module(f"{package}.discover")
    bake = importlib.import_module(f"{package}.bake")
    assert callable(discover.discover) and callable(bake.bake)
    # the job kind, the registry key and the pack's own kind are one name
    assert discover.KIND == kind == importlib.import_module(f"game.assets.{kind}").KIND


def test_discovery_is_import_light() -> None:
    modules = [f"{package}.discover" for package in jobs.IMPORTERS.values()]
    code = f"import importlib, sys; [importlib.import_module(m) for m in {modules!r}]; "
    code += f"print([m for m in {HEAVY!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


@pytest.mark.parametrize("kind", sorted(jobs.IMPORTERS))
def test_no_module_of_a_kind_imports_its_discoverer(kind: str) -> None:
    package = jobs.IMPORTERS[kind]
    folder = COMPILER / kind
    for path in sorted(folder.glob("*.py")):
        if path.name != "discover.py":
            assert f"{package}.discover" not in _imports(path), f"{path.name} imports {kind}.discover"


def test_a_discoverer_makes_jobs_of_its_own_kind_only(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setitem(jobs.IMPORTERS, "sound", "tools.asset_compiler.model")
    (tmp_path / "models" / "a").mkdir(parents=True)
    (tmp_path / "models" / "a" / "a.md5mesh").write_text(MESH)
    with pytest.raises(ValueError, match="the sound discoverer made jobs of kind 'model'"):
        jobs.discover_all(tmp_path)


def test_a_build_from_the_command_line_discovers_once(monkeypatch, tmp_path: Path) -> None:
    from tools.asset_compiler.cli import main

    folder = tmp_path / "src" / "models" / "a"
    folder.mkdir(parents=True)
    (folder / "a.md5mesh").write_text(MESH)
    (folder / "wave.md5anim").write_text(ANIM)
    calls: list[str] = []
    real = jobs.discover_kind
    monkeypatch.setattr(jobs, "discover_kind", lambda kind, root: calls.append(kind) or real(kind, root))
    main(["build", str(tmp_path / "src"), "-o", str(tmp_path / "out"), "-q"])
    assert sorted(calls) == sorted(jobs.IMPORTERS)
    assert (tmp_path / "out" / "models" / "a.swpak").is_file()
