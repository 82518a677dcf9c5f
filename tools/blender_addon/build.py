"""Write the add-on's zip: ``python -m tools.blender_addon.build [-o build/blender]``.

One zip installs both ways in Blender 4.2+: as an extension (Edit > Preferences > Get
Extensions > Install from Disk; ``blender_manifest.toml``) and as a legacy add-on
(Add-ons > Install; ``bl_info``). It carries a byte-for-byte copy of the level schema
(tools/asset_compiler/level/schema.py), so Blender's own Python needs nothing of the
project. The zip is deterministic: fixed timestamps, sorted entries.
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
PACKAGE = "sweetwater_level"
SOURCE = HERE / PACKAGE
SCHEMA = HERE.parent / "asset_compiler" / "level" / "schema.py"
FILES = ("__init__.py", "export.py", "blender_manifest.toml")
DEFAULT_OUT = HERE.parents[1] / "build" / "blender"


def zip_entries() -> dict[str, bytes]:
    """Archive name -> bytes: the package's files and the schema copy."""
    entries = {f"{PACKAGE}/{name}": (SOURCE / name).read_bytes() for name in FILES}
    entries[f"{PACKAGE}/schema.py"] = SCHEMA.read_bytes()
    return dict(sorted(entries.items()))


def build_zip(out_dir: Path = DEFAULT_OUT) -> Path:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{PACKAGE}.zip"
    tmp = target.with_name(target.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in zip_entries().items():
            info = zipfile.ZipInfo(name, date_time=(2024, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            archive.writestr(info, data)
    tmp.replace(target)
    return target


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.blender_addon.build", description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--out", type=Path, default=DEFAULT_OUT, help="folder for sweetwater_level.zip")
    args = parser.parse_args(argv)
    print(build_zip(args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
