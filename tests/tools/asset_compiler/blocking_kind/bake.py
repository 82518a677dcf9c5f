"""The bake of the test-only blocking kind: wait at the rendezvous, then bake the effect."""

from __future__ import annotations

import os
import time
from pathlib import Path

from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.jobs import BakeResult, BuildJob

WAIT_SECONDS = 120.0


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    rendezvous = job.settings.get("rendezvous")
    if rendezvous:
        folder = Path(rendezvous)
        (folder / f"started-{os.getpid()}").write_text(str(os.getpid()))
        deadline = time.monotonic() + WAIT_SECONDS
        while not (folder / "release").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
    from tools.asset_compiler.particle.bake import bake_file

    return bake_file(Path(job.inputs[0]), warnings)
