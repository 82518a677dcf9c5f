"""One command-line style for the four programs (issue 12, item 3), as a user meets it.

Each console script runs as a subprocess through the entry point pyproject.toml names,
from an unrelated folder, so exit codes, streams and defaults are what a user sees:
``-h/--help`` and ``--version`` exit 0; usage errors exit 2 and name the option; runtime
failures exit 1 with one line (``--debug``: the traceback); a GUI program without a
usable display says so in one line, exit 1; shell completion is click's.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from game.engine.cli import completion_var, package_version

REPO = Path(__file__).resolve().parents[2]
SCRIPTS: dict[str, str] = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
PROGRAMS = ("sweetwater", "sweetwater-assets", "sweetwater-anim", "sweetwater-particles")
GUI_PROGRAMS = ("sweetwater", "sweetwater-anim", "sweetwater-particles")
NO_X_SERVER = ":987"


def run_program(
    prog: str, *args: str, cwd: Path, env: dict[str, str] | None = None, unset: tuple[str, ...] = ()
) -> subprocess.CompletedProcess[str]:
    """Run a console script's entry point as its generated wrapper does (``sys.exit(main())``)."""
    module, function = SCRIPTS[prog].split(":")
    code = f"import sys; from {module} import {function}; sys.exit({function}())"
    environment = {**os.environ, "PYTHONPATH": str(REPO), "SWEETWATER_AUDIO": "silent", **(env or {})}
    for name in (*unset, "SWEETWATER_DEBUG", "SWEETWATER_ASSETS"):
        environment.pop(name, None)
    return subprocess.run(
        [sys.executable, "-c", code, *args], cwd=cwd, env=environment, capture_output=True, text=True, timeout=120
    )


def one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    assert "Traceback" not in text
    return lines[0]


@pytest.fixture()
def elsewhere(tmp_path: Path) -> Path:
    """A working folder that is not the checkout."""
    folder = tmp_path / "elsewhere"
    folder.mkdir()
    return folder


@pytest.fixture()
def fake_assets(tmp_path: Path) -> Path:
    """Packs that exist (the game's check passes) so the run reaches its display check."""
    root = tmp_path / "assets"
    for name in ("levels/cellblock.swpak", "models/soldier.swpak"):
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_bytes(b"")
    return root


def test_the_four_console_scripts() -> None:
    assert set(SCRIPTS) == set(PROGRAMS)


@pytest.mark.parametrize("flag", ["--help", "-h"])
@pytest.mark.parametrize("prog", PROGRAMS)
def test_help(prog: str, flag: str, elsewhere: Path) -> None:
    result = run_program(prog, flag, cwd=elsewhere)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(f"Usage: {prog} "), result.stdout
    for option in ("--version", "--debug", "-h, --help"):
        assert option in result.stdout
    # shell completion: click's, and the eval line is in the help
    assert f'eval "$({completion_var(prog)}=bash_source {prog})"' in result.stdout
    if prog != "sweetwater-assets":
        assert "-v, --verbose" in result.stdout and "-q, --quiet" in result.stdout
    assert str(REPO) not in result.stdout  # no default points into the checkout


def test_assets_subcommand_help_has_verbosity(elsewhere: Path) -> None:
    result = run_program("sweetwater-assets", "build", "-h", cwd=elsewhere)
    assert result.returncode == 0
    assert "-v, --verbose" in result.stdout and "-q, --quiet" in result.stdout


def test_defaults_are_documented_and_relative_to_the_working_folder(elsewhere: Path) -> None:
    game = run_program("sweetwater", "--help", cwd=elsewhere).stdout
    anim = run_program("sweetwater-anim", "--help", cwd=elsewhere).stdout
    for text in (game, anim):
        assert "$SWEETWATER_ASSETS or build/assets" in text and "working folder" in text
    assert "Presets: fire," in run_program("sweetwater-particles", "--help", cwd=elsewhere).stdout
    # the game's default --assets is build/assets under the working folder, not the checkout's
    missing = run_program("sweetwater", "--headless", cwd=elsewhere)
    assert missing.returncode == 1
    line = one_line(missing.stderr)
    assert "build/assets/levels/cellblock.swpak" in line and str(REPO) not in line


@pytest.mark.parametrize("prog", PROGRAMS)
def test_version(prog: str, elsewhere: Path) -> None:
    result = run_program(prog, "--version", cwd=elsewhere, unset=("DISPLAY", "WAYLAND_DISPLAY"))
    assert result.returncode == 0, result.stderr
    assert result.stdout == f"{prog} {package_version()}\n"


@pytest.mark.parametrize("prog", PROGRAMS)
def test_unknown_option_is_a_usage_error(prog: str, elsewhere: Path) -> None:
    result = run_program(prog, "--frobnicate", cwd=elsewhere, unset=("DISPLAY", "WAYLAND_DISPLAY"))
    assert result.returncode == 2
    assert "--frobnicate" in result.stderr and "Traceback" not in result.stderr
    assert f"Try '{prog} --help'" in result.stderr


@pytest.mark.parametrize(
    ("prog", "args", "option"),
    [
        ("sweetwater", ["--size", "foo"], "--size"),
        ("sweetwater", ["--size", "foo", "--assets", "/nonexistent"], "--size"),  # checked before the assets
        ("sweetwater", ["--headless", "--seconds", "-1"], "--seconds"),
        ("sweetwater", ["--level", "moon"], "--level"),
        ("sweetwater-assets", ["preview", "x.swpak", "-o", "x.png", "--size", "foo"], "--size"),
        ("sweetwater-assets", ["build", "src", "-o", "out", "-j", "0"], "--jobs"),
        ("sweetwater-anim", ["--preview-size", "5"], "--preview-size"),
        ("sweetwater-particles", ["a.particle.json", "b.particle.json"], "b.particle.json"),
    ],
)
def test_bad_value_is_a_usage_error(prog: str, args: list[str], option: str, elsewhere: Path) -> None:
    result = run_program(prog, *args, cwd=elsewhere, unset=("DISPLAY", "WAYLAND_DISPLAY"))
    assert result.returncode == 2, result.stderr
    assert option in result.stderr and "Traceback" not in result.stderr


def _no_display_args(prog: str, fake_assets: Path) -> list[str]:
    return ["--assets", str(fake_assets)] if prog == "sweetwater" else []


@pytest.mark.parametrize("prog", GUI_PROGRAMS)
def test_gui_without_display_is_one_line(prog: str, elsewhere: Path, fake_assets: Path) -> None:
    result = run_program(
        prog, *_no_display_args(prog, fake_assets), cwd=elsewhere, unset=("DISPLAY", "WAYLAND_DISPLAY")
    )
    assert result.returncode == 1, result.stderr
    line = one_line(result.stderr)
    assert line.startswith(f"{prog}: no display") and "DISPLAY" in line


@pytest.mark.parametrize("prog", GUI_PROGRAMS)
def test_gui_with_an_unreachable_display_is_one_line(prog: str, elsewhere: Path, fake_assets: Path) -> None:
    if Path(f"/tmp/.X11-unix/X{NO_X_SERVER[1:]}").exists():
        pytest.skip(f"an X server runs on {NO_X_SERVER}")
    result = run_program(
        prog,
        *_no_display_args(prog, fake_assets),
        cwd=elsewhere,
        env={"DISPLAY": NO_X_SERVER},
        unset=("WAYLAND_DISPLAY",),
    )
    assert result.returncode == 1, result.stderr
    assert one_line(result.stderr).startswith(f"{prog}: cannot open display '{NO_X_SERVER}'")


def test_debug_shows_the_traceback(elsewhere: Path) -> None:
    plain = run_program("sweetwater-anim", cwd=elsewhere, unset=("DISPLAY", "WAYLAND_DISPLAY"))
    debug = run_program("sweetwater-anim", "--debug", cwd=elsewhere, unset=("DISPLAY", "WAYLAND_DISPLAY"))
    assert plain.returncode == debug.returncode == 1
    assert "Traceback" not in plain.stderr and "Traceback" in debug.stderr
    assert debug.stderr.strip().splitlines()[-1] == plain.stderr.strip()


@pytest.mark.parametrize(
    ("prog", "args", "expected"),
    [
        ("sweetwater", ["--headless", "--assets", "/nonexistent"], "sweetwater-assets build"),
        ("sweetwater-assets", ["inspect", "/nonexistent/x.swpak"], "/nonexistent/x.swpak"),
        ("sweetwater-assets", ["validate", "/nonexistent/x.swpak"], "/nonexistent/x.swpak"),
    ],
)
def test_runtime_failure_is_one_line_exit_1(prog: str, args: list[str], expected: str, elsewhere: Path) -> None:
    result = run_program(prog, *args, cwd=elsewhere)
    assert result.returncode == 1, result.stderr
    assert expected in one_line(result.stderr)


def test_assets_debug_is_a_group_option(elsewhere: Path) -> None:
    result = run_program("sweetwater-assets", "--debug", "inspect", "/nonexistent/x.swpak", cwd=elsewhere)
    assert result.returncode == 1 and "Traceback" in result.stderr


@pytest.mark.parametrize("prog", PROGRAMS)
def test_shell_completion_is_clicks(prog: str, elsewhere: Path) -> None:
    result = run_program(prog, cwd=elsewhere, env={completion_var(prog): "bash_source"})
    assert result.returncode == 0, result.stderr
    assert "complete -o nosort -F" in result.stdout and prog in result.stdout


def test_particles_completes_presets(elsewhere: Path) -> None:
    env = {
        completion_var("sweetwater-particles"): "bash_complete",
        "COMP_WORDS": "sweetwater-particles sm",
        "COMP_CWORD": "1",
    }
    result = run_program("sweetwater-particles", cwd=elsewhere, env=env)
    assert result.returncode == 0, result.stderr
    assert "plain,smoke" in result.stdout.splitlines()
