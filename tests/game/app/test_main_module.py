"""``python -m game`` runs the game's command line (game.app.cli), in a fresh process."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from game.engine.cli import package_version

ROOT = Path(__file__).resolve().parents[3]


def _python_m_game(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run(
        [sys.executable, "-m", "game", *args], env=env, capture_output=True, text=True, timeout=120, check=False
    )


def test_version_help_and_a_bad_option() -> None:
    done = _python_m_game("--version")
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"sweetwater {package_version()}\n"
    done = _python_m_game("--help")
    assert done.returncode == 0
    assert done.stdout.startswith("Usage: sweetwater ")
    assert "--headless" in done.stdout
    done = _python_m_game("--frobnicate")
    assert done.returncode == 2
    assert "--frobnicate" in done.stderr and "Traceback" not in done.stderr
