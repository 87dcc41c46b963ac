"""Recorder board in an inproc graph: bag content, log times, decimation, determinism, closing."""

from __future__ import annotations

import hashlib
import time
from pathlib import Path
from typing import Any

import pytest
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader as RosbagsReader

import fg_msgs_py
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_nodes.bag import BagReader
from fg_nodes.bag.metadata import load_metadata
from fg_nodes.boards.recorder import (
    Recorder,
    RecorderError,
    default_bag_path,
    message_log_time_ns,
)
from fg_nodes.examples.talker import Talker
from fg_nodes.examples.toy_lockstep import ToyController, ToyPlant
from fg_nodes.runtime import (
    Node,
    SingleThreadedExecutor,
    qos_profile_lockstep,
    stamp_ns,
    time_msg,
)
from fg_nodes.runtime.context import Context, create_context

TOY = ["/toy/force", "/toy/state"]


def toy_graph(
    bag: Path,
    *,
    seed: int | None = None,
    ticks: int = 300,
    rec_args: tuple[str, ...] = (),
    recorder_first: bool = True,
) -> tuple[Context, SingleThreadedExecutor, Recorder, ToyPlant]:
    ctx = create_context([], shuffle_seed=seed)
    args = ["--ros-args", "-p", f"bag_path:={bag}", *rec_args]
    rec = Recorder(context=ctx, cli_args=args) if recorder_first else None
    plant = ToyPlant(context=ctx, cli_args=["--ros-args", "-p", f"ticks:={ticks}"])
    ctrl = ToyController(context=ctx)
    if rec is None:
        rec = Recorder(context=ctx, cli_args=args)
    ex = SingleThreadedExecutor(context=ctx)
    for n in (rec, plant, ctrl):
        ex.add_node(n)
    return ctx, ex, rec, plant


def record_toy(bag: Path, **kw: Any) -> Recorder:
    ctx, ex, rec, plant = toy_graph(bag, **kw)
    ex.spin_until_idle()
    assert plant.done
    ctx.shutdown()
    assert not rec.is_open
    return rec


def mcap_file(bag: Path) -> Path:
    return bag / f"{bag.name}_0.mcap"


def test_bag_readable_with_definitions_and_stamp_log_times(tmp_path: Path) -> None:
    bag = tmp_path / "run"
    rec = record_toy(bag, rec_args=("-p", "topics:=[/toy/state, /toy/force]"))
    assert rec.stats.serialize_errors == 0 and rec.stats.late == 0
    with RosbagsReader(bag) as r:
        conns = {c.topic: c for c in r.connections}
        assert sorted(conns) == TOY
        assert conns["/toy/state"].msgtype == "sensor_msgs/msg/JointState"
        assert conns["/toy/force"].msgtype == "geometry_msgs/msg/WrenchStamped"
        rows = [(c.topic, t, bytes(d)) for c, t, d in r.messages()]
    assert len(rows) == 301 + 61  # plant ticks 0..300, controller every 5th tick
    times = [t for _c, t, _d in rows]
    assert times == sorted(times)
    for topic, t, data in rows:
        msg = fg_msgs_py.deserialize(data, conns[topic].msgtype)
        assert stamp_ns(msg.header.stamp) == t  # log time = the message's stamp
    state_times = [t for c, t, _d in rows if c == "/toy/state"]
    assert state_times == [k * 1_000_000 for k in range(301)]
    with open(mcap_file(bag), "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None
        for ch in summary.channels.values():
            schema = summary.schemas[ch.schema_id]
            assert schema.encoding == "ros2msg"
            assert schema.data.decode() == fg_msgs_py.msgdef(schema.name)
            assert ch.metadata["topic_type_hash"] == fg_msgs_py.type_hash(schema.name)
            assert "transient_local" in ch.metadata["offered_qos_profiles"]
        assert sum(1 for _ in reader.iter_messages()) == len(rows)


def test_every_topic_by_default(tmp_path: Path) -> None:
    rec = record_toy(tmp_path / "all")
    names = {t.name for t in BagReader(tmp_path / "all").info().topics}
    assert set(TOY) <= names and "/parameter_events" in names
    # subscribed to every topic; its own /diagnostics stays empty when all goes well
    assert set(rec.topics) == names | {"/diagnostics"}


def test_decimation_keeps_every_nth(tmp_path: Path) -> None:
    bag = tmp_path / "dec"
    record_toy(bag, rec_args=("-p", "decimation:=20", "-p", "exclude:=[/parameter_events]"))
    got: dict[str, list[int]] = {}
    for topic, _type, t, _data in BagReader(bag):
        got.setdefault(topic, []).append(t)
    assert got["/toy/state"] == [k * 1_000_000 for k in range(0, 301, 20)]
    assert got["/toy/force"] == [k * 5_000_000 for k in range(0, 61, 20)]


def digest(bag: Path) -> str:
    return hashlib.sha256(
        mcap_file(bag).read_bytes() + (bag / "metadata.yaml").read_bytes()
    ).hexdigest()


@pytest.mark.parametrize("seed", [None, 1, 7])
def test_byte_identical_across_runs_and_callback_orders(tmp_path: Path, seed: int | None) -> None:
    ref_dir, run_dir = tmp_path / "ref", tmp_path / "run"
    ref_dir.mkdir()
    run_dir.mkdir()
    args = ("-p", "topics:=[/toy/state, /toy/force]", "-p", "reorder_window:=0.02")
    record_toy(ref_dir / "bag", rec_args=args)
    record_toy(run_dir / "bag", seed=seed, rec_args=args, recorder_first=seed != 7)
    assert digest(run_dir / "bag") == digest(ref_dir / "bag")


def test_late_joiner_gets_transient_local_history(tmp_path: Path) -> None:
    ctx = create_context([])
    plant = ToyPlant(context=ctx, cli_args=["--ros-args", "-p", "ticks:=100"])
    ctrl = ToyController(context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(plant)
    ex.add_node(ctrl)
    ex.spin_until_idle()
    assert plant.done
    rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={tmp_path / 'b'}"])
    ex.add_node(rec)
    ex.spin_until_idle()
    ctx.shutdown()
    times = [t for topic, _ty, t, _d in BagReader(tmp_path / "b") if topic == "/toy/state"]
    assert times == [k * 1_000_000 for k in range(101)]


def test_topic_appearing_late_is_recorded(tmp_path: Path) -> None:
    ctx, ex, rec, _plant = toy_graph(tmp_path / "late", rec_args=("-p", "discovery_every:=10"))
    ex.spin_until_idle()
    assert "/chatter" not in rec.topics
    talker = Talker(context=ctx, cli_args=["--ros-args", "-p", "period:=0.005"])
    ex.add_node(talker)
    assert ex.spin_until(lambda: rec.topics.get("/chatter") is not None, 5.0)
    assert ex.spin_until(lambda: rec.topics["/chatter"].received >= 3, 5.0)
    ctx.shutdown()
    data = [d for topic, _ty, _t, d in BagReader(tmp_path / "late") if topic == "/chatter"]
    assert len(data) >= 3
    assert fg_msgs_py.deserialize(data[0], "std_msgs/msg/String").data.startswith("hello ")


def test_unserializable_message_counted_rest_unaffected(tmp_path: Path) -> None:
    ctx = create_context([])
    pub_node = Node("src", context=ctx)
    pub = pub_node.create_publisher(JointState, "/probe", qos_profile_lockstep)
    rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={tmp_path / 'e'}"])
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(pub_node)
    ex.add_node(rec)
    for k in range(5):
        msg = JointState(name=["j1"], position=[float("nan") if k == 1 else 0.1 * k])
        if k == 3:  # a wrong type put into the field's list after assignment
            msg.position.append("not a number")  # type: ignore[arg-type]
        msg.header.stamp = time_msg(k * 1_000_000)
        pub.publish(msg)
    ex.spin_until_idle()
    ctx.shutdown()
    assert rec.stats.serialize_errors == 1
    times = [t for topic, _ty, t, _d in BagReader(tmp_path / "e") if topic == "/probe"]
    assert times == [0, 1_000_000, 2_000_000, 4_000_000]
    assert rec.diagnostics.history == [(1, "unserializable messages on /probe left out")]
    # the recorder's own report is in the bag too
    diag = [d for topic, _ty, _t, d in BagReader(tmp_path / "e") if topic == "/diagnostics"]
    status = fg_msgs_py.deserialize(diag[0], "diagnostic_msgs/msg/DiagnosticArray").status[0]
    assert status.name == "recorder" and "/probe" in status.message


def test_refuses_existing_bag_path(tmp_path: Path) -> None:
    (tmp_path / "exists").mkdir()
    ctx = create_context([])
    with pytest.raises(RecorderError, match="exists"):
        Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={tmp_path / 'exists'}"])
    assert not any(n.get_name() == "recorder" for n in ctx.nodes)
    ctx.shutdown()


def test_zstd_and_clean_close_on_destroy(tmp_path: Path) -> None:
    ctx, ex, rec, _plant = toy_graph(
        tmp_path / "z", rec_args=("-p", "storage_compression:=zstd", "-p", "flush_period:=0.05")
    )
    ex.spin_until_idle()
    rec.destroy_node()
    assert not rec.is_open
    md = load_metadata(tmp_path / "z")
    info = BagReader(tmp_path / "z").info()  # complete: no recovery needed
    assert not info.recovered and info.message_count == md.message_count == rec.stats.written
    with open(mcap_file(tmp_path / "z"), "rb") as fh:
        summary = make_reader(fh).get_summary()
        assert summary is not None
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
    ctx.shutdown()


def test_default_bag_path_and_log_time_rules() -> None:
    p = default_bag_path("alignment nac", now_s=0.0)
    assert p == Path("bags") / "1970_01_01-00_00_00_alignment_nac"
    from fg_msgs_py.rosgraph_msgs.msg import Clock
    from fg_msgs_py.std_msgs.msg import String
    from fg_msgs_py.views import MotorTorques

    assert message_log_time_ns(Clock(clock=time_msg(42))) == 42
    assert message_log_time_ns(MotorTorques(stamp_ns=7, tau=(0.0, 0.0, 0.0)).to_msg()) == 7
    assert message_log_time_ns(String(data="x")) is None


def test_time_base_receive_and_unstamped_fallback(tmp_path: Path) -> None:
    for base in ("stamp", "receive"):
        ctx = create_context([])
        rec = Recorder(
            context=ctx,
            cli_args=[
                "--ros-args",
                "-p",
                f"bag_path:={tmp_path / base}",
                "-p",
                f"time_base:={base}",
            ],
        )
        talker = Talker(context=ctx, cli_args=["--ros-args", "-p", "period:=0.002"])
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(rec)
        ex.add_node(talker)
        t0 = time.time_ns()
        assert ex.spin_until(lambda r=rec: r.topics.get("/chatter") is not None, 5.0)
        assert ex.spin_until(lambda r=rec: r.topics["/chatter"].received >= 5, 5.0)
        ctx.shutdown()
        times = [t for topic, _ty, t, _d in BagReader(tmp_path / base) if topic == "/chatter"]
        assert len(times) >= 5 and times == sorted(times)
        if base == "stamp":  # no stamps and no sim time: the newest stamp seen, here none
            assert set(times) == {0}
        else:  # the node clock (wall time without use_sim_time) when received
            assert t0 <= times[0] <= times[-1] <= time.time_ns()


def test_write_failure_stops_recording_and_keeps_the_bag(tmp_path: Path) -> None:
    # every message written as soon as a later one comes (no window, no wait for the
    # controller's /toy/force, which has stopped)
    args = ("-p", "reorder_window:=0.0", "-p", "lag_limit:=0.0")
    ctx, ex, rec, _plant = toy_graph(tmp_path / "full", ticks=100, rec_args=args)
    ex.spin_until_idle()
    writer = rec._writer
    assert writer is not None
    written = rec.stats.written
    assert written > 100

    def disk_full(*_a: object, **_k: object) -> None:
        raise OSError(28, "No space left on device")

    writer.write = disk_full  # type: ignore[method-assign]
    pub = ctx.nodes[0].create_publisher(JointState, "/toy/state", qos_profile_lockstep)
    for k in (101, 102):
        msg = JointState(name=["x"], position=[0.0], velocity=[0.0])
        msg.header.stamp = time_msg(k * 1_000_000)
        pub.publish(msg)
    ex.spin_until_idle()
    assert rec.stats.write_errors == 1 and not rec.is_open
    ctx.shutdown()
    info = BagReader(tmp_path / "full").info()  # closed cleanly with what was written
    assert info.message_count == written and not info.recovered


def test_end_time_cuts_the_run_and_drops_what_is_buffered_past_it(tmp_path: Path) -> None:
    from fg_nodes.runtime import Parameter

    # a 0.5 s reorder window keeps recent ticks buffered when end_time is lowered
    ctx, ex, rec, plant = toy_graph(tmp_path / "bag", ticks=300)
    ex.spin_until(lambda: plant.sync.ticks_fired > 200, 30)
    assert rec.set_parameters([Parameter("end_time", value=0.15)])[0].successful
    ex.spin_until_idle()
    ctx.shutdown()
    stamps = [m.log_time_ns for m in BagReader(tmp_path / "bag") if m.topic in TOY]
    assert stamps and max(stamps) == 150_000_000
    assert rec.stats.after_end > 0


def test_the_recording_is_complete_once_each_paced_topic_passed_the_end(tmp_path: Path) -> None:
    """``through_end``: every topic at the graph's pace has a message from after ``end_time``
    (per topic, delivery is in order); a slower topic whose next message at its pace falls
    after the end does not hold it up. It is reported once on ``/diagnostics``."""
    from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
    from fg_nodes.boards._common import QOS_DIAGNOSTICS
    from fg_nodes.boards.recorder import END_LOOKBACK_NS, through_end_reports
    from fg_nodes.runtime import Parameter

    ctx = create_context([])
    args = ["--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}", "-p", "exclude:=[/diagnostics]"]
    rec = Recorder(context=ctx, cli_args=args)  # /diagnostics, silent, would hold it end_grace
    src = Node("pub", context=ctx)
    paced = src.create_publisher(JointState, "/paced", qos_profile_lockstep)
    quiet = src.create_publisher(JointState, "/quiet", qos_profile_lockstep)
    reports: list[DiagnosticArray] = []
    src.create_subscription(DiagnosticArray, "/diagnostics", reports.append, QOS_DIAGNOSTICS)
    rec.discover()
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    ex.add_node(src)

    def send(pub: Any, t_ns: int) -> None:
        js = JointState(name=["j1"], position=[0.0])
        js.header.stamp = time_msg(t_ns)
        pub.publish(js)
        ex.spin_until_idle()

    end = 100_000_000
    send(quiet, end - 12 * END_LOOKBACK_NS)  # every 8 lookbacks: its next is after the end
    send(quiet, end - 4 * END_LOOKBACK_NS)
    for k in range(95, 101):
        send(paced, k * 1_000_000)
    assert not rec.through_end()  # no end yet
    assert rec.set_parameters([Parameter("end_time", value=end / 1e9 + 0.5)])[0].successful
    assert not rec.through_end()  # an end the graph has not reached
    assert rec.set_parameters([Parameter("end_time", value=end / 1e9)])[0].successful
    assert not rec.through_end()  # /paced published at the end: one more is due
    send(paced, end + 1_000_000)
    assert rec.through_end()

    def completions() -> list[int]:
        return [e for arr in reports for e in through_end_reports(arr)]

    assert completions() == [end]
    send(paced, end + 2_000_000)
    assert completions() == [end]  # reported once
    ctx.shutdown()
    bag = list(BagReader(tmp_path / "bag"))
    assert max(m.log_time_ns for m in bag if m.topic == "/paced") == end
    # what came after the end told, but is not in the bag; nor is the report, made after it
    assert all(m.log_time_ns <= end for m in bag)


def test_queued_messages_are_drained_into_the_bag_and_a_signal_does_not_cut_the_close(
    tmp_path: Path,
) -> None:
    from fg_nodes.boards import recorder as recmod

    ctx = create_context([])
    rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}"])
    talker = Node("pub", context=ctx)
    pub = talker.create_publisher(JointState, "/drained", qos_profile_lockstep)
    rec.discover()
    for k in range(20):  # queued for the recorder, never spun
        js = JointState(name=["j1"], position=[float(k)])
        js.header.stamp = time_msg(k * 1_000_000)
        pub.publish(js)
    recmod._Guard.pending = "SIGINT"  # as if a second Ctrl-C came during shutdown
    rec.destroy_node()
    assert not rec.is_open and recmod._Guard.pending is None
    got = [m.log_time_ns for m in BagReader(tmp_path / "bag") if m.topic == "/drained"]
    assert got == [k * 1_000_000 for k in range(20)]
    ctx.shutdown()


def test_missing_parent_directories_are_made(tmp_path: Path) -> None:
    ctx = create_context([])
    bag = tmp_path / "a" / "b" / "bag"
    rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={bag}"])
    rec.destroy_node()
    assert (bag / "metadata.yaml").is_file()
    ctx.shutdown()


def _late_recorder_graph(tmp_path: Path, topics: int, ticks: int) -> tuple[Any, Any, Any]:
    """Publishers that have published ``ticks`` ms of messages (transient local) before a
    recorder with ``end_time`` 0.1 s and ``exit_when_complete`` comes up."""
    ctx = create_context([])
    src = Node("pub", context=ctx)
    pubs = [
        src.create_publisher(JointState, f"/backlog_{i}", qos_profile_lockstep)
        for i in range(topics)
    ]
    for k in range(ticks):
        for pub in pubs:
            js = JointState(name=["j1"], position=[float(k)])
            js.header.stamp = time_msg(k * 1_000_000)
            pub.publish(js)
    rec = Recorder(
        context=ctx,
        cli_args=[
            "--ros-args",
            "-p",
            f"bag_path:={tmp_path / 'bag'}",
            "-p",
            "end_time:=0.1",
            "-p",
            "exit_when_complete:=true",
            "-p",
            "exclude:=[/diagnostics, /rosout]",
        ],
    )
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    ex.add_node(src)
    return ctx, ex, rec


def test_a_recorder_that_comes_up_after_the_run_records_each_backlog_whole(
    tmp_path: Path,
) -> None:
    """A recorder that subscribes once the run is over gets each topic's transient-local
    history; the first topic passing the end does not complete the recording while the
    others' histories are still to come."""
    ctx, ex, rec = _late_recorder_graph(tmp_path, topics=3, ticks=120)
    assert rec.finished is not None
    ex.spin_until_future_complete(rec.finished, timeout_sec=30.0)
    assert rec.finished.done() and not rec.is_open
    ctx.shutdown()
    counts: dict[str, int] = {}
    for m in BagReader(tmp_path / "bag"):
        counts[m.topic] = counts.get(m.topic, 0) + 1
    assert counts == {f"/backlog_{i}": 101 for i in range(3)}


def test_a_topic_that_has_delivered_nothing_holds_the_end_for_end_grace(tmp_path: Path) -> None:
    """A subscribed topic with no message yet may be a history still to come: the
    recording is not complete until it has been silent for ``end_grace`` s."""
    from fg_nodes.runtime import Parameter

    ctx, ex, rec = _late_recorder_graph(tmp_path, topics=1, ticks=120)
    mute = Node("mute", context=ctx)
    mute.create_publisher(JointState, "/mute", qos_profile_lockstep)
    ex.add_node(mute)
    rec.discover()
    ex.spin_until_idle()
    assert "/mute" in rec.topics and "/backlog_0" in rec.topics
    assert rec.topics["/backlog_0"].newest_ns > 100_000_000
    assert not rec.through_end()  # /mute: nothing yet, silent for less than end_grace
    assert rec.set_parameters([Parameter("end_grace", value=0.0)])[0].successful
    assert rec.through_end()
    ctx.shutdown()


def test_a_topic_whose_backlog_comes_after_the_others_is_waited_for_not_late(
    tmp_path: Path,
) -> None:
    """A recorder that fell behind gets each topic's backlog in turn: 0.8 s of /a, then
    0.8 s of /b. /b keeps the graph's pace, so its messages are waited for (up to
    ``lag_limit``) instead of being written late: the bag holds every message at its own
    stamp, in order."""
    ctx = create_context([])
    rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}"])
    src = Node("pub", context=ctx)
    pubs = {t: src.create_publisher(JointState, t, qos_profile_lockstep) for t in ("/a", "/b")}
    rec.discover()
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    ex.add_node(src)

    def send(topic: str, k: int) -> None:
        js = JointState(name=["j1"], position=[float(k)])
        js.header.stamp = time_msg(k * 1_000_000)
        pubs[topic].publish(js)
        ex.spin_until_idle()

    for k in range(10):  # both in step, then /b falls behind by 0.8 s
        send("/a", k)
        send("/b", k)
    for k in range(10, 810):
        send("/a", k)
    for k in range(10, 810):
        send("/b", k)
    ctx.shutdown()
    assert rec.stats.late == 0
    got = [(m.log_time_ns, m.topic) for m in BagReader(tmp_path / "bag") if m.topic in ("/a", "/b")]
    assert got == sorted(got) and len(got) == 2 * 810


def test_messages_missing_at_a_topics_pace_are_counted_and_reported_once(
    tmp_path: Path,
) -> None:
    """A topic at the graph's pace whose stamps jump by several periods lost what lies
    between (per topic, messages arrive in order): counted in ``missing`` and reported
    once per topic on ``/diagnostics``. A slower topic's jump is not a loss to count."""
    from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
    from fg_nodes.boards._common import QOS_DIAGNOSTICS

    ctx = create_context([])
    rec = Recorder(context=ctx, cli_args=["--ros-args", "-p", f"bag_path:={tmp_path / 'bag'}"])
    src = Node("pub", context=ctx)
    paced = src.create_publisher(JointState, "/paced", qos_profile_lockstep)
    slow = src.create_publisher(JointState, "/slow", qos_profile_lockstep)
    reports: list[str] = []
    src.create_subscription(
        DiagnosticArray,
        "/diagnostics",
        lambda a: reports.extend(st.message for st in a.status),
        QOS_DIAGNOSTICS,
    )
    rec.discover()
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    ex.add_node(src)

    def send(pub: Any, ms: int) -> None:
        js = JointState(name=["j1"], position=[0.0])
        js.header.stamp = time_msg(ms * 1_000_000)
        pub.publish(js)
        ex.spin_until_idle()

    for ms in [*range(100), *range(150, 160), *range(170, 180)]:
        send(paced, ms)
        if ms % 10 == 0 and ms < 100:
            send(slow, ms)
    send(slow, 170)  # every 10 ms, then 80 ms later: not at the graph's pace
    # 100..149 and 160..169 ms never came
    assert rec.stats.missing == 50 + 10 and rec.topics["/paced"].missing == 60
    gaps = [r for r in reports if "missing" in r]
    assert gaps == [
        "/paced: 50 messages missing between 0.099 and 0.150 s (every 1 ms before): the"
        " recorder fell behind its publishers' histories, or the publisher skipped them"
    ]
    ctx.shutdown()
