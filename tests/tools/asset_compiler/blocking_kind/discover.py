"""Discovery of the test-only blocking kind (see the package docstring)."""

from __future__ import annotations

import os
from pathlib import Path

from tools.asset_compiler.jobs import BuildJob

KIND = "blocking"


def discover(src_root: Path) -> list[BuildJob]:
    folder = Path(src_root) / "blockers"
    rendezvous = os.environ.get("SWEETWATER_TEST_RENDEZVOUS", "")
    return [
        BuildJob(KIND, path.stem, f"blockers/{path.stem}.swpak", (path,), {"rendezvous": rendezvous})
        for path in sorted(folder.glob("*.txt"))
    ]
