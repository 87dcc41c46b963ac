"""Recorder and host in the alignment graph: every contract topic recorded, bags reproducible."""

from __future__ import annotations

import hashlib
from pathlib import Path

import fg_msgs_py
from fg_nodes.analysis import compute_metrics, load_run
from fg_nodes.bag import BagReader
from fg_nodes.graphs import alignment
from fg_nodes.runtime import SingleThreadedExecutor, stamp_ns
from fg_nodes.runtime.compose import build_nodes
from fg_nodes.runtime.context import create_context

# the lock-step topics of docs/graph.md, one message per 1 ms tick
TICK_TOPICS = (
    "/clock",
    "/plant/encoders",
    "/plant/jr3_raw",
    "/plant/true_joint_states",
    "/plant/true_wrench",
    "/plant/contact_forces",
    "/tf",
    "/joint_states",
    "/servo/motor_torques",
    "/jr3/wrench_sensor",
    "/jr3/wrench",
    "/sequencer/command",
    "/sequencer/fixel_forces",
)


def run(bag: Path, seed: int | None) -> dict[str, object]:
    # the graph leaves out /parameter_events and /rosout: they carry no tick stamp and land
    # at times set by scheduling, so the bag is a function of the experiment only
    graph = alignment({"controller": "nac", "bag_path": str(bag), "max_time": "0.2"})
    ctx = create_context([], shuffle_seed=seed)
    nodes = {n.get_name(): n for n in build_nodes(graph.nodes, ctx)}
    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes.values():
        ex.add_node(n)
    assert ex.spin_until(lambda: bool(getattr(nodes["plant"], "done", False)), 60.0)
    ex.spin_until_idle()
    host = nodes["host"]
    ctx.shutdown()
    return {"host": host, "recorder": nodes["recorder"]}


def test_alignment_bag_complete_and_reproducible(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first = run(tmp_path / "a" / "bag", None)
    run(tmp_path / "b" / "bag", 11)
    rec = first["recorder"]
    assert rec.stats.late == 0 and rec.stats.serialize_errors == 0  # type: ignore[attr-defined]
    info = BagReader(tmp_path / "a" / "bag").info()
    counts = {t.name: t.message_count for t in info.topics}
    for topic in TICK_TOPICS:
        assert counts.get(topic) == 201, topic  # ticks 0..200
    assert counts.get("/robot_description") == 1
    assert counts.get("/sequencer/status", 0) > 0
    for _topic, type_name, t, data in BagReader(tmp_path / "a" / "bag").messages(["/jr3/wrench"]):
        assert stamp_ns(fg_msgs_py.deserialize(data, type_name).header.stamp) == t
    digest = [
        hashlib.sha256((tmp_path / d / "bag" / "bag_0.mcap").read_bytes()).hexdigest()
        for d in ("a", "b")
    ]
    assert digest[0] == digest[1]
    # the host pushed its configuration and no board refused it
    host = first["host"]
    assert host.pushes and all(p.successful for p in host.pushes)  # type: ignore[attr-defined]
    m = compute_metrics(load_run(tmp_path / "a" / "bag"))
    assert m.duration_s == 0.2 and m.first_contact_s is None  # still approaching at 0.2 s
