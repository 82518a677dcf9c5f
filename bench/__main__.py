"""``python -m bench [NAME...] [--json]``: run the benchmarks and print one table.

Each ``bench/bench_*.py`` module has ``run() -> dict`` (figure name -> number). The
figures are ratios or times measured beside their baseline in the same run, since
these machines are noisy.
"""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import sys
import time
import traceback
from pathlib import Path


def modules() -> list[str]:
    here = Path(__file__).parent
    return sorted(m.name for m in pkgutil.iter_modules([str(here)]) if m.name.startswith("bench_"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="benchmarks to run (e.g. md5 render); default all")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args(argv)
    chosen = [m for m in modules() if not args.names or m[len("bench_") :] in args.names or m in args.names]
    results: dict[str, dict] = {}
    failed = False
    for name in chosen:
        started = time.perf_counter()
        try:
            figures = importlib.import_module(f"bench.{name}").run()
        except Exception:  # one broken benchmark should not hide the others
            traceback.print_exc()
            failed = True
            continue
        figures = {k: v for k, v in figures.items() if not k.startswith("_")}
        results[name] = {"figures": figures, "seconds": round(time.perf_counter() - started, 2)}
        if not args.json:
            print(f"\n{name} ({results[name]['seconds']} s)")
            width = max((len(k) for k in figures), default=10)
            for key, value in figures.items():
                if key.startswith("_"):
                    continue  # large attachments (images) are not figures
                shown = f"{value:,.4g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else value
                print(f"  {key:<{width}}  {shown}")
    if args.json:
        json.dump(results, sys.stdout, indent=2, sort_keys=True, default=str)
        print()
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
