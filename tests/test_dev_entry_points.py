"""The ``python -m`` developer entry points speak the programs' dialect (game.engine.cli).

In process: each ``main(argv)`` returns the exit code ``game.engine.cli.run`` maps.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

from game.engine.cli import package_version

ENTRY_POINTS = {
    "tools.anim_blender.measure": "python -m tools.anim_blender.measure",
    "tools.anim_blender.screenshots": "python -m tools.anim_blender.screenshots",
    "tools.particle_editor.measure": "python -m tools.particle_editor.measure",
    "tools.particle_editor.screenshots": "python -m tools.particle_editor.screenshots",
    "game.gameplay.level": "python -m game.gameplay.level",
    "bench.__main__": "python -m bench",
}
GUI = (
    "tools.anim_blender.measure",
    "tools.anim_blender.screenshots",
    "tools.particle_editor.measure",
    "tools.particle_editor.screenshots",
)


def _main(module: str):
    return importlib.import_module(module).main


@pytest.mark.parametrize("module", ENTRY_POINTS)
def test_help_version_and_unknown_option(module: str, capsys) -> None:
    main, prog = _main(module), ENTRY_POINTS[module]
    for flag in ("-h", "--help"):
        assert main([flag]) == 0
        assert capsys.readouterr().out.startswith(f"Usage: {prog} ")
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"{prog} {package_version()}\n"
    assert main(["--frobnicate"]) == 2
    assert "--frobnicate" in capsys.readouterr().err


@pytest.mark.parametrize("module", GUI)
def test_gui_tools_without_display_are_one_line(module: str, capsys, monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert _main(module)([]) == 1
    err = capsys.readouterr().err.strip()
    assert err == f"{ENTRY_POINTS[module]}: no display (DISPLAY is not set; run under a desktop session or Xvfb)"


@pytest.mark.parametrize(
    ("module", "args", "option"),
    [
        ("tools.particle_editor.measure", ["--scales", "2,x"], "--scales"),
        ("tools.particle_editor.measure", ["--preset", "nope"], "--preset"),
        ("tools.anim_blender.measure", ["--seconds", "0"], "--seconds"),
        ("game.gameplay.level", ["x.swpak", "--view", "1", "2"], "--view"),
        ("bench.__main__", ["nope"], "no benchmark 'nope'"),
    ],
)
def test_bad_values_are_usage_errors(module: str, args: list[str], option: str, capsys) -> None:
    assert _main(module)(args) == 2
    assert option in capsys.readouterr().err


def test_level_summary_and_a_bad_pack(built_assets: Path, tmp_path: Path, capsys) -> None:
    from game.gameplay.level import main

    assert main([str(built_assets / "levels" / "cellblock.swpak")]) == 0
    assert "triangles in" in capsys.readouterr().out
    assert main([str(tmp_path / "missing.swpak")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing.swpak" in err[0]
