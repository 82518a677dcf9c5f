"""The one way a Sweet Water level leaves Blender: glTF 2.0 the level compiler reads.

Used by the add-on's Export button and by the compiler's bpy worker for ``.blend``
sources (tools/asset_compiler/level/blend_worker.py), so both give the same file.
"""

from __future__ import annotations

import os
from typing import Any

import bpy

# the settings docs/levels.md asks for: +Y up, custom properties as extras, lights and
# cameras, modifiers applied (the mesh as the viewport shows it), images referenced
# where they are on disk (no copies), no animation
GLTF_SETTINGS: dict[str, Any] = {
    "export_format": "GLTF_SEPARATE",
    "export_yup": True,
    "export_extras": True,
    "export_lights": True,
    "export_cameras": True,
    "export_apply": True,
    "export_keep_originals": True,
    "export_texcoords": True,
    "export_normals": True,
    "export_tangents": False,
    "export_materials": "EXPORT",
    "export_animations": False,
    "export_skins": False,
    "export_morph": False,
    "export_import_convert_lighting_mode": "SPEC",
    "use_selection": False,
    "use_visible": False,
    "use_renderable": False,
    "use_active_collection": False,
}


def export_level_gltf(filepath: str) -> None:
    """Write the open scene to ``filepath`` (.gltf + .bin beside it)."""
    folder = os.path.dirname(os.path.abspath(filepath))
    os.makedirs(folder, exist_ok=True)
    if bpy.context.object is not None and bpy.context.object.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    result = bpy.ops.export_scene.gltf(filepath=filepath, **GLTF_SETTINGS)
    if "FINISHED" not in result:
        raise RuntimeError(f"the glTF exporter did not finish ({', '.join(sorted(result))})")


def image_files() -> dict[str, str]:
    """Blender image name -> absolute file path, for every image that has a file."""
    out = {}
    for image in bpy.data.images:
        if image.source == "FILE" and image.filepath and not image.packed_file:
            out[image.name] = os.path.normpath(bpy.path.abspath(image.filepath, library=image.library))
    return out
