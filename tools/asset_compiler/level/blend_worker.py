"""The bpy worker: one Blender (the ``bpy`` module) serving many ``.blend`` exports.

    python -m tools.asset_compiler.level.blend_worker

Started by :mod:`tools.asset_compiler.level.blend` and spoken to in JSON lines: the
first line it writes is ``{"ready": VERSION}`` (or ``{"error": ...}`` when bpy cannot
be imported); then each request ``{"blend": PATH, "out": GLTF_PATH}`` gets one answer,
``{"ok": true, "seconds": S}`` or ``{"error": ONE_LINE}``. End of input ends it, so a
worker never outlives the build that started it. Blender's own prints go to stderr:
stdout carries only the protocol.
"""

from __future__ import annotations

import json
import os
import sys
import time
from typing import Any, TextIO


def _answer(out: TextIO, message: dict[str, Any]) -> None:
    out.write(json.dumps(message) + "\n")
    out.flush()


def export(blend: str, gltf: str) -> dict[str, Any]:
    """Open ``blend`` and write it as the level glTF (the add-on's export settings)."""
    import bpy

    from tools.blender_addon.sweetwater_level.export import export_level_gltf

    started = time.perf_counter()
    if not os.path.isfile(blend):
        return {"error": "file not found"}
    try:
        bpy.ops.wm.open_mainfile(filepath=blend, load_ui=False, use_scripts=False)
    except RuntimeError as exc:
        text = " ".join(str(exc).split())
        return {"error": f"Blender cannot open it: {text}"}
    objects = len(bpy.context.scene.objects)
    if objects == 0:
        return {"error": "the scene has no objects"}
    export_level_gltf(gltf)
    return {"ok": True, "objects": objects, "seconds": round(time.perf_counter() - started, 4)}


def main() -> int:
    proto = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
    os.dup2(2, 1)  # whatever Blender prints goes to stderr
    sys.stdout = sys.stderr
    try:
        import bpy
    except Exception as exc:  # noqa: BLE001 - any failure to import is "no Blender"
        _answer(proto, {"error": f"cannot import bpy ({type(exc).__name__}: {exc})"})
        return 1
    _answer(proto, {"ready": bpy.app.version_string})
    for line in sys.stdin:
        try:
            request = json.loads(line)
        except ValueError:
            _answer(proto, {"error": f"bad request {line.strip()!r}"})
            continue
        if request.get("quit"):
            break
        try:
            answer = export(str(request["blend"]), str(request["out"]))
        except Exception as exc:  # noqa: BLE001 - reported to the build as one line
            answer = {"error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"}
        _answer(proto, answer)
    return 0


if __name__ == "__main__":
    sys.exit(main())
