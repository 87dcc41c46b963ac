"""``fg reproduce``: rerun the thesis' experiment families and write the report.

Runs each family's experiments (a bag per run, under ``OUT/bags/<family>/``), then judges
every claim of ``configs/thesis/claims.yaml`` from those bags and writes
``OUT/REPORT.md`` with the figures. A bag already there is kept and not run again, so
``--report-only`` (no runs) or a second call after a failure finishes the job.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    """Run ``fg reproduce``; 0 when the report was written (whatever it says), 2 on bad
    arguments, 1 when a family cannot be judged."""
    from fg_nodes.reproduce import FAMILIES, ReproduceError, reproduce, write_report

    p = argparse.ArgumentParser(prog="fg reproduce", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="the breakaway pushes and NAC only")
    p.add_argument(
        "--only", nargs="+", metavar="FAMILY", help=f"families to run ({', '.join(FAMILIES)})"
    )
    p.add_argument("--jobs", type=int, default=1, help="runs at once, each in its own process")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster whose scheduler is at ADDRESS (tcp://host:port)",
    )
    p.add_argument("--out", type=Path, default=Path("report"), help="report directory")
    p.add_argument(
        "--report-only", action="store_true", help="judge the bags already in OUT, run nothing"
    )
    args = p.parse_args(argv)
    if args.jobs < 1 or args.jobs > (os.cpu_count() or 1) * 4:
        print(f"fg reproduce: --jobs must be 1..{(os.cpu_count() or 1) * 4}", file=sys.stderr)
        return 2
    try:
        if args.report_only:
            path = write_report(args.out, quick=args.quick, only=args.only)
        else:
            path = reproduce(
                args.out,
                quick=args.quick,
                only=args.only,
                jobs=args.jobs,
                scheduler=args.scheduler,
                progress=lambda line: print(line, flush=True),
            )
    except ReproduceError as exc:
        print(f"fg reproduce: {exc}", file=sys.stderr)
        return 2 if "unknown famil" in str(exc) else 1
    text = path.read_text()
    summary = next((ln for ln in text.splitlines() if "claims agree" in ln), "")
    print(f"wrote {path}: {summary}")
    return 0
