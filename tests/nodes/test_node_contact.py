"""The contact-state boards: the contact rig puts a held object in each of the six states,
the contact estimator names them from the force/torque readings, and the recorder's bag
holds both; a bad reading is refused and reported, not estimated."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import PoseStamped, WrenchStamped
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.views import ContactState
from fg_nodes.boards._common import wrench_msg
from fg_nodes.boards.contact_estimator import ContactEstimator
from fg_nodes.boards.contact_rig import ContactRig, ContactRigError
from fg_nodes.contact import contact_from_bag, run_contact
from fg_nodes.runtime import qos_profile_lockstep, time_msg
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node


def test_the_graph_names_every_state_and_its_bag_says_so(tmp_path: Path) -> None:
    run = run_contact(0.005, tmp_path / "bag", samples=40)
    assert run.noise == 0.005 and run.confusion.sum() == 6 * 40
    assert all(run.accuracy(s) >= 0.85 for s in range(6)), run.confusion
    again = contact_from_bag(tmp_path / "bag")
    assert (again.confusion == run.confusion).all()
    assert all(0.0 < v < 0.01 for v in run.rms_point.values())  # mm, not cm, at 0.5 %


def test_a_non_finite_reading_is_refused_and_reported() -> None:
    ctx = create_context([], shuffle_seed=1)
    try:
        est = ContactEstimator(context=ctx)
        src = Node("fake_rig", context=ctx)
        pub_w = src.create_publisher(WrenchStamped, "/contact/wrench", qos_profile_lockstep)
        pub_p = src.create_publisher(PoseStamped, "/contact/object_pose", qos_profile_lockstep)
        states: list[ContactState] = []
        diag: list[Any] = []
        src.create_subscription(
            Float64MultiArray,
            "/contact/state",
            lambda m: states.append(ContactState.from_msg(m)),
            qos_profile_lockstep,
        )
        src.create_subscription(DiagnosticArray, "/diagnostics", diag.append, 10)
        ex = SingleThreadedExecutor(context=ctx)
        for n in (est, src):
            ex.add_node(n)
        for k, fx in enumerate((0.0, math.nan, 0.0)):
            stamp = time_msg(k * 1_000_000)
            pub_w.publish(wrench_msg(stamp, "world", (fx, 19.62, 0.0, 0.0, 0.0, 0.0)))
            pose = PoseStamped()
            pose.header.stamp = stamp
            pose.pose.position.y = 0.06
            pose.pose.orientation.w = 1.0
            pub_p.publish(pose)
            ex.spin_until_idle()
    finally:
        ctx.shutdown()
    # the object hangs free (the hand holds its weight): state 0, twice; no answer for NaN
    assert [s.state for s in states] == [0, 0] and [s.stamp_ns for s in states] == [0, 2_000_000]
    messages = [st.message for a in diag for st in a.status if st.name == "contact_estimator"]
    assert any("no contact estimate" in m and "non-finite" in m for m in messages)


def test_a_site_the_object_cannot_be_put_in_is_refused_naming_it() -> None:
    ctx = create_context([])
    try:
        with pytest.raises(ContactRigError, match="W"):
            ContactRig(context=ctx, cli_args=["--ros-args", "-p", "site_width:=0.5"])
    finally:
        ctx.shutdown()


def _insertion_bag(
    tmp_path: Path, **args: str
) -> tuple[list[tuple[float, float, float]], dict[str, str]]:
    import fg_msgs_py
    from fg_nodes.bag import BagReader
    from fg_nodes.graphs import contact_insert
    from fg_nodes.runtime.compose import run_until_idle

    bag = tmp_path / "insert"
    run_until_idle(contact_insert({**args, "bag_path": str(bag)}))
    poses, status = [], {}
    for topic, type_name, _, data in BagReader(bag).messages(
        ["/contact/object_pose", "/contact/insertion_status"]
    ):
        m = fg_msgs_py.deserialize(data, type_name)
        if topic == "/contact/object_pose":
            q = m.pose.orientation
            poses.append((m.pose.position.x, m.pose.position.y, 2.0 * math.atan2(q.z, q.w)))
        else:
            status = {kv.key: kv.value for kv in m.status[0].values}
    return poses, status


def test_the_insertion_graph_runs_the_core_insertion(tmp_path: Path) -> None:
    import numpy as np

    from fg_nodes.core.contact_state import Peg, PegAtSite, Site
    from fg_nodes.core.insertion import insert

    poses, status = _insertion_bag(tmp_path, max_time="1.5")
    core = insert(
        PegAtSite(Peg(), Site(), mu=0.2, stiffness=2.0e5),
        (0.008, 0.02),
        0.03,
        0.003,
        dt=0.001,
        max_steps=len(poses),
        noise=(2.0, 0.2),
        seed=0,
    )
    assert len(poses) == core.steps == 1501
    # the same loop: the angle goes through a quaternion on the wire, so to the last bits
    assert np.abs(np.array(poses) - np.array(core.poses)).max() < 1e-12
    assert status["inserted"] == "false" and min(y for _, y, _ in poses) < 0.0


@pytest.mark.slow
def test_the_graph_inserts_by_feeling_and_not_without(tmp_path: Path) -> None:
    # 20 mm past the site and tilted: its corner lands on the surface beside the slot
    start = {"start": "0.02,0.02,0.05", "guess": "0.004"}
    poses, status = _insertion_bag(tmp_path, **start)
    assert status["inserted"] == "true" and float(status["inserted_at"]) < 9.0
    assert poses[-1][1] == pytest.approx(-0.2, abs=1e-3)
    poses, status = _insertion_bag(tmp_path / "blind", feel="false", **start)
    assert status["inserted"] == "false" and poses[-1][1] > -0.002
