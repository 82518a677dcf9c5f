"""``python -m game``: the game's command line (``sweetwater``, game.app.cli), for a
checkout that has not installed the package's scripts."""

import sys

from game.app.cli import main

if __name__ == "__main__":
    sys.exit(main())
