"""The ``dds`` backend: nodes on Eclipse Cyclone DDS, speaking the ROS 2 (rmw_cyclonedds) wire.

One ``DdsContext`` owns one DomainParticipant on ``ROS_DOMAIN_ID`` (default 0),
configured for loopback unicast only (``LOOPBACK_CONFIG``, multicast off).
What a ROS 2 Jazzy peer with ``rmw_cyclonedds_cpp`` expects, and what is sent:

- topic ``/a/b`` is DDS topic ``rt/a/b``; its DDS type is ``pkg::msg::dds_::Type_``;
- payloads are XCDR1 little endian: exactly the bytes of ``fg_msgs_py.serialize``
  (encapsulation header ``00 01`` with the padding count in the options), written
  and taken as raw bytes through the C layer of cyclonedds-python
  (``ddspy_write`` / ``ddspy_take``); the IdlStruct mirror of each type only
  supplies the XTypes type information and the normalisation of received data;
- endpoint user data ``typehash=RIHS01_<hex>;``, participant user data ``enclave=/;``;
- services on ``rq/<service>Request`` / ``rr/<service>Reply`` with the
  ``{uint64 client_guid; int64 sequence}`` prefix (client guid = the 64-bit
  instance handle of the client's request writer; sequence numbers from one
  process-wide counter starting at 1);
- the node graph on ``ros_discovery_info`` (``rmw_dds_common/ParticipantEntitiesInfo``,
  reliable, transient local, keep last 1) plus the DDS builtin topics
  DCPSParticipant / DCPSPublication / DCPSSubscription.

Reader callbacks run on Cyclone's listener threads; they decode samples and hand
them to the executor through ``Context.post``, so node callbacks still run on
the executor thread, one at a time.
"""

from __future__ import annotations

import ctypes
import itertools
import os
import struct
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import fg_msgs_py
from fg_nodes.runtime.context import Context, register_backend
from fg_nodes.runtime.logging import RcutilsLogger
from fg_nodes.runtime.qos import (
    INFINITE_NS,
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_services_default,
)

if TYPE_CHECKING:
    from fg_nodes.runtime.node import Client, Future, Node, Service, Subscription

#: The only Cyclone DDS configuration this backend uses: loopback, unicast, no multicast.
LOOPBACK_CONFIG = (
    '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces>'
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto"
    "</ParticipantIndex><MaxAutoParticipantIndex>100</MaxAutoParticipantIndex><Peers>"
    '<Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
)
#: Same, without peers: ``ROS_AUTOMATIC_DISCOVERY_RANGE=OFF`` (no discovery beyond the process).
NO_PEERS_CONFIG = LOOPBACK_CONFIG.replace('<Peers><Peer address="127.0.0.1"/></Peers>', "")

#: Participant lease duration (s): how long a peer that died without saying so stays in the graph.
PARTICIPANT_LEASE_S = 3.0
#: Longest wait (s) of a server for the requesting client's reply reader before it replies.
REPLY_MATCH_WAIT_S = 0.5

_log = RcutilsLogger("fg_nodes.dds")
_TAKE_MASK = 0xFFFFFFFF  # any sample, view and instance state
_TAKE_BATCH = 256
_ALIVE = 16  # InstanceState.Alive
_HEADER = struct.Struct("<Qq")


class DdsError(RuntimeError):
    """A Cyclone DDS operation of the dds backend failed."""


class DdsConfigError(DdsError):
    """The environment asks for a DDS setup this backend refuses (a bad domain id, non-loopback)."""


# -- environment ----------------------------------------------------------------------


def domain_id_from_env() -> int:
    """``ROS_DOMAIN_ID`` as an int in 0..232 (default 0); raises DdsConfigError if invalid."""
    raw = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not raw:
        return 0
    try:
        value = int(raw)
    except ValueError as exc:
        raise DdsConfigError(f"ROS_DOMAIN_ID must be an integer 0..232, got {raw!r}") from exc
    if not 0 <= value <= 232:
        raise DdsConfigError(f"ROS_DOMAIN_ID must be in 0..232, got {value}")
    return value


def config_from_env() -> str:
    """The Cyclone XML for ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (LOCALHOST by default, or OFF).

    SUBNET and SYSTEM_DEFAULT would reach other hosts and are refused with DdsConfigError.
    """
    rng = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "").strip().upper() or "LOCALHOST"
    if rng == "LOCALHOST":
        return LOOPBACK_CONFIG
    if rng == "OFF":
        return NO_PEERS_CONFIG
    raise DdsConfigError(
        f"ROS_AUTOMATIC_DISCOVERY_RANGE={rng} is not supported: the dds backend stays on"
        " loopback (LOCALHOST or OFF)"
    )


_domains: dict[int, list[Any]] = {}
_domains_lock = threading.Lock()


def _acquire_domain(domain_id: int, config: str) -> None:
    from cyclonedds.domain import Domain

    with _domains_lock:
        entry = _domains.get(domain_id)
        if entry is None:
            try:
                dom = Domain(domain_id, config)
            except Exception as exc:
                raise DdsError(f"cannot create DDS domain {domain_id}: {exc}") from exc
            _domains[domain_id] = [dom, 1, config]
        else:
            if entry[2] != config:
                raise DdsConfigError(
                    f"DDS domain {domain_id} is already open in this process with another config"
                )
            entry[1] += 1


def _release_domain(domain_id: int) -> None:
    with _domains_lock:
        entry = _domains.get(domain_id)
        if entry is None:
            return
        entry[1] -= 1
        if entry[1] <= 0:
            del _domains[domain_id]
            _delete_entity(entry[0])


def _delete_entity(entity: Any) -> None:
    """Delete a cyclonedds entity (and its children) now rather than at garbage collection."""
    ref = getattr(entity, "_ref", None)
    if ref is not None and ref in entity._entities:
        del entity._entities[ref]
        entity._delete(ref)


# -- names --------------------------------------------------------------------------


def dds_topic_name(ros_topic: str, *, prefix: str = "rt", suffix: str = "") -> str:
    """``/chatter`` -> ``rt/chatter`` (services: ``rq``/``rr`` prefix, Request/Reply suffix)."""
    return f"{prefix}{ros_topic}{suffix}"


def ros_topic_from_dds(name: str) -> str | None:
    """``rt/chatter`` -> ``/chatter``; None for names that are not ROS topics."""
    return name[2:] if name.startswith("rt/") else None


def ros_type_from_dds(type_name: str) -> str:
    """``std_msgs::msg::dds_::String_`` -> ``std_msgs/msg/String`` (unchanged if not that form)."""
    parts = type_name.split("::")
    if len(parts) == 4 and parts[2] == "dds_" and parts[3].endswith("_"):
        return f"{parts[0]}/{parts[1]}/{parts[3][:-1]}"
    return type_name


# -- IdlStruct mirrors of the ROS types -----------------------------------------------

_PRIMS: dict[str, Any] = {}
_idl_cache: dict[str, type] = {}
_idl_lock = threading.RLock()


def _prims() -> dict[str, Any]:
    if not _PRIMS:
        from cyclonedds.idl import types as t

        _PRIMS.update(
            {
                "boolean": bool,
                "octet": t.byte,
                "char": t.char,
                "int8": t.int8,
                "uint8": t.uint8,
                "int16": t.int16,
                "uint16": t.uint16,
                "int32": t.int32,
                "uint32": t.uint32,
                "int64": t.int64,
                "uint64": t.uint64,
                "float": t.float32,
                "double": t.float64,
                "string": str,
            }
        )
    return _PRIMS


def _field_type(spec: str, nested: dict[str, type] | None = None) -> Any:
    from cyclonedds.idl import types as t

    seq: Any = t.sequence  # generic aliases built at run time: Annotated[...] per field
    arr: Any = t.array
    bstr: Any = t.bounded_str
    spec = spec.strip()
    if spec.startswith("sequence<") and spec.endswith(">"):
        inner = spec[len("sequence<") : -1]
        depth = 0
        for i, ch in enumerate(inner):
            depth += (ch == "<") - (ch == ">")
            if ch == "," and depth == 0:
                return seq[_field_type(inner[:i], nested), int(inner[i + 1 :])]
        return seq[_field_type(inner, nested)]
    if spec.endswith("]") and "[" in spec:
        base, _, n = spec[:-1].rpartition("[")
        return arr[_field_type(base, nested), int(n)]
    if spec.startswith("string<") and spec.endswith(">"):
        return bstr[int(spec[len("string<") : -1])]
    prims = _prims()
    if spec in prims:
        return prims[spec]
    if "/" in spec:
        if nested and spec in nested:  # a type known from its description only
            return idl_type(nested[spec])
        return idl_type(fg_msgs_py.get_type(spec))
    raise DdsError(f"no DDS mapping for the ROS field type {spec!r}")


def _fields_of(msg_cls: type) -> dict[str, Any]:
    field_types: dict[str, str] | None = getattr(msg_cls, "_FG_FIELD_TYPES", None)
    if field_types is None:
        raise DdsError(f"{msg_cls!r} is not an fg_msgs_py message class (no field types)")
    nested: dict[str, type] = getattr(msg_cls, "_FG_NESTED", {})
    fields = {name: _field_type(spec, nested) for name, spec in field_types.items()}
    if not fields:  # rosidl gives an empty message one placeholder byte
        fields = {"structure_needs_at_least_one_member": _prims()["uint8"]}
    return fields


def idl_type(msg_cls: type, *, service_prefix: bool = False) -> type:
    """The cyclonedds IdlStruct mirroring ``msg_cls`` under its DDS type name.

    With ``service_prefix`` the struct starts with ``uint64 client_guid; int64
    sequence_number`` (the rmw_cyclonedds request/reply layout).
    """
    from cyclonedds.idl import make_idl_struct

    dds_name = str(getattr(msg_cls, "__dds_type__", "")) or fg_msgs_py.dds_type_name(
        fg_msgs_py.ros_type_name(msg_cls)
    )
    key = dds_name + ("#svc" if service_prefix else "")
    if getattr(msg_cls, "_FG_DYNAMIC", None) is not None:  # described at run time
        key += "#" + repr(sorted(getattr(msg_cls, "_FG_FIELD_TYPES", {}).items()))
    with _idl_lock:
        cached = _idl_cache.get(key)
        if cached is not None:
            return cached
        fields = _fields_of(msg_cls)
        if service_prefix:
            prims = _prims()
            fields = {
                "client_guid_": prims["uint64"],
                "sequence_number_": prims["int64"],
                **fields,
            }
        cls_name = dds_name.replace("::", "_") + ("_svc" if service_prefix else "")
        struct_cls = make_idl_struct(cls_name, dds_name, fields)
        _idl_cache[key] = struct_cls
        return struct_cls


# -- QoS ------------------------------------------------------------------------------


def _dds_qos(qos: QoSProfile, user_data: bytes | None = None) -> Any:
    """Map a QoSProfile one to one onto a cyclonedds Qos (plus XCDR1 and user data)."""
    from cyclonedds.qos import Policy, Qos

    pols: list[Any] = [
        Policy.DataRepresentation(use_cdrv0_representation=True),
        Policy.WriterDataLifecycle(autodispose=False),  # as rmw_cyclonedds: no autodispose
    ]
    if qos.reliability == ReliabilityPolicy.BEST_EFFORT:
        pols.append(Policy.Reliability.BestEffort)
    elif qos.reliability in (ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_AVAILABLE):
        pols.append(Policy.Reliability.Reliable(max_blocking_time=100_000_000))
    if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        pols.append(Policy.Durability.TransientLocal)
    elif qos.durability in (DurabilityPolicy.VOLATILE, DurabilityPolicy.BEST_AVAILABLE):
        pols.append(Policy.Durability.Volatile)
    history: Any = None
    if qos.history == HistoryPolicy.KEEP_ALL:
        history = Policy.History.KeepAll
    elif qos.history == HistoryPolicy.KEEP_LAST:
        history = Policy.History.KeepLast(int(qos.depth))
    if history is not None:
        pols.append(history)
    if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        # what a late joiner gets is the durability service's history (Cyclone's default:
        # the last sample only); rmw_cyclonedds sets it to the endpoint's history, so do we
        pols.append(
            Policy.DurabilityService(
                cleanup_delay=0,
                history=history if history is not None else Policy.History.KeepLast(1),
                max_samples=-1,
                max_instances=-1,
                max_samples_per_instance=-1,
            )
        )
    if qos.deadline_ns < INFINITE_NS:
        pols.append(Policy.Deadline(int(qos.deadline_ns)))
    if qos.lifespan_ns < INFINITE_NS:
        pols.append(Policy.Lifespan(int(qos.lifespan_ns)))
    lease = int(min(qos.liveliness_lease_duration_ns, INFINITE_NS))
    if qos.liveliness == LivelinessPolicy.MANUAL_BY_TOPIC:
        pols.append(Policy.Liveliness.ManualByTopic(lease))
    elif qos.liveliness in (LivelinessPolicy.AUTOMATIC, LivelinessPolicy.BEST_AVAILABLE):
        pols.append(Policy.Liveliness.Automatic(lease))
    if user_data is not None:
        pols.append(Policy.Userdata(user_data))
    return Qos(*pols)


def qos_from_dds(dqos: Any) -> QoSProfile:
    """The QoSProfile of a discovered endpoint's cyclonedds Qos (unset policies: DDS defaults)."""
    from cyclonedds.qos import Policy

    def get(p: Any) -> Any:
        try:
            return dqos[p]
        except (ValueError, TypeError, KeyError):
            return None

    def kind(p: Any) -> str:
        # cyclonedds names its policy classes "Durability.TransientLocal" and so on
        return type(p).__name__.rsplit(".", 1)[-1] if p is not None else ""

    rel = get(Policy.Reliability)
    dur = get(Policy.Durability)
    hist = get(Policy.History)
    dl = get(Policy.Deadline)
    ls = get(Policy.Lifespan)
    lv = get(Policy.Liveliness)
    reliability = (
        ReliabilityPolicy.BEST_EFFORT if kind(rel) == "BestEffort" else ReliabilityPolicy.RELIABLE
    )
    durability = (
        DurabilityPolicy.TRANSIENT_LOCAL
        if kind(dur) in ("TransientLocal", "Transient", "Persistent")
        else DurabilityPolicy.VOLATILE
    )
    if kind(hist) == "KeepAll":
        history, depth = HistoryPolicy.KEEP_ALL, 1
    else:
        history, depth = HistoryPolicy.KEEP_LAST, int(getattr(hist, "depth", 1) or 1)
    liveliness = (
        LivelinessPolicy.MANUAL_BY_TOPIC
        if kind(lv) == "ManualByTopic"
        else LivelinessPolicy.AUTOMATIC
    )

    def ns(p: Any, attr: str) -> int:
        v = getattr(p, attr, None) if p is not None else None
        return INFINITE_NS if v is None or v >= INFINITE_NS else int(v)

    return QoSProfile(
        history=history,
        depth=depth,
        reliability=reliability,
        durability=durability,
        deadline_ns=ns(dl, "deadline"),
        lifespan_ns=ns(ls, "lifespan"),
        liveliness=liveliness,
        liveliness_lease_duration_ns=ns(lv, "lease_duration"),
    )


def _typehash_userdata(msg_cls: type) -> bytes:
    h = str(getattr(msg_cls, "__type_hash__", "") or "")
    if not h:
        h = fg_msgs_py.type_hash(fg_msgs_py.ros_type_name(msg_cls))
    return f"typehash={h};".encode()


def parse_user_data(data: bytes | None) -> dict[str, str]:
    """``k=v;k2=v2;`` user data (rmw_cyclonedds' convention) as a dict."""
    out: dict[str, str] = {}
    if not data:
        return out
    for item in bytes(data).decode("utf-8", "replace").split(";"):
        key, sep, value = item.partition("=")
        if sep:
            out[key] = value
    return out


def endpoint_user_data(ep: Any) -> dict[str, str]:
    """The parsed user data of a discovered endpoint (a cyclonedds ``DcpsEndpoint``)."""
    from cyclonedds.qos import Policy

    try:
        ud = ep.qos[Policy.Userdata]
    except (ValueError, TypeError, KeyError):
        return {}
    return parse_user_data(getattr(ud, "data", None))


#: the RTPS vendor id of eProsima Fast DDS (the first two bytes of its GUID prefixes)
FASTDDS_VENDOR = b"\x01\x0f"


def endpoint_vendor(ep: Any) -> bytes:
    """The RTPS vendor id of a discovered endpoint's participant (b"" if unknown)."""
    key = getattr(ep, "participant_key", None)
    raw = getattr(key, "bytes", b"")
    return bytes(raw[:2])


def csid_to_string(csid: bytes) -> str:
    """A client/service id as rmw_cyclonedds prints it into user data.

    Hex bytes separated by dots, the first one right-aligned in two columns
    (``std::setw(2)`` with the default fill), the others unpadded.
    """
    return f"{csid[0]:2x}" + "".join(f".{b:x}" for b in csid[1:])


# -- payloads ---------------------------------------------------------------------------


def pad_payload(data: bytes) -> bytes:
    """Pad CDR bytes to a multiple of 4, recording the pad count in the encapsulation options."""
    pad = (-len(data)) % 4
    if not pad:
        return data
    return data[:3] + bytes([data[3] | pad]) + data[4:] + b"\0" * pad


def unpad_payload(data: bytes) -> bytes:
    """Undo ``pad_payload``: drop the trailing padding the options byte declares, clear it."""
    if len(data) < 4:
        return data
    pad = data[3] & 3
    if not pad:
        return data
    return data[:3] + bytes([data[3] & ~3]) + data[4 : len(data) - pad]


_service_seq = itertools.count(1)
_service_seq_lock = threading.Lock()


def next_sequence_number() -> int:
    """The process-wide service request counter (1, 2, ...), as rmw_cyclonedds keeps it."""
    with _service_seq_lock:
        return next(_service_seq)


# -- raw writes without the GIL ------------------------------------------------------------


class _SampleContainer(ctypes.Structure):
    """What the cyclonedds-python sertype takes as a sample: a pointer to CDR bytes and a size."""

    _fields_ = [("usample", ctypes.c_void_p), ("usample_size", ctypes.c_size_t)]


_dds_write_fn: Any = None

#: A KeyboardInterrupt (Ctrl-C, or SIGTERM as entry.py maps it) caught inside a reader
#: callback. Cyclone calls a local reader's listener on the writing thread, so a signal
#: that arrives while the main thread is inside ``dds_write`` is raised in a callback
#: under Cyclone's C frames, where it cannot propagate and would be lost. It is kept
#: here and raised once control is back in Python (``raise_deferred_interrupt``).
_deferred_interrupts: list[KeyboardInterrupt] = []


def raise_deferred_interrupt() -> None:
    """Raise the KeyboardInterrupt a reader callback caught, if any (then forget it)."""
    if _deferred_interrupts:
        exc = _deferred_interrupts[0]
        _deferred_interrupts.clear()
        raise exc


def raw_write(writer_ref: int, data: bytes) -> int:
    """``dds_write`` of CDR bytes through ctypes, which releases the GIL during the call.

    ``cyclonedds._clayer.ddspy_write`` keeps the GIL while Cyclone delivers the
    sample to readers of this process; if one of them is running a listener
    on another thread that waits for the GIL, both threads wait for ever.
    Returns the DDS return code (0 on success).
    """
    global _dds_write_fn
    if _dds_write_fn is None:
        from cyclonedds.internal import DDS

        fn = DDS._dll_handle.dds_write
        fn.argtypes = [ctypes.c_int32, ctypes.c_void_p]
        fn.restype = ctypes.c_int32
        _dds_write_fn = fn
    buf = ctypes.c_char_p(data)
    container = _SampleContainer(ctypes.cast(buf, ctypes.c_void_p), len(data))
    return int(_dds_write_fn(writer_ref, ctypes.byref(container)))


# -- endpoints ----------------------------------------------------------------------------


class _Writer:
    """A raw-bytes DataWriter on a DDS topic."""

    def __init__(
        self,
        ctx: DdsContext,
        topic: str,
        msg_cls: type,
        qos: QoSProfile,
        *,
        service: bool,
        user_data: bytes = b"",
    ) -> None:
        from cyclonedds.pub import DataWriter

        tp = ctx._topic(topic, msg_cls, service=service)
        try:
            self.writer = DataWriter(
                ctx.participant, tp, qos=_dds_qos(qos, user_data + _typehash_userdata(msg_cls))
            )
        except Exception as exc:
            raise DdsError(f"cannot create a DDS writer on {topic}: {exc}") from exc
        self.guid = self.writer.guid.bytes
        self.ref = self.writer._ref

    def write(self, data: bytes) -> None:
        ret = raw_write(self.ref, pad_payload(data))
        raise_deferred_interrupt()  # a Ctrl-C that arrived during a local delivery
        if ret < 0:
            raise DdsError(f"DDS write failed with code {ret}")

    def matched(self) -> int:
        return len(self.writer.get_matched_subscriptions())

    def destroy(self) -> None:
        _delete_entity(self.writer)


class _Reader:
    """A raw-bytes DataReader calling ``on_payload(bytes, sample_info)`` on a listener thread."""

    def __init__(
        self,
        ctx: DdsContext,
        topic: str,
        msg_cls: type,
        qos: QoSProfile,
        on_payload: Callable[[bytes, Any], None],
        *,
        service: bool,
        user_data: bytes = b"",
    ) -> None:
        from cyclonedds.core import Listener
        from cyclonedds.sub import DataReader

        self._on_payload = on_payload
        self.topic = topic
        self._lock = threading.Lock()
        self.alive = True
        tp = ctx._topic(topic, msg_cls, service=service)
        self._listener = Listener(on_data_available=self._on_data)
        try:
            self.reader = DataReader(
                ctx.participant,
                tp,
                qos=_dds_qos(qos, user_data + _typehash_userdata(msg_cls)),
                listener=self._listener,
            )
        except Exception as exc:
            raise DdsError(f"cannot create a DDS reader on {topic}: {exc}") from exc
        self.guid = self.reader.guid.bytes
        self._on_data(self.reader)  # samples that arrived before the listener was attached
        raise_deferred_interrupt()

    def _on_data(self, reader: Any) -> None:
        try:
            self._take_all(reader)
        except KeyboardInterrupt as exc:  # see _deferred_interrupts
            _deferred_interrupts.append(exc)

    def _take_all(self, reader: Any) -> None:
        from cyclonedds._clayer import ddspy_take

        if reader is None:  # called while the reader is still being created
            reader = getattr(self, "reader", None)
            if reader is None:
                return
        with self._lock:
            if not self.alive:
                return
            while True:
                ret = ddspy_take(reader._ref, _TAKE_MASK, _TAKE_BATCH)
                if isinstance(ret, int) or not ret:
                    return
                for data, info in ret:
                    if not info.valid_data:  # a leaving writer yields a sample without data
                        continue
                    try:
                        self._on_payload(unpad_payload(data), info)
                    except Exception as exc:  # never let one sample kill the listener
                        _log.error(f"dropping a sample on {self.topic}: {exc!r}")
                if len(ret) < _TAKE_BATCH:
                    return

    def matched(self) -> int:
        return len(self.reader.get_matched_publications())

    def destroy(self) -> None:
        with self._lock:
            self.alive = False
        _delete_entity(self.reader)


class _Pub:
    def __init__(
        self, ctx: DdsContext, node: Node, topic: str, msg_type: type, qos: QoSProfile
    ) -> None:
        self.ctx, self.node, self.topic, self.msg_type, self.qos = ctx, node, topic, msg_type, qos
        name = topic.lstrip("/") if qos.avoid_ros_namespace_conventions else dds_topic_name(topic)
        self.w = _Writer(ctx, name, msg_type, qos, service=False)
        ctx._add_entity(node, self.w.guid, writer=True)

    def publish(self, msg: Any) -> None:
        if isinstance(msg, (bytes, bytearray, memoryview)):  # already serialized, as rclpy
            self.w.write(bytes(msg))
            return
        self.w.write(fg_msgs_py.serialize(msg))

    def subscription_count(self) -> int:
        return self.w.matched()

    def destroy(self) -> None:
        self.ctx._remove_entity(self.node, self.w.guid)
        self.w.destroy()


class _Sub:
    def __init__(self, ctx: DdsContext, node: Node, sub: Subscription) -> None:
        self.ctx, self.node, self.sub = ctx, node, sub
        qos = sub.qos_profile
        depth = None if qos.history == HistoryPolicy.KEEP_ALL else qos.depth
        self.pending: deque[Any] = deque(maxlen=depth)
        self._plock = threading.Lock()
        self.alive = True
        topic = sub.topic_name
        name = topic.lstrip("/") if qos.avoid_ros_namespace_conventions else dds_topic_name(topic)
        self.r = _Reader(ctx, name, sub.msg_type, qos, self._on_payload, service=False)
        ctx._add_entity(node, self.r.guid, writer=False)

    def _on_payload(self, data: bytes, info: Any) -> None:
        if self.sub.raw:  # the serialized message itself, as rclpy's raw subscriptions
            msg: Any = data
        else:
            try:
                msg = fg_msgs_py.deserialize(data, self.sub.msg_type)
            except Exception as exc:  # a malformed sample must not stop the listener
                self.node.get_logger().error(
                    f"dropping a malformed sample on {self.sub.topic_name}: {exc}"
                )
                return
        with self._plock:
            dropped = self.pending.maxlen is not None and len(self.pending) == self.pending.maxlen
            self.pending.append(msg)
        if not dropped:
            self.ctx.post(self.node, self, self._run)

    def _run(self) -> None:
        with self._plock:
            if not (self.alive and self.pending):
                return
            msg = self.pending.popleft()
        self.sub.callback(msg)

    def publisher_count(self) -> int:
        return self.r.matched()

    def destroy(self) -> None:
        self.alive = False
        self.ctx._remove_entity(self.node, self.r.guid)
        self.r.destroy()


def _service_topics(srv_name: str) -> tuple[str, str]:
    return (
        dds_topic_name(srv_name, prefix="rq", suffix="Request"),
        dds_topic_name(srv_name, prefix="rr", suffix="Reply"),
    )


def _matched(lookup: Callable[[int], Any], handle: int) -> Any:
    try:
        return lookup(handle)
    except Exception:  # the endpoint left between listing and lookup
        return None


class _Srv:
    def __init__(self, ctx: DdsContext, node: Node, srv: Service) -> None:
        self.ctx, self.node, self.srv = ctx, node, srv
        self.warned_foreign = False
        rq, rr = _service_topics(srv.srv_name)
        qos = qos_profile_services_default
        self.service_id = csid_to_string(ctx._next_csid())
        ud = f"serviceid={self.service_id};".encode()
        self.replies = _Writer(ctx, rr, srv.srv_type.Response, qos, service=True, user_data=ud)
        self.requests = _Reader(
            ctx, rq, srv.srv_type.Request, qos, self._on_request, service=True, user_data=ud
        )
        ctx._add_entity(node, self.replies.guid, writer=True)
        ctx._add_entity(node, self.requests.guid, writer=False)

    def _on_request(self, data: bytes, info: Any) -> None:
        try:
            req, guid, seq = fg_msgs_py.deserialize_service_payload(data, self.srv.srv_type.Request)
        except Exception as exc:
            self.node.get_logger().error(
                f"dropping a malformed request on {self.srv.srv_name}: {exc}"
            )
            return
        writer_handle = info.publication_handle
        if self._from_fastdds(writer_handle):
            return

        def handle() -> None:
            client_id = self._client_id(writer_handle)
            try:
                response = self.srv.handle_request(req)
            except Exception as exc:  # reported like rclpy: the client gets no reply
                self.node.get_logger().error(f"service {self.srv.srv_name} failed: {exc!r}")
                return
            self._wait_for_reply_reader(client_id)
            self.replies.write(fg_msgs_py.serialize_service_payload(response, guid, seq))

        self.ctx.post(self.node, self, handle)

    def _from_fastdds(self, publication_handle: int) -> bool:
        """True (logged once) if the request comes from a Fast DDS participant's client.

        rmw_fastrtps sends the request without the ``{guid, seq}`` prefix and expects
        the reply's identity in the RTPS inline QoS: no reply of this server reaches it.
        """
        ep = _matched(self.requests.reader.get_matched_publication_data, publication_handle)
        if ep is None or endpoint_vendor(ep) != FASTDDS_VENDOR:
            return False
        if not self.warned_foreign:
            self.warned_foreign = True
            self.node.get_logger().error(
                f"service {self.srv.srv_name}: a request from a Fast DDS participant"
                " (rmw_fastrtps) is not answered: ROS 2 services do not cross DDS vendors"
            )
        return True

    def _client_id(self, publication_handle: int) -> str | None:
        """The ``clientid`` user data of the request writer (None: unknown or not given)."""
        try:
            ep = self.requests.reader.get_matched_publication_data(publication_handle)
        except Exception:
            return None
        return endpoint_user_data(ep).get("clientid") if ep is not None else None

    def _wait_for_reply_reader(self, client_id: str | None) -> None:
        """Wait (bounded) until the reply writer matches the requesting client's reply reader.

        Discovery is not symmetric: the client may see the server before the
        server's reply writer knows the client's reply reader, and a reply
        written then would be lost. As in rmw_cyclonedds the reader is found
        by the ``clientid`` in its user data; a client without one is trusted.
        """
        if client_id is None:
            return
        deadline = time.monotonic() + REPLY_MATCH_WAIT_S
        w = self.replies.writer
        while True:
            for h in w.get_matched_subscriptions():
                try:
                    ep = w.get_matched_subscription_data(h)
                except Exception:
                    continue
                if ep is not None and endpoint_user_data(ep).get("clientid") == client_id:
                    return
            if time.monotonic() > deadline:
                self.node.get_logger().warning(
                    f"service {self.srv.srv_name}: the client's reply reader is not matched"
                    f" after {REPLY_MATCH_WAIT_S} s; replying anyway"
                )
                return
            time.sleep(0.002)

    def destroy(self) -> None:
        self.ctx._remove_entity(self.node, self.replies.guid)
        self.ctx._remove_entity(self.node, self.requests.guid)
        self.requests.destroy()
        self.replies.destroy()


class _Cli:
    def __init__(self, ctx: DdsContext, node: Node, cli: Client) -> None:
        self.ctx, self.node, self.cli = ctx, node, cli
        rq, rr = _service_topics(cli.srv_name)
        qos = qos_profile_services_default
        self._pending: dict[int, Future] = {}
        self._lock = threading.Lock()
        self.foreign_server = False
        self.client_id = csid_to_string(ctx._next_csid())
        ud = f"clientid={self.client_id};".encode()
        self.requests = _Writer(ctx, rq, cli.srv_type.Request, qos, service=True, user_data=ud)
        self.guid = int(self.requests.writer.get_instance_handle()) & 0xFFFFFFFFFFFFFFFF
        self.replies = _Reader(
            ctx, rr, cli.srv_type.Response, qos, self._on_reply, service=True, user_data=ud
        )
        ctx._add_entity(node, self.requests.guid, writer=True)
        ctx._add_entity(node, self.replies.guid, writer=False)

    def send(self, request: Any, future: Future) -> None:
        seq = next_sequence_number()
        with self._lock:
            self._pending[seq] = future
        self.requests.write(fg_msgs_py.serialize_service_payload(request, self.guid, seq))

    def _on_reply(self, data: bytes, info: Any) -> None:
        if len(data) < 20:
            return
        guid, seq = _HEADER.unpack_from(data, 4)
        if guid != self.guid:  # a reply to another client on the same service
            return
        with self._lock:
            future = self._pending.pop(seq, None)
        if future is None:
            return
        try:
            resp, _, _ = fg_msgs_py.deserialize_service_payload(data, self.cli.srv_type.Response)
        except Exception as exc:
            err = DdsError(f"malformed reply from {self.cli.srv_name}: {exc}")
            self.ctx.post(self.node, self, lambda: future.set_exception(err))
            return
        self.ctx.post(self.node, self, lambda: future.set_result(resp))

    def service_is_ready(self) -> bool:
        """rmw_cyclonedds' test: a matched request reader and reply writer of one server.

        The pair is recognised by equal ``serviceid`` user data; servers that
        announce none count if both kinds of endpoint are matched at all. A server
        of a Fast DDS participant (rmw_fastrtps) never counts: it carries the
        request identity outside the payload, so it cannot answer this client
        (:attr:`foreign_server` says one was seen).
        """
        readers = [
            h
            for h in self.requests.writer.get_matched_subscriptions()
            if not self._foreign(_matched(self.requests.writer.get_matched_subscription_data, h))
        ]
        writers = [
            h
            for h in self.replies.reader.get_matched_publications()
            if not self._foreign(_matched(self.replies.reader.get_matched_publication_data, h))
        ]
        ids = set()
        for h in readers:
            ep = _matched(self.requests.writer.get_matched_subscription_data, h)
            sid = endpoint_user_data(ep).get("serviceid") if ep is not None else None
            if sid is not None:
                ids.add(sid)
        if not ids:
            return bool(readers) and bool(writers)
        for h in writers:
            ep = _matched(self.replies.reader.get_matched_publication_data, h)
            if ep is not None and endpoint_user_data(ep).get("serviceid") in ids:
                return True
        return False

    def _foreign(self, ep: Any) -> bool:
        if ep is not None and endpoint_vendor(ep) == FASTDDS_VENDOR:
            self.foreign_server = True
            return True
        return False

    def unreachable_reason(self) -> str | None:
        """Why no server is usable although one is in the graph (None if no such reason)."""
        if self.foreign_server and not self.service_is_ready():
            return (
                f"{self.cli.srv_name} is served by a Fast DDS participant (rmw_fastrtps):"
                " ROS 2 services do not cross DDS vendors; call it from an rclpy client"
                " (--backend rclpy)"
            )
        return None

    def destroy(self) -> None:
        self.ctx._remove_entity(self.node, self.requests.guid)
        self.ctx._remove_entity(self.node, self.replies.guid)
        self.replies.destroy()
        self.requests.destroy()


# -- the context --------------------------------------------------------------------------


class _Graph:
    """The discovered graph: participants, endpoints, and the nodes announced by peers."""

    def __init__(self, ctx: DdsContext) -> None:
        from cyclonedds.builtin import (
            BuiltinDataReader,
            BuiltinTopicDcpsParticipant,
            BuiltinTopicDcpsPublication,
            BuiltinTopicDcpsSubscription,
        )

        dp = ctx.participant
        self.lock = threading.Lock()
        self.participants = BuiltinDataReader(dp, BuiltinTopicDcpsParticipant)
        self.publications = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
        self.subscriptions = BuiltinDataReader(dp, BuiltinTopicDcpsSubscription)
        self.alive_pp: dict[int, bytes] = {}
        self.pubs: dict[int, Any] = {}
        self.subs: dict[int, Any] = {}
        self.infos: dict[bytes, Any] = {}
        self.info_cls = fg_msgs_py.get_type("rmw_dds_common/msg/ParticipantEntitiesInfo")

    @staticmethod
    def _drain(reader: Any, table: dict[int, Any], value: Callable[[Any], Any]) -> None:
        while True:
            samples = reader.take(N=_TAKE_BATCH)
            for s in samples:
                info = s.sample_info
                if info.instance_state == _ALIVE and info.valid_data:
                    table[info.instance_handle] = value(s)
                elif info.instance_state != _ALIVE:
                    table.pop(info.instance_handle, None)
            if len(samples) < _TAKE_BATCH:
                return

    def refresh(self) -> None:
        with self.lock:
            self._drain(self.participants, self.alive_pp, lambda s: s.key.bytes)
            self._drain(self.publications, self.pubs, lambda s: s)
            self._drain(self.subscriptions, self.subs, lambda s: s)

    def add_info(self, data: bytes) -> None:
        try:
            msg = fg_msgs_py.deserialize(data, self.info_cls)
        except Exception:
            return
        with self.lock:
            self.infos[bytes(msg.gid.data)] = msg

    def remote_infos(self, own: bytes) -> list[Any]:
        alive = set(self.alive_pp.values())
        return [m for g, m in self.infos.items() if g != own and g in alive]

    def destroy(self) -> None:
        for r in (self.participants, self.publications, self.subscriptions):
            _delete_entity(r)


class DdsContext(Context):
    """Nodes of one process on Cyclone DDS (loopback only), visible to ROS 2 Jazzy peers.

    ``domain_id`` defaults to ``ROS_DOMAIN_ID`` (0..232, default 0); the Cyclone
    configuration is ``LOOPBACK_CONFIG`` (``ROS_AUTOMATIC_DISCOVERY_RANGE=OFF``:
    no peers). A peer that dies without leaving the graph is dropped after the
    participant lease, ``PARTICIPANT_LEASE_S`` seconds.
    """

    backend_name = "dds"
    supports_dynamic_types = True  # readers carry the CDR bytes, and need only the layout

    def __init__(
        self,
        args: Sequence[str] | None = None,
        *,
        shuffle_seed: int | None = None,
        domain_id: int | None = None,
    ) -> None:
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.qos import Policy, Qos

        super().__init__(args, shuffle_seed=shuffle_seed)
        self.domain_id = domain_id_from_env() if domain_id is None else int(domain_id)
        if not 0 <= self.domain_id <= 232:
            raise DdsConfigError(f"DDS domain id must be in 0..232, got {self.domain_id}")
        _acquire_domain(self.domain_id, config_from_env())
        try:
            self.participant = DomainParticipant(
                self.domain_id,
                qos=Qos(
                    Policy.Userdata(b"enclave=/;"),
                    Policy.Liveliness.Automatic(int(PARTICIPANT_LEASE_S * 1e9)),
                ),
            )
        except Exception as exc:
            _release_domain(self.domain_id)
            raise DdsError(f"cannot create a DDS participant on domain {self.domain_id}") from exc
        self.gid = self.participant.guid.bytes
        self._topics: dict[str, tuple[Any, str]] = {}
        self._csid = 0
        self._entities_lock = threading.Lock()
        self._node_entities: dict[Node, tuple[list[bytes], list[bytes]]] = {}
        self._graph = _Graph(self)
        info_cls = self._graph.info_cls
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._info_writer = _Writer(self, "ros_discovery_info", info_cls, latched, service=False)
        # one keyless instance carries every participant's announcement: the reader keeps all
        # (as rmw_cyclonedds does) so a burst from several peers is not overwritten before take
        self._info_reader = _Reader(
            self,
            "ros_discovery_info",
            info_cls,
            QoSProfile(history=HistoryPolicy.KEEP_ALL, durability=DurabilityPolicy.TRANSIENT_LOCAL),
            lambda data, _info: self._graph.add_info(data),
            service=False,
        )
        self._closed = False
        self._publish_graph()

    def describe(self) -> str:
        """The backend and the domain, for logs."""
        return f"dds backend (Cyclone DDS, domain {self.domain_id})"

    # -- work queue --------------------------------------------------------------------
    def take(self, nodes: set[Node]) -> Callable[[], None] | None:
        """The next work item; first a Ctrl-C that a reader callback caught (it ends the spin)."""
        raise_deferred_interrupt()
        return super().take(nodes)

    # -- lifecycle ---------------------------------------------------------------------
    def shutdown(self) -> None:
        """Destroy the nodes, then the participant and everything in it."""
        if not self._ok:
            return
        super().shutdown()
        self._closed = True
        self._info_reader.destroy()
        self._info_writer.destroy()
        self._graph.destroy()
        _delete_entity(self.participant)
        _release_domain(self.domain_id)

    def register_node(self, node: Node) -> None:
        """Add a node to the graph and announce it on ``ros_discovery_info``."""
        super().register_node(node)
        with self._entities_lock:
            self._node_entities.setdefault(node, ([], []))
        self._publish_graph()

    def unregister_node(self, node: Node) -> None:
        """Remove a node and announce the change."""
        super().unregister_node(node)
        with self._entities_lock:
            self._node_entities.pop(node, None)
        self._publish_graph()

    # -- internals ---------------------------------------------------------------------
    def _topic(self, name: str, msg_cls: type, *, service: bool) -> Any:
        from cyclonedds.topic import Topic

        idl = idl_type(msg_cls, service_prefix=service)
        tname = idl.__idl_typename__ if hasattr(idl, "__idl_typename__") else ""
        tname = str(getattr(msg_cls, "__dds_type__", tname))
        with self._entities_lock:
            cached = self._topics.get(name)
            if cached is not None:
                if cached[1] != tname:
                    raise TypeError(
                        f"DDS topic {name} already carries {ros_type_from_dds(cached[1])}; cannot"
                        f" use it for {ros_type_from_dds(tname)}"
                    )
                return cached[0]
            try:
                tp: Any = Topic(self.participant, name, idl)
            except Exception as exc:
                raise DdsError(f"cannot create DDS topic {name} of type {tname}: {exc}") from exc
            self._topics[name] = (tp, tname)
            return tp

    def _next_csid(self) -> bytes:
        """A new client/service id: the participant's GUID prefix + a big-endian counter."""
        with self._entities_lock:
            self._csid += 1
            return self.gid[:12] + self._csid.to_bytes(4, "big")

    def _add_entity(self, node: Node, guid: bytes, *, writer: bool) -> None:
        with self._entities_lock:
            lists = self._node_entities.setdefault(node, ([], []))
            lists[1 if writer else 0].append(guid)
        self._publish_graph()

    def _remove_entity(self, node: Node, guid: bytes) -> None:
        with self._entities_lock:
            lists = self._node_entities.get(node)
            if lists is not None:
                for lst in lists:
                    if guid in lst:
                        lst.remove(guid)
        if not self._closed:
            self._publish_graph()

    def participant_info(self) -> Any:
        """This participant's ``rmw_dds_common/ParticipantEntitiesInfo`` (what is announced)."""
        from fg_msgs_py.rmw_dds_common.msg import Gid, NodeEntitiesInfo

        info_cls = self._graph.info_cls
        with self._entities_lock:
            nodes = [
                NodeEntitiesInfo(
                    node_namespace=n.get_namespace(),
                    node_name=n.get_name(),
                    reader_gid_seq=[Gid(data=list(g)) for g in readers],
                    writer_gid_seq=[Gid(data=list(g)) for g in writers],
                )
                for n, (readers, writers) in self._node_entities.items()
            ]
        return info_cls(gid=Gid(data=list(self.gid)), node_entities_info_seq=nodes)

    def _publish_graph(self) -> None:
        if getattr(self, "_closed", True) or not hasattr(self, "_info_writer"):
            return
        self._info_writer.write(fg_msgs_py.serialize(self.participant_info()))

    def _endpoint_nodes(self) -> dict[bytes, tuple[str, str]]:
        """Endpoint GUID -> (node name, namespace), local and announced by peers."""
        out: dict[bytes, tuple[str, str]] = {}
        infos = [self.participant_info(), *self._graph.remote_infos(self.gid)]
        for info in infos:
            for n in info.node_entities_info_seq:
                for g in [*n.reader_gid_seq, *n.writer_gid_seq]:
                    out[bytes(g.data)] = (n.node_name, n.node_namespace)
        return out

    def _endpoints(self, *, publishers: bool) -> list[Any]:
        self._graph.refresh()
        table = self._graph.pubs if publishers else self._graph.subs
        with self._graph.lock:
            return list(table.values())

    # -- transport -----------------------------------------------------------------------
    def create_publisher_handle(
        self, node: Node, topic: str, msg_type: type, qos: QoSProfile
    ) -> Any:
        """A DDS writer on ``rt<topic>``."""
        return _Pub(self, node, topic, msg_type, qos)

    def create_subscription_handle(self, node: Node, sub: Subscription) -> Any:
        """A DDS reader on ``rt<topic>`` delivering through the work queue."""
        return _Sub(self, node, sub)

    def create_service_handle(self, node: Node, srv: Service) -> Any:
        """A request reader and a reply writer for ``srv``."""
        return _Srv(self, node, srv)

    def create_client_handle(self, node: Node, cli: Client) -> Any:
        """A request writer and a reply reader for ``cli``."""
        return _Cli(self, node, cli)

    # -- graph ----------------------------------------------------------------------------
    def topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Every ROS topic (``rt/…``) seen on the domain with its ROS type names."""
        out: dict[str, set[str]] = {}
        for ep in [*self._endpoints(publishers=True), *self._endpoints(publishers=False)]:
            name = ros_topic_from_dds(ep.topic_name)
            if name is not None:
                out.setdefault(name, set()).add(ros_type_from_dds(ep.type_name))
        return sorted((t, sorted(ts)) for t, ts in out.items())

    def service_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Every service with a request reader (a server) on the domain, with its type."""
        out: dict[str, set[str]] = {}
        for ep in self._endpoints(publishers=False):
            n = ep.topic_name
            if n.startswith("rq/") and n.endswith("Request"):
                t = ros_type_from_dds(ep.type_name)
                if t.endswith("_Request"):
                    t = t[: -len("_Request")]
                out.setdefault(n[2 : -len("Request")], set()).add(t)
        return sorted((s, sorted(ts)) for s, ts in out.items())

    def node_names_and_namespaces(self) -> list[tuple[str, str]]:
        """Nodes of this context and those announced by live peers on ``ros_discovery_info``."""
        self._graph.refresh()
        found = {(n.get_name(), n.get_namespace()) for n in self._nodes}
        with self._graph.lock:
            for info in self._graph.remote_infos(self.gid):
                for n in info.node_entities_info_seq:
                    found.add((n.node_name, n.node_namespace))
        return sorted(found)

    def count_publishers(self, topic: str) -> int:
        """Writers on ``rt<topic>`` in the domain (this process included)."""
        name = dds_topic_name(topic)
        return sum(1 for ep in self._endpoints(publishers=True) if ep.topic_name == name)

    def count_subscribers(self, topic: str) -> int:
        """Readers on ``rt<topic>`` in the domain (this process included)."""
        name = dds_topic_name(topic)
        return sum(1 for ep in self._endpoints(publishers=False) if ep.topic_name == name)

    def endpoints_info(self, topic: str, *, publishers: bool) -> list[Any]:
        """``TopicEndpointInfo`` of each writer (or reader) of ``topic``, node names resolved."""
        from fg_nodes.runtime.node import TopicEndpointInfo

        name = dds_topic_name(topic)
        eps = [ep for ep in self._endpoints(publishers=publishers) if ep.topic_name == name]
        with self._graph.lock:
            owners = self._endpoint_nodes()
        out = []
        for ep in eps:
            node_name, ns = owners.get(
                ep.key.bytes, ("_NODE_NAME_UNKNOWN_", "_NODE_NAMESPACE_UNKNOWN_")
            )
            out.append(
                TopicEndpointInfo(
                    node_name,
                    ns,
                    ros_type_from_dds(ep.type_name),
                    qos_from_dds(ep.qos),
                    endpoint_user_data(ep).get("typehash", ""),
                )
            )
        return out

    def _names_and_types_by_node(
        self, node_name: str, node_namespace: str, *, publishers: bool, prefix: str, suffix: str
    ) -> list[tuple[str, list[str]]]:
        eps = self._endpoints(publishers=publishers)
        with self._graph.lock:
            owners = self._endpoint_nodes()
        out: dict[str, set[str]] = {}
        for ep in eps:
            if owners.get(ep.key.bytes) != (node_name, node_namespace):
                continue
            n: str = ep.topic_name
            if not (n.startswith(prefix + "/") and n.endswith(suffix)):
                continue
            t = ros_type_from_dds(ep.type_name)
            for part in ("_Request", "_Response"):
                if suffix and t.endswith(part):
                    t = t[: -len(part)]
            out.setdefault(n[len(prefix) : len(n) - len(suffix)], set()).add(t)
        return sorted((k, sorted(v)) for k, v in out.items())

    def publisher_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Topics a node (of any process) publishes, with types (rclpy's ``…_by_node``)."""
        return self._names_and_types_by_node(
            node_name, node_namespace, publishers=True, prefix="rt", suffix=""
        )

    def subscriber_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Topics a node subscribes to, with types."""
        return self._names_and_types_by_node(
            node_name, node_namespace, publishers=False, prefix="rt", suffix=""
        )

    def service_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Services a node serves (its request readers), with types."""
        return self._names_and_types_by_node(
            node_name, node_namespace, publishers=False, prefix="rq", suffix="Request"
        )

    def client_names_and_types_by_node(
        self, node_name: str, node_namespace: str
    ) -> list[tuple[str, list[str]]]:
        """Services a node calls (its request writers), with types."""
        return self._names_and_types_by_node(
            node_name, node_namespace, publishers=True, prefix="rq", suffix="Request"
        )

    def wait_for_graph(self, predicate: Callable[[], bool], timeout_s: float) -> bool:
        """Poll ``predicate()`` (a graph query) every 10 ms until true or ``timeout_s`` passes."""
        deadline = time.monotonic() + timeout_s
        while True:
            if predicate():
                return True
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)


register_backend("dds", DdsContext)
