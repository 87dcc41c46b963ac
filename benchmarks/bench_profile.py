"""Where the in-process alignment graph's time goes: one servo tick, board by board.

Runs the NAC alignment for ``--seconds`` of simulated time under cProfile and prints
the wall time per tick spent in each board's callbacks (the plant, JR3, sequencer and
servo boards' ticks, the recorder's messages, the host), what is left for the runtime
(queues, lock-step, dispatch), and the functions with the most time of their own.
cProfile's overhead falls on Python calls, so the shares are of a slowed run; their
order is what the profile is for. ``--out FILE`` keeps the full listing. Figures only:
``python benchmarks/bench_profile.py [--seconds S] [--out FILE]`` or ``fg bench profile``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import tempfile
import time
from pathlib import Path

from fg_nodes.cli.bench import record_figure
from fg_nodes.experiment import run_alignment

#: (label, (file suffix, function)) of each board's entry points
BOARDS: tuple[tuple[str, tuple[str, str]], ...] = (
    ("plant", ("boards/plant.py", "_tick")),
    ("sequencer", ("boards/sequencer.py", "_tick")),
    ("jr3 board", ("boards/jr3_board.py", "_tick")),
    ("servo board", ("boards/servo_board.py", "_tick")),
    ("recorder", ("boards/recorder.py", "_on_message")),
)


def main() -> int:
    """Profile one run and print the breakdown; returns 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated s")
    ap.add_argument("--out", type=Path, help="write the full profile listing here")
    args = ap.parse_args()
    prof = cProfile.Profile()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        prof.enable()
        run_alignment("nac", bag_path=Path(tmp) / "bag", max_time_s=args.seconds)
        prof.disable()
        wall = time.perf_counter() - t0
    st = pstats.Stats(prof)
    ticks = args.seconds / 1e-3
    stats = st.stats  # type: ignore[attr-defined]
    spin = sum(
        v[3]
        for (f, _, fn), v in stats.items()
        if f.endswith("runtime/executors.py") and fn == "spin_until_idle"
    )
    print(f"NAC alignment, {args.seconds:g} s simulated, {wall:.1f} s wall under cProfile")
    print(f"{'part':<34}{'ms per tick':>12}{'share':>8}")
    total = 0.0
    for label, (suffix, fn) in BOARDS:
        t = sum(v[3] for (f, _, name), v in stats.items() if f.endswith(suffix) and name == fn)
        total += t
        record_figure(f"profile_{label.replace(' ', '_')}_ms", 1e3 * t / ticks, "ms/tick")
        print(f"{label:<34}{1e3 * t / ticks:>12.3f}{100 * t / spin:>7.0f}%")
    rest = spin - total
    print(
        f"{'runtime, host and the rest':<34}{1e3 * rest / ticks:>12.3f}{100 * rest / spin:>7.0f}%"
    )
    print(f"{'the graph (executor spin)':<34}{1e3 * spin / ticks:>12.3f}{100:>7.0f}%")
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(25)
    lines = [ln for ln in buf.getvalue().splitlines() if ln.strip()]
    head = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
    print("most time of their own (s over the run):")
    root = str(Path(__file__).resolve().parents[1]) + "/"
    for ln in lines[head : head + 26]:
        print("  " + ln.replace(root, ""))
    if args.out is not None:
        full = io.StringIO()
        pstats.Stats(prof, stream=full).sort_stats("cumulative").print_stats(80)
        args.out.write_text(full.getvalue().replace(root, ""), encoding="utf-8")
        print(f"full profile: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
