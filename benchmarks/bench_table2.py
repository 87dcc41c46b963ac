"""Wall time of ``fg experiment table2`` (the thesis' Table II: ten alignments) on this machine.

Runs the command as a user would, one run at a time and with ``--jobs`` runs at once
(default: the machine's cores), into a temporary directory. Figures only:
``python benchmarks/bench_table2.py [--jobs N]`` or ``fg bench table2`` (several minutes).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fg_nodes.cli.bench import record_figure


def wall_seconds(jobs: int) -> float:
    """Seconds of wall time of one ``fg experiment table2 --jobs JOBS``."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable,
            "-m",
            "fg_nodes",
            "experiment",
            "table2",
            "--out",
            str(Path(tmp) / "t2"),
            "--jobs",
            str(jobs),
        ]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return time.perf_counter() - t0


def main() -> int:
    """Print the two wall times; returns 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="runs at once")
    args = ap.parse_args()
    one = wall_seconds(1)
    record_figure("table2_wall_s_serial", one, "s")
    print(f"fg experiment table2, one run at a time: {one:.0f} s")
    if args.jobs > 1:
        par = wall_seconds(args.jobs)
        record_figure("table2_wall_s", par, "s")
        print(f"fg experiment table2 --jobs {args.jobs}: {par:.0f} s")
    else:
        record_figure("table2_wall_s", one, "s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
