"""``host`` (the Sun host): the experiment's configuration, pushed to the boards.

The host holds the experiment: the sequencer parameters ``controller``,
``accommodation_matrix``, ``nominal_twist``, ``nominal_twist_multiple``,
``g_v``, ``k_v``, ``b_des`` and ``k_des``, declared with the sequencer's own
specs (type, default, range and units from ``configs/schema/sequencer.yaml``;
``configs/schema/host.yaml`` holds only the host's own parameters). A change set
on the host is checked against those specs and then pushed, asynchronously,
through the sequencer's parameter services (:class:`ParameterClient`). The
sequencer owns these quantities: it validates the whole set with its strategy
and stability check, and the velocity-loop gain that acts on the joints is its
``g_v`` (accommodation) or ``k_v`` (NAC), sent with every servo command; the
host pushes nothing to the servo board.

With ``push_on_start`` the whole configuration is pushed to the sequencer once
its parameter services appear (at construction if it is already up). Nothing
blocks inside a callback: requests return futures whose callbacks record the
outcome. The sequencer's rejection (or a sequencer that is absent or does not
answer within ``reply_timeout`` s) therefore cannot fail the host's own set; it
is reported asynchronously: logged as an error, published on ``/diagnostics``
(status ``host``, level ERROR, naming the board, the parameter and its reason)
and appended to :attr:`Host.pushes`; a parameter the sequencer refused returns
on the host to the value the sequencer last accepted.

Services (``std_srvs/Trigger``): ``~/start``, ``~/step``, ``~/abort`` forward
to the sequencer's services of those names, ``~/calibrate`` to the JR3
board's ``~/calibrate``. The host's reply says whether the request was
forwarded (the board's service exists); the board's own answer arrives later
and is logged, published on ``/diagnostics`` and kept in
:attr:`Host.forwarded`.

Status: ``/sequencer/status`` and ``/diagnostics`` are followed and one line
is logged per change (sequencer state/step/outcome, a board's level/message).

GUI: with ``gui`` true the host serves a local web page at ``gui_address``:``gui_port``
(loopback by default; :mod:`fg_nodes.gui`, docs/gui.md): every board's parameters with
their schema, the live stability margin of the gains being typed, sequence controls,
F/T calibration, live plots, a recorded bag's plots and the graph's health.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from fg_msgs_py.std_srvs.srv import Trigger
from fg_nodes.boards._common import QOS_DIAGNOSTICS, TIMING_STATUS, diagnostic_level
from fg_nodes.runtime import (
    Clock,
    ClockType,
    Node,
    Parameter,
    QoSProfile,
    ReliabilityPolicy,
    time_msg,
)
from fg_nodes.runtime.entry import run_node
from fg_nodes.runtime.param_client import ParameterClient
from fg_nodes.runtime.schema import Schema, SchemaError, board_schema, declare_schema

#: experiment parameters the host holds under the sequencer's names
EXPERIMENT_PARAMETERS = (
    "controller",
    "accommodation_matrix",
    "nominal_twist",
    "nominal_twist_multiple",
    "g_v",
    "k_v",
    "b_des",
    "k_des",
)

#: host service -> (board parameter naming the target node, the target's service)
FORWARDS = {
    "start": ("sequencer_node", "start"),
    "step": ("sequencer_node", "step"),
    "abort": ("sequencer_node", "abort"),
    "calibrate": ("jr3_node", "calibrate"),
}

_STATUS_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)

# diagnostic_msgs/DiagnosticStatus levels
OK, WARN, ERROR = 0, 1, 2


def host_schema() -> Schema:
    """The host's own schema plus the sequencer's specs of the experiment parameters."""
    own = board_schema("host")
    seq = board_schema("sequencer")
    clash = sorted(set(own.params) & set(EXPERIMENT_PARAMETERS))
    if clash:
        raise SchemaError(
            f"configs/schema/host.yaml redeclares the sequencer's {', '.join(clash)}:"
            " the host takes their specs from configs/schema/sequencer.yaml"
        )
    params = {n: seq.params[n] for n in EXPERIMENT_PARAMETERS}
    params.update(own.params)
    return Schema("host", params)


@dataclass
class PushResult:
    """The outcome of one parameter set pushed to a board."""

    board: str
    name: str
    value: Any
    successful: bool | None = None  # None while waiting for the reply
    reason: str = ""
    sent_s: float = 0.0


@dataclass
class ForwardResult:
    """The outcome of one forwarded Trigger call."""

    service: str
    target: str
    successful: bool | None = None
    message: str = ""
    sent_s: float = 0.0


@dataclass
class _Board:
    client: ParameterClient
    pushed_once: bool = False
    pending: list[tuple[Any, list[PushResult], Any]] = field(default_factory=list)


class Host(Node):
    """The Sun host: experiment parameters pushed to the boards; start/step/abort; calibration."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("host", **kwargs)
        self._values = declare_schema(self, host_schema())
        p = self._values()
        self._timeout_s = float(p["reply_timeout"])
        self.pushes: list[PushResult] = []
        self.forwarded: list[ForwardResult] = []
        #: one line per observed state change of the sequencer or a board
        self.status_log: list[str] = []
        self._boards = {
            "sequencer": _Board(ParameterClient(self, str(p["sequencer_node"]))),
        }
        self._push_on_start = bool(p["push_on_start"])
        self._accepted: dict[str, Any] = {}  # last value the sequencer accepted, per parameter
        self._reverting = False
        self._diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", QOS_DIAGNOSTICS)
        self._diag_state: tuple[int, str] = (OK, "")
        self._seq_state: tuple[str, ...] | None = None
        self._board_states: dict[str, tuple[int, str]] = {}
        self.create_subscription(
            DiagnosticArray, "/sequencer/status", self._on_sequencer_status, _STATUS_QOS
        )
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, _STATUS_QOS)
        self._trigger_clients: dict[str, Any] = {}
        self._pending_forwards: list[tuple[Any, ForwardResult]] = []
        for srv, (node_param, target_srv) in FORWARDS.items():
            target = str(p[node_param]).rstrip("/") + "/" + target_srv
            self._trigger_clients[srv] = self.create_client(Trigger, target)
            self.create_service(Trigger, f"~/{srv}", self._forwarder(srv))
        self.add_post_set_parameters_callback(self._push_changes)
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._poll_timer = self.create_timer(float(p["poll_period"]), self._poll, clock=self._wall)
        self._publish_diag(OK, "ready")
        self._poll()  # boards started before the host get the configuration at once
        #: the GUI (``gui``: true), a local web page served from this node
        self.gui: Any = None
        if bool(p["gui"]):
            from fg_nodes.gui.bridge import GuiBridge

            self.gui = GuiBridge(self, p)

    def destroy_node(self) -> None:
        """Stop the GUI, then remove the node's entities (also of a host that failed to
        start: its GUI may not exist)."""
        gui = getattr(self, "gui", None)
        if gui is not None:
            gui.close()
            self.gui = None
        super().destroy_node()

    # -- pushing parameters -----------------------------------------------------------------
    def experiment_config(self) -> dict[str, Any]:
        """The experiment parameters as held by the host (name -> value, SI)."""
        values = self._values()
        return {n: values[n] for n in EXPERIMENT_PARAMETERS if n in values}

    def _board_sets(self, changed: dict[str, Any]) -> dict[str, dict[str, Any]]:
        """What to set on each board for host parameters ``changed`` (name -> new value)."""
        seq = {n: v for n, v in changed.items() if n in EXPERIMENT_PARAMETERS}
        return {"sequencer": seq} if seq else {}

    def push(
        self,
        board: str,
        values: dict[str, Any],
        then: Callable[[list[PushResult]], None] | None = None,
    ) -> list[PushResult]:
        """Send ``values`` (name -> value) to ``board``'s parameter services without waiting.

        Returns the pending results; they complete when the board replies, and
        ``then(results)`` runs once they all have.
        """
        entry = self._boards[board]
        results = [
            PushResult(entry.client.target, n, v, sent_s=time.monotonic())
            for n, v in values.items()
        ]
        self.pushes.extend(results)
        if not entry.client.services_ready():
            for r in results:
                self._finish_push(r, False, f"board {entry.client.target} is not available")
            if then is not None:
                then(results)
            return results
        future = entry.client.set_parameters([Parameter(n, value=v) for n, v in values.items()])
        entry.pending.append((future, results, then))
        future.add_done_callback(lambda f, rs=results, cb=then: self._on_set_reply(f, rs, cb))
        return results

    def _dispatch(self, sets: dict[str, dict[str, Any]]) -> None:
        """Push ``sets`` (board -> values)."""
        for board, values in sets.items():
            self.push(board, values)

    def push_all(self) -> None:
        """Push the whole experiment configuration to the sequencer."""
        for board in self._boards.values():
            board.pushed_once = True
        self._dispatch(self._board_sets(self.experiment_config()))

    def _push_changes(self, params: list[Parameter]) -> None:
        changed = {p.name: p.value for p in params}
        if "reply_timeout" in changed:
            self._timeout_s = float(changed["reply_timeout"])
        if self._reverting:
            return
        self._dispatch(self._board_sets(changed))

    def _on_set_reply(
        self,
        future: Any,
        results: list[PushResult],
        then: Callable[[list[PushResult]], None] | None,
    ) -> None:
        if any(r.successful is not None for r in results):
            return  # already timed out
        exc = future.exception()
        if exc is not None:
            for r in results:
                self._finish_push(r, False, f"no reply: {exc}")
        else:
            replies = list(future.result().results)
            for i, r in enumerate(results):
                res = replies[i] if i < len(replies) else None
                if res is None:
                    self._finish_push(r, False, "the board's reply has no result for it")
                else:
                    self._finish_push(r, bool(res.successful), str(res.reason))
        self._revert_refused(results)
        if then is not None:
            then(results)

    def _revert_refused(self, results: list[PushResult]) -> None:
        """Return host parameters the sequencer refused to the value it last accepted."""
        seq = self._boards["sequencer"].client.target
        back = []
        for r in results:
            if r.board != seq:
                continue
            if r.successful:
                self._accepted[r.name] = r.value
            elif r.name in self._accepted and self.get_parameter(r.name).value == r.value:
                back.append(Parameter(r.name, value=self._accepted[r.name]))
        if back:
            self._reverting = True
            try:
                self.set_parameters(back)
            finally:
                self._reverting = False
            names = ", ".join(p.name for p in back)
            self.get_logger().warning(f"{names} back to the value {seq} last accepted")

    def _finish_push(self, r: PushResult, ok: bool, reason: str) -> None:
        r.successful, r.reason = ok, reason
        if ok:
            self.get_logger().info(f"{r.board}: {r.name} set")
            return
        text = f"{r.board}: {r.name} not set: {reason}"
        self.get_logger().error(text)
        self._publish_diag(ERROR, text, [KeyValue(key=r.name, value=reason)])

    # -- forwarding services ----------------------------------------------------------------
    def _forwarder(self, srv: str) -> Callable[[Any, Any], Any]:
        def handle(request: Any, response: Any) -> Any:
            cli = self._trigger_clients[srv]
            rec = ForwardResult(srv, cli.srv_name, sent_s=time.monotonic())
            self.forwarded.append(rec)
            if not cli.service_is_ready():
                rec.successful, rec.message = False, f"{cli.srv_name} is not available"
                self.get_logger().error(f"{srv}: {rec.message}")
                response.success, response.message = False, rec.message
                return response
            future = cli.call_async(Trigger.Request())
            self._pending_forwards.append((future, rec))
            future.add_done_callback(lambda f, r=rec: self._on_forward_reply(f, r))
            response.success = True
            response.message = f"forwarded to {cli.srv_name}"
            return response

        return handle

    def _on_forward_reply(self, future: Any, rec: ForwardResult) -> None:
        if rec.successful is not None:
            return
        exc = future.exception()
        if exc is not None:
            rec.successful, rec.message = False, f"no reply: {exc}"
        else:
            res = future.result()
            rec.successful, rec.message = bool(res.success), str(res.message)
        line = f"{rec.target}: {'ok' if rec.successful else 'refused'}: {rec.message}"
        if rec.successful:
            self.get_logger().info(line)
            self._publish_diag(OK, line)
        else:
            self.get_logger().error(line)
            self._publish_diag(ERROR, line)

    # -- periodic ---------------------------------------------------------------------------
    def _poll(self) -> None:
        if self._push_on_start:
            cfg = self._board_sets(self.experiment_config())
            ready = {}
            for name, entry in self._boards.items():
                if not entry.pushed_once and entry.client.services_ready():
                    entry.pushed_once = True
                    if cfg.get(name):
                        ready[name] = cfg[name]
            if ready:
                self._dispatch(ready)
        now = time.monotonic()
        for entry in self._boards.values():
            still = []
            for fut, results, then in entry.pending:
                if fut.done():
                    continue
                if now - results[0].sent_s > self._timeout_s:
                    for r in results:
                        self._finish_push(r, False, f"no reply within {self._timeout_s} s")
                    if then is not None:
                        then(results)
                else:
                    still.append((fut, results, then))
            entry.pending = still
        keep = []
        for fut, rec in self._pending_forwards:
            if fut.done() or rec.successful is not None:
                continue
            if now - rec.sent_s > self._timeout_s:
                rec.successful, rec.message = False, f"no reply within {self._timeout_s} s"
                self.get_logger().error(f"{rec.target}: {rec.message}")
                self._publish_diag(ERROR, f"{rec.target}: {rec.message}")
            else:
                keep.append((fut, rec))
        self._pending_forwards = keep

    # -- status -----------------------------------------------------------------------------
    def _publish_diag(self, level: int, message: str, values: list[Any] | None = None) -> None:
        if (level, message) == self._diag_state:
            return
        self._diag_state = (level, message)
        lvl: Any = bytes([level]) if _LEVEL_IS_BYTES else level
        arr = DiagnosticArray()
        arr.header.stamp = time_msg(self.get_clock().now().nanoseconds)
        arr.status = [
            DiagnosticStatus(
                level=lvl,
                name="host",
                message=message,
                hardware_id=self.get_fully_qualified_name(),
                values=list(values or []),
            )
        ]
        self._diag_pub.publish(arr)

    def _on_sequencer_status(self, msg: Any) -> None:
        for st in msg.status:
            kv = {k.key: k.value for k in st.values}
            state = tuple(kv.get(k, "") for k in ("state", "step", "controller", "outcome"))
            if state != self._seq_state:
                self._seq_state = state
                extra = f" reason={kv['reason']}" if kv.get("reason") else ""
                self._status_line(
                    f"sequencer: state={state[0]} step={state[1]} controller={state[2]}"
                    f" outcome={state[3]}{extra}"
                )

    def _on_diagnostics(self, msg: Any) -> None:
        for st in msg.status:
            if st.name == "host":
                continue
            level = diagnostic_level(st.level)
            key = (level, str(st.message))
            timing = st.name.endswith(f": {TIMING_STATUS}")  # figures every second
            if timing and self._board_states.get(st.name, (None,))[0] == level:
                self._board_states[st.name] = key  # logged when its level changes only
                continue
            if self._board_states.get(st.name) != key:
                self._board_states[st.name] = key
                self._status_line(f"{st.name}: level {level}: {st.message}")

    def _status_line(self, line: str) -> None:
        self.status_log.append(line)
        self.get_logger().info(line)

    @property
    def sequencer_state(self) -> dict[str, str]:
        """The last sequencer status seen (state, step, controller, outcome)."""
        if self._seq_state is None:
            return {}
        return dict(zip(("state", "step", "controller", "outcome"), self._seq_state, strict=True))

    @property
    def board_states(self) -> dict[str, tuple[int, str]]:
        """The last (level, message) of every board status seen on ``/diagnostics``."""
        return dict(self._board_states)


_LEVEL_IS_BYTES = isinstance(DiagnosticStatus().level, bytes | bytearray)


def main(args: list[str] | None = None) -> int:
    """Run the host until Ctrl-C."""
    return run_node(Host, args)
