"""Runtime seam speed: lock-step ticks per second (toy graph, the full alignment graph, the
mobile robot paper's ddc, contact_insert and cooperative graphs), inproc and over dds,
message dispatch on inproc, and what recording costs.

The alignment graph's figures are the median of ``--repeat`` runs (min and max beside it)
and its real-time factor at the 1 kHz servo. Prints figures, asserts nothing:
``python benchmarks/bench_runtime.py [--repeat N] [--seconds S] [--no-dds]`` or
``fg bench runtime``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from fg_msgs_py.std_msgs.msg import String
from fg_nodes.cli.bench import record_figure
from fg_nodes.examples.toy_lockstep import ToyController, ToyPlant
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node


def lockstep_ticks_per_second(ticks: int = 20_000) -> float:
    """Plant ticks per second of the toy plant + controller (controller every tick)."""
    ctx = create_context([])
    plant = ToyPlant(
        context=ctx,
        cli_args=["--ros-args", "-p", f"ticks:={ticks}", "-p", "controller_period_ticks:=1"],
    )
    ctrl = ToyController(context=ctx, cli_args=["--ros-args", "-p", "period_ticks:=1"])
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(plant)
    ex.add_node(ctrl)
    t0 = time.perf_counter()
    ex.spin_until_idle()
    dt = time.perf_counter() - t0
    ctx.shutdown()
    return ticks / dt


def dispatch_per_second(count: int = 100_000) -> float:
    """Publish + callback round trips per second between two nodes in one process."""
    ctx = create_context([])
    a, b = Node("a", context=ctx), Node("b", context=ctx)
    got = [0]
    b.create_subscription(String, "t", lambda m: got.__setitem__(0, got[0] + 1), 10)
    pub = a.create_publisher(String, "t", 10)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(a)
    ex.add_node(b)
    msg = String(data="x")
    t0 = time.perf_counter()
    for _ in range(count):
        pub.publish(msg)
        ex.spin_once(timeout_sec=0)
    dt = time.perf_counter() - t0
    ctx.shutdown()
    assert got[0] == count
    return count / dt


def dds_lockstep_ticks_per_second(ticks: int = 2000) -> float:
    """Plant ticks per second of the toy graph with plant and controller in two dds processes."""
    import os
    import subprocess
    import sys

    from fg_msgs_py.sensor_msgs.msg import JointState
    from fg_nodes.runtime.qos import qos_profile_lockstep

    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 200))
    ctx = create_context([], backend="dds")
    watch = Node("bench_watch", context=ctx, start_parameter_services=False)
    stamps: list[float] = []
    watch.create_subscription(
        JointState, "/toy/state", lambda m: stamps.append(time.perf_counter()), qos_profile_lockstep
    )
    run = [sys.executable, "-m", "fg_nodes", "run", "--backend", "dds"]
    ctrl = subprocess.Popen([*run, "toy_controller", "--ros-args", "-p", "period_ticks:=1"])
    plant = subprocess.Popen(
        [
            *run,
            "toy_plant",
            "--ros-args",
            "-p",
            f"ticks:={ticks}",
            "-p",
            "controller_period_ticks:=1",
        ]
    )
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(watch)
    ex.spin_until(lambda: len(stamps) > ticks, timeout_sec=300)
    for p in (plant, ctrl):
        p.terminate()
        p.wait(timeout=20)
    ctx.shutdown()
    n = len(stamps) - 1
    return n / (stamps[-1] - stamps[0]) if n > 0 else 0.0


def alignment_ticks_per_second(
    processes: bool, sim_s: float = 3.0, controller: str = "nac"
) -> float:
    """Plant ticks per second of the whole alignment graph, after its first 0.5 s
    (the boards' start-up), with the recorder writing its bag.

    ``processes``: six dds processes (``fg experiment alignment --processes``), else inproc.
    """
    import os
    import tempfile
    from pathlib import Path

    from fg_nodes.experiment import run_alignment

    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + (os.getpid() * 3) % 200))
    marks: list[tuple[float, float]] = []

    def progress(t: float, status: object) -> None:
        marks.append((time.perf_counter(), t))

    with tempfile.TemporaryDirectory() as tmp:
        run_alignment(
            controller,
            bag_path=Path(tmp) / "bag",
            max_time_s=sim_s,
            processes=processes,
            progress=progress,
        )
    return _steady_rate(marks)


def paper_graph_ticks_per_second(name: str, sim_s: float = 3.0) -> float:
    """Ticks per second of wall time of a whole in-process run (start-up included, the
    recorder writing its bag) of the mobile robot paper's graph ``name`` (``ddc``,
    ``contact_insert``, ``cooperative``)."""
    import tempfile
    from pathlib import Path

    from fg_nodes.graphs import get_graph
    from fg_nodes.runtime.compose import run_until_idle

    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bag"
        wall = run_until_idle(get_graph(name, {"max_time": repr(sim_s), "bag_path": str(bag)}))
    return sim_s * 1000.0 / wall


def alignment_callbacks_per_tick(sim_s: float = 1.0) -> float:
    """Subscription callbacks the in-process alignment graph runs per plant tick, the
    recorder's included (each one a message delivered through the runtime)."""
    import tempfile
    from pathlib import Path

    from fg_nodes.graphs import alignment
    from fg_nodes.runtime import context as ctxmod
    from fg_nodes.runtime.compose import run_until_idle

    count = [0]
    run = ctxmod.QueuedSubscription._run

    def counted(self: ctxmod.QueuedSubscription) -> None:
        count[0] += 1
        run(self)

    ctxmod.QueuedSubscription._run = counted  # type: ignore[method-assign]
    try:
        with tempfile.TemporaryDirectory() as tmp:
            args = {"controller": "nac", "max_time": repr(sim_s), "bag_path": str(Path(tmp) / "b")}
            run_until_idle(alignment(args))
    finally:
        ctxmod.QueuedSubscription._run = run  # type: ignore[method-assign]
    return count[0] / (sim_s * 1000.0 + 1.0)


def _steady_rate(marks: list[tuple[float, float]]) -> float:
    """Ticks (1 ms) per wall second between the first and last (wall s, sim s) mark after
    0.5 s of simulated time."""
    steady = [(w, t) for w, t in marks if t >= 0.5]
    if len(steady) < 2:
        return 0.0
    (w0, t0), (w1, t1) = steady[0], steady[-1]
    return (t1 - t0) / 1e-3 / (w1 - w0)


def unrecorded_alignment_ticks_per_second(sim_s: float = 3.0, controller: str = "nac") -> float:
    """As :func:`alignment_ticks_per_second` in one process, without the recorder node."""
    from fg_msgs_py.rosgraph_msgs.msg import Clock
    from fg_nodes.graphs import alignment
    from fg_nodes.runtime.clock import stamp_ns
    from fg_nodes.runtime.compose import build_nodes

    graph = alignment({"controller": controller, "max_time": str(sim_s), "bag_path": "unused"})
    specs = [s for s in graph.nodes if s.executable != "recorder"]
    ctx = create_context([])
    marks: list[tuple[float, float]] = []
    try:
        nodes = build_nodes(specs, ctx)
        watch = Node("bench_watch", context=ctx, start_parameter_services=False)
        watch.create_subscription(
            Clock,
            "/clock",
            lambda m: marks.append((time.perf_counter(), stamp_ns(m.clock) / 1e9)),
            10,
        )
        ex = SingleThreadedExecutor(context=ctx)
        for node in [*nodes, watch]:
            ex.add_node(node)
        ex.spin_until_idle()
    finally:
        ctx.shutdown()
    return _steady_rate(marks)


def realtime_plant_timing(rtf: float = 1.0, sim_s: float = 2.0) -> tuple[float, str]:
    """``fg experiment alignment --realtime --rtf RTF`` (six processes on wall-clock
    timers): the share of the plant's tick slots it missed (%) and its timing line."""
    import os
    import re
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable, "-m", "fg_nodes", "experiment", "alignment", "--realtime",
            "--rtf", str(rtf), "--max-time", str(sim_s), "--bag", str(Path(tmp) / "rt"),
            "--no-plots", "--quiet",
        ]  # fmt: skip
        env = {**os.environ, "FG_BACKEND": "dds"}
        out = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600).stdout
    line = next((ln for ln in out.splitlines() if ln.startswith("plant:")), "")
    m = re.search(r"missed (\d+) of (\d+) ticks", line)
    missed = 100.0 * int(m.group(1)) / int(m.group(2)) if m and int(m.group(2)) else math.nan
    return missed, line.removeprefix("plant:").strip()


def _stats(values: list[float]) -> str:
    """``median (min–max, ×RTF)`` of ticks/s figures: the real-time factor at the 1 kHz servo."""
    values = sorted(values)
    med = statistics.median(values)
    return (
        f"{med:,.0f} ticks/s (min {values[0]:,.0f}, max {values[-1]:,.0f} over {len(values)};"
        f" {med / 1000.0:.2f}x real time)"
    )


def main() -> int:
    """Print the figures (median of ``--repeat`` runs, min and max); returns 0."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3, help="runs per figure (median reported)")
    ap.add_argument("--seconds", type=float, default=3.0, help="simulated s per graph run")
    ap.add_argument("--no-dds", action="store_true", help="skip the multi-process figures")
    args = ap.parse_args()
    k = max(1, args.repeat)
    toy = lockstep_ticks_per_second()
    record_figure("inproc_toy_ticks_s", toy, "ticks/s")
    print(f"inproc lock-step toy graph: {toy:,.0f} ticks/s")
    if not args.no_dds:
        dds_toy = dds_lockstep_ticks_per_second()
        record_figure("dds_toy_ticks_s", dds_toy, "ticks/s")
        print(f"dds lock-step toy graph (2 processes): {dds_toy:,.0f} ticks/s")
    rate = dispatch_per_second()
    record_figure("inproc_dispatch_s", rate, "messages/s")
    print(f"inproc publish -> callback: {rate:,.0f} messages/s")
    rec = [alignment_ticks_per_second(False, args.seconds) for _ in range(k)]
    bare = [unrecorded_alignment_ticks_per_second(args.seconds) for _ in range(k)]
    record_figure("inproc_alignment_ticks_s", statistics.median(rec), "ticks/s", rec)
    record_figure("inproc_unrecorded_ticks_s", statistics.median(bare), "ticks/s", bare)
    print(f"inproc alignment graph (6 nodes, 1 process): {_stats(rec)}")
    print(f"inproc alignment graph without the recorder (5 nodes): {_stats(bare)}")
    for name, nodes in (("ddc", 3), ("contact_insert", 4), ("cooperative", 7)):
        runs = [paper_graph_ticks_per_second(name, args.seconds) for _ in range(k)]
        record_figure(f"inproc_{name}_ticks_s", statistics.median(runs), "ticks/s", runs)
        print(f"inproc {name} graph ({nodes} nodes, whole run): {_stats(runs)}")
    cost = 100.0 * (1.0 - statistics.median(rec) / statistics.median(bare))
    record_figure("recording_cost_pct", cost, "%")
    print(f"recording costs {cost:.0f} % of the in-process graph's throughput")
    # the runtime's own floor: every message a tick delivers costs a publish and a callback
    # even when the boards do nothing with it
    per_tick = alignment_callbacks_per_tick()
    ceiling = rate / per_tick
    record_figure("inproc_callbacks_per_tick", per_tick, "callbacks")
    record_figure("inproc_runtime_ceiling_ticks_s", ceiling, "ticks/s")
    print(
        f"inproc bound: {per_tick:.1f} callbacks a tick at {1e6 / rate:.1f} µs each (publish"
        f" -> callback): at most {ceiling:,.0f} ticks/s with boards that cost nothing"
    )
    if not args.no_dds:
        dds = [alignment_ticks_per_second(True, args.seconds) for _ in range(k)]
        record_figure("dds_alignment_ticks_s", statistics.median(dds), "ticks/s", dds)
        print(f"dds alignment graph (6 processes): {_stats(dds)}")
        # a tick waits for the chain plant -> JR3 board -> sequencer -> servo board -> plant:
        # four hops, each as long as one of the toy graph's two (its boards do next to
        # nothing), and the boards' own work in turn
        hop_s = 1.0 / (2.0 * dds_toy)
        boards_s = 1.0 / statistics.median(bare)
        record_figure("dds_hop_ms", hop_s * 1e3, "ms")
        print(
            f"dds bound: 4 hops a tick at {hop_s * 1e3:.2f} ms (toy graph) allow at most"
            f" {1.0 / (4 * hop_s):,.0f} ticks/s; with the boards' {boards_s * 1e3:.2f} ms a"
            f" tick (in process, no recorder) in turn, {1.0 / (4 * hop_s + boards_s):,.0f}"
        )
        missed, line = realtime_plant_timing()
        record_figure("realtime_plant_missed_pct", missed, "%")
        print(f"realtime alignment graph at 1 kHz (6 processes), the plant: {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
