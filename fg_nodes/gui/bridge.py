"""The GUI's node side, inside the host: parameter services, topics and Trigger calls.

:class:`GuiBridge` runs on the host node's thread (its callbacks and one steady-clock
timer of ``gui_period`` s). It reads every board's parameters through the board's own
parameter services and follows ``/parameter_events`` (so ``ros2 param set`` and ``fg
param set`` show in the page), samples ``/joint_states``, ``/jr3/wrench`` and
``/sequencer/fixel_forces`` at ``gui_plot_rate`` per simulated second, follows
``/sequencer/status`` and ``/diagnostics``, and watches which boards are in the graph.
It serves the page's requests from the :class:`~fg_nodes.gui.hub.Hub`: a parameter set
goes to the owning board's ``~/set_parameters`` as ``ros2 param set`` sends it, and its
reply (the board's reason for a refusal) goes back to the page; a Trigger call goes to
the board's service and its answer goes back too.

The subscriptions are best effort: the page may miss a sample, the lock-step boards never
wait for the GUI.
"""

from __future__ import annotations

import contextlib
import math
import queue
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.rcl_interfaces.msg import ParameterEvent
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.std_srvs.srv import Trigger
from fg_msgs_py.views import FixelForces
from fg_nodes.boards._common import diagnostic_level
from fg_nodes.gui.hub import Hub, Request
from fg_nodes.gui.margin import parse_text
from fg_nodes.gui.server import GuiServer, is_loopback, make_app
from fg_nodes.runtime import (
    Clock,
    ClockType,
    DurabilityPolicy,
    HistoryPolicy,
    Node,
    Parameter,
    QoSProfile,
    ReliabilityPolicy,
)
from fg_nodes.runtime.param_client import ParameterClient
from fg_nodes.runtime.parameters import ParameterError, value_from_msg
from fg_nodes.runtime.schema import ParamSpec, Schema, SchemaError, board_schema

_SAMPLES_QOS = QoSProfile(
    depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT
)
_STATUS_QOS = QoSProfile(
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
_EVENTS_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)

#: the interpreter's thread switch interval while the GUI serves, s
SWITCH_INTERVAL_S = 5e-4

#: the Trigger services the page may call, per board base name
SERVICES = {
    "sequencer": ("start", "step", "pause", "abort", "reset_safety"),
    "servo_board": ("reset_safety",),
    "jr3_board": ("calibrate",),
}


def spec_json(spec: ParamSpec) -> dict[str, Any]:
    """One parameter's schema entry for the page."""
    return {
        "name": spec.name,
        "type": spec.type.name.lower(),
        "default": _jsonable(spec.default),
        "units": spec.units,
        "description": spec.description,
        "min": spec.min,
        "max": spec.max,
        "length": spec.length,
        "choices": list(spec.choices),
        "read_only": spec.read_only,
        "scalar": spec.scalar,
    }


def _jsonable(value: Any) -> Any:
    """A parameter value the page can take (non-finite doubles as their text)."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    if isinstance(value, bytes | bytearray):
        return list(value)
    return value


def _base(node: str) -> str:
    return node.rstrip("/").rsplit("/", 1)[-1]


def _stamp_s(stamp: Any) -> float:
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


class _Series:
    """Samples of one plotted signal, kept at most ``rate`` per simulated second."""

    def __init__(self, name: str, labels: list[str], rate: float) -> None:
        self.name, self.labels, self.rate = name, labels, rate
        self.t: list[float] = []
        self.v: list[list[float]] = []
        self._last = -math.inf

    def add(self, t: float, values: list[float]) -> None:
        if t < self._last:  # the sim clock went back: a new run
            self._last = -math.inf
        if t - self._last < 1.0 / self.rate - 1e-12:
            return
        if not all(math.isfinite(x) for x in values):
            return  # JSON has no NaN; the boards report a non-finite input themselves
        self._last = t
        self.t.append(t)
        self.v.append(values)

    def take(self) -> dict[str, Any] | None:
        if not self.t:
            return None
        ev = {"type": "samples", "series": self.name, "labels": self.labels, "t": self.t}
        ev["v"] = self.v
        self.t, self.v = [], []
        return ev


class GuiBridge:
    """The GUI inside the host node (module docstring)."""

    def __init__(self, node: Node, params: dict[str, Any], bag_root: Path | None = None) -> None:
        self.node = node
        self.hub = Hub()
        self._timeout = float(params["reply_timeout"])
        self.boards = ["/" + str(b).lstrip("/") for b in params["gui_boards"]]
        self.sequencer = str(params["sequencer_node"])
        self._schemas: dict[str, Schema] = {}
        for b in self.boards:
            # a board of another kind: its values are shown without a schema
            with contextlib.suppress(SchemaError):
                self._schemas[b] = self._schema_of(b)
        self.hub.set(
            "specs",
            {
                s.board: [spec_json(p) for p in s.params.values()]
                for s in {s.board: s for s in self._schemas.values()}.values()
            },
        )
        self.hub.set("sequences", _sequence_names())
        self._clients = {b: ParameterClient(node, b) for b in self.boards}
        self._fetch: dict[str, str] = dict.fromkeys(self.boards, "")  # "", "pending", "done"
        self._present: dict[str, bool] = {}
        self._pending: list[tuple[Any, float, Request]] = []
        self._triggers: dict[str, Any] = {}
        jr3 = str(params["jr3_node"])
        for b in {*self.boards, self.sequencer, jr3}:
            for srv in SERVICES.get(_base(b), ()):
                name = f"{b.rstrip('/')}/{srv}"
                self._triggers[name] = node.create_client(Trigger, name)
        self.hub.set("services", sorted(self._triggers))
        rate = float(params["gui_plot_rate"])
        self.series = {
            "joints": _Series("joints", ["q1", "q2", "q4"], rate),
            "wrench": _Series("wrench", ["f_x", "f_y", "m_z"], rate),
            "fixels": _Series("fixels", ["fixel 1", "fixel 2", "fixel 3"], rate),
        }
        self._q: list[float] | None = None
        self._status: dict[str, str] | None = None  # the last status not yet sent
        self._status_key: tuple[str, ...] = ()
        node.create_subscription(JointState, "/joint_states", self._on_joints, _SAMPLES_QOS)
        node.create_subscription(WrenchStamped, "/jr3/wrench", self._on_wrench, _SAMPLES_QOS)
        node.create_subscription(
            Float64MultiArray, "/sequencer/fixel_forces", self._on_fixels, _SAMPLES_QOS
        )
        node.create_subscription(
            DiagnosticArray, "/sequencer/status", self._on_status, _SAMPLES_QOS
        )
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, _STATUS_QOS)
        node.create_subscription(ParameterEvent, "/parameter_events", self._on_event, _EVENTS_QOS)
        address, port = str(params["gui_address"]), int(params["gui_port"])
        root = bag_root if bag_root is not None else Path.cwd() / "bags"
        self.server = GuiServer(make_app(self.hub, root, self.sequencer), address, port)
        if not is_loopback(address):
            node.get_logger().warning(
                f"GUI: listening on {address}, not loopback: anyone who reaches this address"
                " can change gains and move the robot (the page has no authentication)"
            )
        # the server's thread does I/O while the node thread runs the graph flat out: each
        # system call it returns from waits for the interpreter lock for up to the switch
        # interval (5 ms by default), which starves the page; 0.5 ms keeps it served
        sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL_S))
        self.server.start()
        self.url = self.server.url
        self.hub.publish(
            {
                "type": "host",
                "host": {"url": self.url, "node": node.get_name(), "sequencer": self.sequencer},
            }
        )
        node.get_logger().info(f"GUI at {self.url}")
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._timer = node.create_timer(float(params["gui_period"]), self._tick, clock=self._wall)
        self._tick()

    @staticmethod
    def _schema_of(board: str) -> Schema:
        base = _base(board)
        if base == "host":
            from fg_nodes.boards.host import host_schema

            return host_schema()
        return board_schema(base)

    def close(self) -> None:
        """Stop serving the page."""
        self.server.stop()

    # -- periodic -------------------------------------------------------------------------
    def _tick(self) -> None:
        while True:
            try:
                req = self.hub.requests.get_nowait()
            except queue.Empty:
                break
            self._serve(req)
        now = time.monotonic()
        keep = []
        for fut, sent, req in self._pending:
            if fut.done():
                continue
            if now - sent > self._timeout:
                why = f"no reply within {self._timeout:g} s"
                req.reply({"ok": False, "reason": why, "message": why})
            else:
                keep.append((fut, sent, req))
        self._pending = keep
        self._watch_graph()
        for s in self.series.values():
            ev = s.take()
            if ev is not None:
                self.hub.publish(ev)
        self._flush_status()
        if self._q is not None:
            self.hub.set("q", list(self._q))

    def _watch_graph(self) -> None:
        names = {(ns.rstrip("/") + "/" + n) for n, ns in self.node.get_node_names_and_namespaces()}
        for b in self.boards:
            present = b in names
            was = self._present.get(b)
            if was != present:
                self._present[b] = present
                schema = self._schemas.get(b)
                self.hub.publish(
                    {
                        "type": "board",
                        "node": b,
                        "schema": schema.board if schema else "",
                        "present": present,
                    }
                )
                if not present:
                    self._fetch[b] = ""
                    if was:
                        self.node.get_logger().warning(f"GUI: {b} left the graph")
            if present and not self._fetch[b] and self._clients[b].services_ready():
                self._fetch[b] = "pending"
                fut = self._clients[b].list_parameters()
                fut.add_done_callback(lambda f, b=b: self._on_list(b, f))

    def _on_list(self, board: str, fut: Any) -> None:
        if fut.exception() is not None:
            self._fetch[board] = ""
            return
        names = sorted(fut.result().result.names)
        get = self._clients[board].get_parameters(names)
        get.add_done_callback(lambda f: self._on_values(board, names, f))

    def _on_values(self, board: str, names: list[str], fut: Any) -> None:
        if fut.exception() is not None:
            self._fetch[board] = ""
            return
        values = {
            n: _jsonable(value_from_msg(v)[1])
            for n, v in zip(names, fut.result().values, strict=False)
        }
        self._fetch[board] = "done"
        self.hub.publish({"type": "board", "node": board, "values": values})

    # -- requests -------------------------------------------------------------------------
    def _serve(self, req: Request) -> None:
        body = req.body
        op = body.get("op")
        if op == "set":
            self._set(req, str(body.get("node", "")), str(body.get("name", "")), body.get("text"))
        elif op == "call":
            self._call(req, str(body.get("service", "")))
        else:
            req.reply({"ok": False, "reason": f"unknown request {op!r}"})

    def _set(self, req: Request, board: str, name: str, text: Any) -> None:
        client = self._clients.get(board)
        if client is None:
            req.reply({"ok": False, "reason": f"{board!r} is not one of the GUI's boards"})
            return
        if not isinstance(text, str):
            req.reply({"ok": False, "reason": f"{name}: the value must be given as text"})
            return
        schema = self._schemas.get(board)
        spec = schema.params.get(name) if schema is not None else None
        try:
            value = parse_text(spec, text)
        except ParameterError as exc:
            req.reply({"ok": False, "reason": f"{name}: {exc}"})
            return
        if not client.services_ready():
            req.reply({"ok": False, "reason": f"node {board} is not available"})
            return

        def answer(res: Any) -> dict[str, Any]:
            results = list(res.results)
            ok = bool(results and results[0].successful)
            reason = str(results[0].reason) if results else "the reply has no result"
            current = self.hub.values(board).get(name)
            return {"ok": ok, "reason": reason, "node": board, "name": name, "value": current}

        self._await(client.set_parameters([Parameter(name, value=value)]), req, answer)

    def _await(self, fut: Any, req: Request, answer: Callable[[Any], dict[str, Any]]) -> None:
        """Answer ``req`` from the reply ``fut`` brings (or its error); the periodic check
        answers it if no reply comes within ``reply_timeout``."""
        self._pending.append((fut, time.monotonic(), req))

        def done(f: Any) -> None:
            if f.exception() is not None:
                why = f"no reply: {f.exception()}"
                req.reply({"ok": False, "reason": why, "message": why})
                return
            req.reply(answer(f.result()))

        fut.add_done_callback(done)

    def _call(self, req: Request, service: str) -> None:
        cli = self._triggers.get(service)
        if cli is None:
            req.reply({"ok": False, "message": f"{service!r} is not a service the GUI calls"})
            return
        if not cli.service_is_ready():
            req.reply({"ok": False, "message": f"{service} is not available"})
            return

        def answer(res: Any) -> dict[str, Any]:
            return {"ok": bool(res.success), "message": str(res.message), "service": service}

        self._await(cli.call_async(Trigger.Request()), req, answer)

    # -- topics ---------------------------------------------------------------------------
    def _on_joints(self, msg: Any) -> None:
        q = [float(x) for x in list(msg.position)[:3]]
        if len(q) == 3:
            self._q = q
            self.series["joints"].add(_stamp_s(msg.header.stamp), q)

    def _on_wrench(self, msg: Any) -> None:
        w = msg.wrench
        self.series["wrench"].add(
            _stamp_s(msg.header.stamp), [float(w.force.x), float(w.force.y), float(w.torque.z)]
        )

    def _on_fixels(self, msg: Any) -> None:
        try:
            view = FixelForces.from_msg(msg)
        except (ValueError, TypeError):
            return
        self.series["fixels"].add(view.stamp_ns * 1e-9, [float(f) for f in view.forces])

    def _on_status(self, msg: Any) -> None:
        """A change of state, step, outcome or safety goes to the pages at once; the rest
        of the status (elapsed time, fixel forces) with the next periodic send."""
        for st in msg.status:
            kv = {k.key: k.value for k in st.values}
            kv["level"] = str(diagnostic_level(st.level))
            kv["message"] = str(st.message)
            kv["time"] = f"{_stamp_s(msg.header.stamp):.3f}"
            key = tuple(kv.get(k, "") for k in ("state", "step", "outcome", "safety"))
            self._status = kv
            if key != self._status_key:
                self._status_key = key
                self._flush_status()

    def _flush_status(self) -> None:
        if self._status is not None:
            self.hub.publish({"type": "sequencer", "status": self._status})
            self._status = None

    def _on_diag(self, msg: Any) -> None:
        for st in msg.status:
            self.hub.publish(
                {
                    "type": "diagnostic",
                    "name": str(st.name),
                    "level": diagnostic_level(st.level),
                    "message": str(st.message),
                    "hardware_id": str(st.hardware_id),
                    "values": {k.key: k.value for k in st.values},
                    "wall": time.time(),
                }
            )

    def _on_event(self, msg: Any) -> None:
        node = str(msg.node)
        if node not in self._clients:
            return
        for p in [*msg.new_parameters, *msg.changed_parameters]:
            value = _jsonable(Parameter.from_parameter_msg(p).value)
            self.hub.publish({"type": "param", "node": node, "name": str(p.name), "value": value})


def _sequence_names() -> list[str]:
    from fg_nodes.paths import config_path

    return sorted(p.stem for p in config_path("sequences").glob("*.yaml"))
