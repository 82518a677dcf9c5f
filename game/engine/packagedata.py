"""The data shipped inside the import packages: the shaders and the particle presets.

The design keeps them in top-level folders (``shaders/``, ``assets_src/particles/``);
pyproject.toml maps those into the packages (``game/shaders``,
``tools/particle_editor/presets``), so an installed wheel reads them through
importlib.resources like any package data, from any working folder. A source tree used
in place (the editable install, or the tree on PYTHONPATH) has no such folders inside
its packages: there the data is the design's folder beside them, in the same tree as
the code that is running (never another checkout's).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def data_dir(package: str, name: str, source: str) -> Path:
    """The folder ``name`` shipped in ``package``; in a source tree, its ``source`` folder.

    ``source`` is relative to the tree's root (the folder holding the top-level package).
    """
    shipped = files(package) / name
    if isinstance(shipped, Path) and shipped.is_dir():
        return shipped
    top = files(package.partition(".")[0])
    if isinstance(top, Path):
        in_tree = top.parent / source
        if in_tree.is_dir():
            return in_tree
    raise FileNotFoundError(f"{package}/{name} is missing from this install (and no {source}/ beside {top})")
