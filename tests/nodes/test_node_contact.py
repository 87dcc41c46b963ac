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
