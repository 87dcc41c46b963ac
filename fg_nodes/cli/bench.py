"""``fg bench [NAME ...]``: run the benchmark scripts in ``benchmarks/`` and print their figures.

Benchmarks print speed and memory figures on this machine; they assert
nothing (targets live here, not in the tests). ``fg bench --list`` names them.
"""

from __future__ import annotations

import argparse
import runpy
import sys
import time
from pathlib import Path


def benchmarks_dir() -> Path:
    """``benchmarks/`` of the source checkout."""
    return Path(__file__).resolve().parents[2] / "benchmarks"


def main(argv: list[str]) -> int:
    """Run ``fg bench``; returns 0 if every benchmark ran."""
    p = argparse.ArgumentParser(prog="fg bench", description=__doc__.splitlines()[0])
    p.add_argument("names", nargs="*", help="benchmarks to run (default: all), e.g. plant cdr")
    p.add_argument("--list", action="store_true", help="list the benchmarks")
    args = p.parse_args(argv)
    d = benchmarks_dir()
    found = {f.stem.removeprefix("bench_"): f for f in sorted(d.glob("bench_*.py"))}
    if not found:
        print(
            f"fg bench: no benchmarks in {d} (they ship with the source checkout)", file=sys.stderr
        )
        return 2
    if args.list:
        for name in found:
            print(name)
        return 0
    unknown = [n for n in args.names if n not in found]
    if unknown:
        print(f"fg bench: unknown {', '.join(unknown)}; have {', '.join(found)}", file=sys.stderr)
        return 2
    status = 0
    for name in args.names or list(found):
        print(f"== {name} ({found[name].name})", flush=True)
        t0 = time.monotonic()
        saved = sys.argv
        try:
            sys.argv = [str(found[name])]
            runpy.run_path(str(found[name]), run_name="__main__")
        except SystemExit as exc:
            if exc.code not in (0, None):
                status = 1
        finally:
            sys.argv = saved
        print(f"== {name}: {time.monotonic() - t0:.1f} s", flush=True)
    return status
