#!/usr/bin/env python3
"""Generate the soldier and guard characters as MD5 sources, deterministically.

Writes assets_src/models/soldier/ and assets_src/models/guard/ (md5mesh, md5anim per
animation, anim.toml, colour and normal PNGs). The outputs are committed; run this
again after changing the generator (assets_src/models/_charactergen/) and commit both.

    python assets_src/generate_characters.py [--out DIR] [--only soldier|guard]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "models"))

from _charactergen.build import CHARACTERS, write_character  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "models", help="models folder to write into")
    parser.add_argument("--only", choices=[c.build.name for c in CHARACTERS], help="write just one character")
    args = parser.parse_args(argv)
    try:
        for character in CHARACTERS:
            if args.only and character.build.name != args.only:
                continue
            files = write_character(character, args.out)
            print(f"{character.build.name}: {len(files)} files in {args.out / character.build.name}")
    except OSError as exc:
        print(f"generate_characters: cannot write: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
