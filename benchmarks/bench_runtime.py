"""Runtime seam speed: lock-step ticks per second (toy graph, the full alignment graph), inproc
and over dds, and message dispatch on inproc.

Prints figures, asserts nothing: ``python benchmarks/bench_runtime.py`` or ``fg bench runtime``.
"""

from __future__ import annotations

import time

from fg_msgs_py.std_msgs.msg import String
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


def alignment_ticks_per_second(processes: bool, sim_s: float = 3.0) -> float:
    """Plant ticks per second of the whole alignment graph (NAC), after its first 0.5 s.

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
            "nac",
            bag_path=Path(tmp) / "bag",
            max_time_s=sim_s,
            processes=processes,
            progress=progress,
        )
    steady = [(w, t) for w, t in marks if t >= 0.5]
    if len(steady) < 2:
        return 0.0
    (w0, t0), (w1, t1) = steady[0], steady[-1]
    return (t1 - t0) / 1e-3 / (w1 - w0)


if __name__ == "__main__":
    print(f"inproc lock-step toy graph: {lockstep_ticks_per_second():,.0f} ticks/s")
    print(f"dds lock-step toy graph (2 processes): {dds_lockstep_ticks_per_second():,.0f} ticks/s")
    print(f"inproc publish -> callback: {dispatch_per_second():,.0f} messages/s")
    inproc = alignment_ticks_per_second(processes=False)
    print(f"inproc alignment graph (6 nodes, 1 process): {inproc:,.0f} ticks/s")
    dds = alignment_ticks_per_second(processes=True)
    print(f"dds alignment graph (6 processes): {dds:,.0f} ticks/s")
