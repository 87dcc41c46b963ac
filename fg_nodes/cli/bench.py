"""``fg bench [NAME ...] [--results FILE]``: run the benchmark scripts in ``benchmarks/`` and
print their figures.

Benchmarks print speed and memory figures on this machine; they assert
nothing (targets live here, not in the tests). ``fg bench --list`` names them.
With ``--results FILE`` (``benchmarks/RESULTS.md``) the run is also written as a
report: the machine, each benchmark's output, and the speed goals with the
figure measured for each, met or not, and the profile of the in-process graph
(``fg bench profile``) that shows where its time goes.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import io
import json
import os
import platform
import runpy
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

#: where :func:`record_figure` appends its JSON lines (set by ``fg bench --results``)
FIGURES_ENV = "FG_BENCH_FIGURES"


def benchmarks_dir() -> Path:
    """``benchmarks/`` of the source checkout."""
    return Path(__file__).resolve().parents[2] / "benchmarks"


def record_figure(name: str, value: float, unit: str, samples: list[float] | None = None) -> None:
    """Keep one figure of a benchmark for the results report (a no-op unless
    ``fg bench --results`` runs the benchmark)."""
    path = os.environ.get(FIGURES_ENV)
    if not path:
        return
    row: dict[str, Any] = {"name": name, "value": float(value), "unit": unit}
    if samples is not None:
        row["samples"] = [float(x) for x in samples]
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps(row) + "\n")


@dataclass(frozen=True)
class Goal:
    """A speed goal: ``figure`` compared with ``target`` (``at_most``: lower is better)."""

    text: str
    figure: str
    target: float
    unit: str
    at_most: bool = False

    def verdict(self, figures: dict[str, float]) -> tuple[str, str]:
        """(measured, verdict) for the report."""
        if self.figure not in figures:
            return "not measured", "—"
        v = figures[self.figure]
        met = v <= self.target if self.at_most else v >= self.target
        return f"{v:,.2f} {self.unit}", "met" if met else "not met"


GOALS: tuple[Goal, ...] = (
    Goal(
        "in-process alignment graph, recording on: ≥ 10 000 ticks/s",
        "inproc_alignment_ticks_s",
        10_000.0,
        "ticks/s",
    ),
    Goal(
        "six dds processes, lock-step: ≥ 1 000 ticks/s", "dds_alignment_ticks_s", 1_000.0, "ticks/s"
    ),
    Goal(
        "per-hop latency of our dds runtime ≤ 1.5× two bare cyclonedds endpoints (p50)",
        "hop_ratio_fg_bare",
        1.5,
        "×",
        at_most=True,
    ),
    Goal(
        "per-hop latency below rclpy's (p50 ratio < 1)",
        "hop_ratio_fg_rclpy",
        1.0,
        "×",
        at_most=True,
    ),
    Goal(
        "the plant's substep ≤ 2× MuJoCo's mj_step on a comparable model (contact case)",
        "plant_vs_mujoco_contact",
        2.0,
        "×",
        at_most=True,
    ),
    Goal(
        "recording costs ≤ 10 % of the in-process graph's throughput",
        "recording_cost_pct",
        10.0,
        "%",
        at_most=True,
    ),
    Goal("`fg experiment table2` under a minute", "table2_wall_s", 60.0, "s", at_most=True),
    Goal(
        "`--realtime` six processes keep the 1 kHz deadlines: the plant's missed ticks",
        "realtime_plant_missed_pct",
        0.0,
        "%",
        at_most=True,
    ),
)


class _Tee(io.TextIOBase):
    """Write to the terminal and keep a copy."""

    def __init__(self, out: TextIO) -> None:
        self.out = out
        self.buf = io.StringIO()

    def write(self, s: str) -> int:
        self.out.write(s)
        self.buf.write(s)
        return len(s)

    def flush(self) -> None:
        self.out.flush()


@contextlib.contextmanager
def _captured() -> Iterator[_Tee]:
    tee = _Tee(sys.stdout)
    saved = sys.stdout
    sys.stdout = tee
    try:
        yield tee
    finally:
        sys.stdout = saved


def machine_description() -> list[str]:
    """Lines naming the machine, the interpreter and the numeric libraries."""
    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    mem = ""
    with contextlib.suppress(OSError, ValueError, IndexError):
        kb = int(Path("/proc/meminfo").read_text().split()[1])
        mem = f", {kb / 2**20:.0f} GiB"
    lines = [
        f"- machine: {cpu}, {os.cpu_count()} cores{mem}, {platform.system()} {platform.release()}",
        f"- Python {platform.python_version()} ({sys.executable})",
    ]
    versions = []
    for label, dist in (
        ("numpy", "numpy"),
        ("pinocchio", "pin"),
        ("cyclonedds", "cyclonedds"),
        ("mcap", "mcap"),
        ("mujoco", "mujoco"),
        ("rclpy", "ros-rclpy"),
    ):
        try:
            versions.append(f"{label} {importlib.metadata.version(dist)}")
        except importlib.metadata.PackageNotFoundError:
            continue
    lines.append("- " + ", ".join(versions))
    with contextlib.suppress(OSError):
        load = os.getloadavg()
        lines.append(f"- load average at the start: {load[0]:.2f} (1 min), {load[1]:.2f} (5 min)")
    return lines


def write_results(
    path: Path, outputs: dict[str, str], figures: dict[str, float], started: str
) -> None:
    """Write the results report (markdown) to ``path``."""
    out = [
        "# Benchmark results",
        "",
        f"Written by `fg bench --results {path}` on {started} (UTC). Figures are of this",
        "machine only; the goals are those of the speed issue, judged from the figures below.",
        "",
        *machine_description(),
        "",
        "## Goals",
        "",
        "| goal | measured | verdict |",
        "|---|---|---|",
    ]
    for g in GOALS:
        measured, verdict = g.verdict(figures)
        out.append(f"| {g.text} | {measured} | {verdict} |")
    out += [
        "",
        "What bounds an unmet goal is in the profile below (`fg bench profile`): the time of",
        "one servo tick of the in-process graph, board by board, and the functions it is spent",
        "in. `benchmarks/README.md` reads it.",
        "",
    ]
    for name, text in outputs.items():
        out += [f"## {name}", "", "```", text.rstrip(), "```", ""]
    path.write_text("\n".join(out), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    """Run ``fg bench``; returns 0 if every benchmark ran."""
    p = argparse.ArgumentParser(prog="fg bench", description=__doc__.splitlines()[0])
    p.add_argument("names", nargs="*", help="benchmarks to run (default: all), e.g. plant cdr")
    p.add_argument("--list", action="store_true", help="list the benchmarks")
    p.add_argument(
        "--results", type=Path, metavar="FILE", help="also write the report (RESULTS.md) here"
    )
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
    started = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    figures_file = None
    if args.results is not None:
        figures_file = args.results.with_suffix(".figures.jsonl")
        figures_file.unlink(missing_ok=True)
        os.environ[FIGURES_ENV] = str(figures_file)
    status = 0
    outputs: dict[str, str] = {}
    for name in args.names or list(found):
        print(f"== {name} ({found[name].name})", flush=True)
        t0 = time.monotonic()
        saved = sys.argv
        with _captured() as tee:
            try:
                sys.argv = [str(found[name])]
                runpy.run_path(str(found[name]), run_name="__main__")
            except SystemExit as exc:
                if exc.code not in (0, None):
                    status = 1
            finally:
                sys.argv = saved
        outputs[name] = tee.buf.getvalue()
        print(f"== {name}: {time.monotonic() - t0:.1f} s", flush=True)
    if args.results is not None and figures_file is not None:
        figures: dict[str, float] = {}
        if figures_file.exists():
            for line in figures_file.read_text(encoding="utf-8").splitlines():
                row = json.loads(line)
                figures[row["name"]] = row["value"]
            figures_file.unlink()
        os.environ.pop(FIGURES_ENV, None)
        write_results(args.results, outputs, figures, started)
        print(f"wrote {args.results}")
    return status
