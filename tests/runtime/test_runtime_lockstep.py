"""Lock-step executor: a toy plant and controller on two rates, independent of callback order."""

from __future__ import annotations

import struct

import pytest

from fg_msgs_py.sensor_msgs.msg import JointState
from fg_nodes.examples.toy_lockstep import ToyController, ToyPlant
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.lockstep import LockStep, LockStepError, TickInput
from fg_nodes.runtime.qos import qos_profile_lockstep


def run_toy(shuffle_seed: int | None = None, ticks: int = 300, ctrl_period: int = 5) -> list[bytes]:
    """Run the toy graph; return the plant's published states as packed float64 bytes."""
    ctx = create_context([], shuffle_seed=shuffle_seed)
    plant = ToyPlant(
        context=ctx,
        cli_args=[
            "--ros-args",
            "-p",
            f"ticks:={ticks}",
            "-p",
            f"controller_period_ticks:={ctrl_period}",
        ],
    )
    ctrl = ToyController(context=ctx, cli_args=["--ros-args", "-p", f"period_ticks:={ctrl_period}"])
    trace: list[bytes] = []
    probe = ctx.nodes[0].create_subscription(
        JointState,
        "/toy/state",
        lambda m: trace.append(
            struct.pack(
                "<qdd",
                m.header.stamp.sec * 10**9 + m.header.stamp.nanosec,
                m.position[0],
                m.velocity[0],
            )
        ),
        qos_profile_lockstep,
    )
    assert probe is not None
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(plant)
    ex.add_node(ctrl)
    ex.spin_until_idle()
    assert plant.done
    ctx.shutdown()
    return trace


def reference(ticks: int = 300, ctrl_period: int = 5) -> list[tuple[float, float]]:
    """The same dynamics as a plain loop.

    The force of controller tick j acts on plant ticks j+1 .. j+P.
    """
    m, c, kp, kd, sp, dt = 2.0, 0.5, 40.0, 6.0, 0.1, 0.001
    x = v = 0.0
    f = 0.0
    out = [(x, v)]
    for k in range(1, ticks + 1):
        if (k - 1) % ctrl_period == 0:
            xs, vs = out[k - 1]
            f = kp * (sp - xs) - kd * vs
        v += dt * (f - c * v) / m
        x += dt * v
        out.append((x, v))
    return out


def test_toy_graph_matches_plain_loop() -> None:
    trace = run_toy()
    ref = reference()
    assert len(trace) == len(ref) == 301
    for k, (b, (x, v)) in enumerate(zip(trace, ref, strict=True)):
        t, xp, vp = struct.unpack("<qdd", b)
        assert t == k * 1_000_000
        assert (xp, vp) == (x, v), f"tick {k}"
    # the controller really drives the mass towards the setpoint
    assert abs(ref[-1][0] - 0.1) < abs(ref[0][0] - 0.1)


def test_bit_identical_over_20_runs() -> None:
    first = run_toy()
    for _ in range(19):
        assert run_toy() == first


@pytest.mark.parametrize("seed", range(8))
def test_bit_identical_under_random_callback_order(seed: int) -> None:
    assert run_toy(shuffle_seed=seed) == run_toy()


def test_shuffled_order_really_differs() -> None:
    """The randomized executor does reorder callbacks (else the test above proves nothing)."""
    orders = []
    for seed in (None, 1, 2):
        ctx = create_context([], shuffle_seed=seed)
        seen: list[str] = []
        a = ctx_node(ctx, "a")
        for topic in ("t1", "t2", "t3"):
            a.create_subscription(
                JointState, topic, lambda m, topic=topic, seen=seen: seen.append(topic), 10
            )
        pubs = [a.create_publisher(JointState, t, 10) for t in ("t1", "t2", "t3")]
        for _ in range(5):
            for p in pubs:
                p.publish(JointState())
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(a)
        ex.spin_until_idle()
        orders.append(seen)
        ctx.shutdown()
    assert orders[0] == ["t1", "t2", "t3"] * 5
    assert orders[1] != orders[0] or orders[2] != orders[0]
    assert all(sorted(o) == sorted(orders[0]) for o in orders)


def ctx_node(ctx: object, name: str):  # type: ignore[no-untyped-def]
    from fg_nodes.runtime.node import Node

    return Node(name, context=ctx)  # type: ignore[arg-type]


def test_required_tick_arithmetic() -> None:
    inp = TickInput("x", "/x", JointState, lag=1, source_period=5)
    assert inp.required_tick(0) is None
    assert [inp.required_tick(k) for k in (1, 5, 6, 10, 11)] == [0, 0, 5, 5, 10]
    with pytest.raises(LockStepError):
        TickInput("x", "/x", JointState, lag=-1)


def test_off_grid_stamp_is_rejected() -> None:
    ctx = create_context([])
    node = ctx_node(ctx, "n")
    fired: list[int] = []
    sync = LockStep(
        node,
        base_period_ns=1_000_000,
        inputs=[TickInput("s", "/s", JointState)],
        on_tick=lambda k, t, i: fired.append(k),
    )
    pub = node.create_publisher(JointState, "/s", qos_profile_lockstep)
    for ns in (1500, 0, 2_000_000, 1_000_000):
        msg = JointState()
        msg.header.stamp.nanosec = ns
        pub.publish(msg)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    ex.spin_until_idle()
    assert sync.dropped == 1
    assert fired == [0, 1, 2]
    ctx.shutdown()


def _two_input_board(ctx: object, fired: list[tuple[int, dict[str, object]]]) -> LockStep:
    node = ctx_node(ctx, "b")
    return LockStep(
        node,
        base_period_ns=1_000_000,
        inputs=[TickInput("a", "/a", JointState), TickInput("b", "/b", JointState)],
        on_tick=lambda k, t, i: fired.append((k, dict(i))),
    )


def _publish(node: object, topic: str, ticks: range) -> None:
    pub = node.create_publisher(JointState, topic, qos_profile_lockstep)  # type: ignore[attr-defined]
    for k in ticks:
        msg = JointState()
        msg.header.stamp.nanosec = k * 1_000_000
        pub.publish(msg)


def test_release_stops_waiting_for_a_gone_producer() -> None:
    ctx = create_context([])
    fired: list[tuple[int, dict[str, object]]] = []
    sync = _two_input_board(ctx, fired)
    src = ctx_node(ctx, "src")
    _publish(src, "/a", range(5))
    _publish(src, "/b", range(2))  # the producer of /b stops after tick 1
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(src)
    ex.add_node(sync._node)
    ex.spin_until_idle()
    assert [k for k, _ in fired] == [0, 1]  # waits for /b of tick 2
    sync.release("b")
    ex.spin_until_idle()
    assert [k for k, _ in fired] == [0, 1, 2, 3, 4]
    assert all(i["b"] is None and i["a"] is not None for _, i in fired[2:])
    assert sync.released == {"b"}
    # all released and no free run: the board stops; a later /a is not a tick
    sync.release("a")
    _publish(src, "/a", range(5, 7))
    ex.spin_until_idle()
    assert len(fired) == 5
    with pytest.raises(LockStepError, match="no input 'c'"):
        sync.release("c")
    ctx.shutdown()


def test_release_of_every_input_with_free_run_ticks_on_a_steady_timer() -> None:
    import time

    ctx = create_context([])
    fired: list[tuple[int, dict[str, object]]] = []
    sync = _two_input_board(ctx, fired)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(sync._node)
    sync.release("a")
    sync.release("b", free_run=True)
    t0 = time.monotonic()
    ex.spin_until(lambda: len(fired) >= 50, timeout_sec=5)
    wall = time.monotonic() - t0
    assert [k for k, _ in fired[:50]] == list(range(50))
    assert all(i == {"a": None, "b": None} for _, i in fired)
    assert wall >= 0.045  # paced at real time (1 ms ticks), not as fast as possible
    sync.stop()
    n = len(fired)
    ex.spin_until(lambda: False, timeout_sec=0.05)
    assert len(fired) == n
    ctx.shutdown()


def _wall_board(ticks: int, slow_tick: int | None = None) -> tuple[LockStep, list[int]]:
    """A board on a 2 ms wall-clock timer (on sim time, so its own clock never runs); the
    tick ``slow_tick`` takes 10 ms. Returns the lock-step after ``ticks`` ticks."""
    import time

    from fg_nodes.runtime.node import Node

    ctx = create_context([])
    node = Node("wall_board", context=ctx, cli_args=["--ros-args", "-p", "use_sim_time:=true"])
    fired: list[int] = []

    def on_tick(k: int, t_ns: int, inputs: object) -> None:
        fired.append(k)
        if k == slow_tick:
            time.sleep(0.010)  # a tick that overruns its 2 ms slot five times over

    sync = LockStep(
        node,
        base_period_ns=1_000_000,
        inputs=[TickInput("state", "/x/state", JointState)],
        on_tick=on_tick,
        mode="wallclock",
        real_time_factor=0.5,
    )
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    assert ex.spin_until(lambda: len(fired) >= ticks, timeout_sec=60.0)
    ctx.shutdown()
    return sync, fired


def test_wallclock_ticks_run_on_the_steady_clock_and_report_their_lateness() -> None:
    sync, fired = _wall_board(40)
    timing = sync.wall_timing()
    assert timing is not None and timing.ticks == len(fired) >= 40
    assert 0.0 <= timing.lateness_p50_us <= timing.lateness_p99_us <= timing.lateness_max_us
    assert "tick lateness p50" in timing.describe() and "missed" in timing.describe()


def test_a_tick_that_overruns_its_slots_counts_them_missed() -> None:
    sync, _ = _wall_board(40, slow_tick=10)
    timing = sync.wall_timing()
    assert timing is not None
    # the 10 ms tick covers five 2 ms slots; a timer catching up after a late tick may have
    # run it in the slot after the current one, so at least three later slots are missed
    assert timing.missed >= 3
    assert timing.lateness_max_us < 2_000.0  # each tick is counted late within its own slot


def test_lockstep_boards_keep_no_wall_timing() -> None:
    ctx = create_context([])
    from fg_nodes.runtime.node import Node

    node = Node("ls_board", context=ctx)
    sync = LockStep(
        node,
        base_period_ns=1_000_000,
        inputs=[TickInput("state", "/x/state", JointState)],
        on_tick=lambda *a: None,
    )
    assert sync.wall_timing() is None
    ctx.shutdown()
