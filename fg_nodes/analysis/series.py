"""Time series of an alignment run, read from its bag (and only from the bag).

Sources, by topic (``docs/graph.md``):

- joint angles: ``/plant/true_joint_states`` (link-side q, rad), else ``/joint_states``
  (encoder q, rad);
- endpoint force f_e = (f_x, f_y, m_z) (N, N, N·m; base frame, moments about the
  fixture origin): ``/jr3/wrench`` (sensed), else ``/plant/true_wrench``;
- fixel contact forces (N): ``/plant/contact_forces`` (true), else ``/sequencer/fixel_forces``;
- sequencer status: ``/sequencer/status`` key/values (``state``, ``outcome``, ...);
- commanded joint velocities q̇_des (rad/s) of joints 1, 2, 4: ``/sequencer/command``
  (``ServoCommand`` view), the velocity commands of the thesis' section 5 plots.

Every time is the message's own sample time in seconds: its header stamp (or a view's
``stamp_ns``), which the graph's recorder also makes the log time. A topic whose messages
carry no stamp (all zero) is timed by its log time instead. So a bag that ``ros2 bag
record`` wrote without ``--use-sim-time``, whose log times are wall-clock receive times,
still gives the run's simulated times.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import fg_msgs_py
from fg_msgs_py.views import decode_view
from fg_nodes.bag import BagReader
from fg_nodes.runtime.clock import stamp_ns

FloatArray = NDArray[np.float64]

JOINT_TOPICS = ("/plant/true_joint_states", "/joint_states")
WRENCH_TOPICS = ("/jr3/wrench", "/plant/true_wrench")
CONTACT_TOPICS = ("/plant/contact_forces", "/sequencer/fixel_forces")
STATUS_TOPIC = "/sequencer/status"
COMMAND_TOPIC = "/sequencer/command"


class AnalysisError(ValueError):
    """A bag lacks what an analysis needs, or an analysis setting is invalid."""


@dataclass
class Series:
    """One sampled signal: times ``t`` (s, shape (n,)) and values (shape (n, k))."""

    topic: str
    t: FloatArray
    values: FloatArray
    labels: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.t.shape[0])


@dataclass
class RunData:
    """What the analysis reads from one bag."""

    path: Path
    joints: Series | None = None
    wrench: Series | None = None
    contact: Series | None = None
    status: list[tuple[float, dict[str, str]]] = field(default_factory=list)
    topics: tuple[str, ...] = ()
    #: commanded joint velocities q̇_des (rad/s), joints 1, 2, 4
    velocity_command: Series | None = None


def _series(topic: str, rows: list[tuple[float, list[float]]], labels: Iterable[str]) -> Series:
    labels = tuple(labels)
    if not rows:
        return Series(topic, np.zeros(0), np.zeros((0, len(labels))), labels)
    t = np.array([r[0] for r in rows], dtype=float)
    v = np.array([r[1] for r in rows], dtype=float)
    return Series(topic, t, v.reshape(len(rows), -1), labels)


def _sample_ns(msg: Any) -> int:
    """A message's own sample time in ns: its header stamp, a view's stamp_ns, else 0."""
    header = getattr(msg, "header", None)
    if header is not None:
        return stamp_ns(header.stamp)
    try:
        return int(getattr(decode_view(msg), "stamp_ns"))  # noqa: B009
    except (ValueError, TypeError, AttributeError):
        return 0


def load_run(path: Path | str, *, recover: bool = False) -> RunData:
    """Read a run's joint angles, endpoint forces, contact forces and status from its bag.

    ``recover`` reads a truncated bag (a killed recorder) as far as it goes.
    Raises :class:`fg_nodes.bag.BagError` for an unreadable bag.
    """
    reader = BagReader(path, recover=recover)
    topics = set(reader.topics())
    joint_topic = next((t for t in JOINT_TOPICS if t in topics), None)
    wrench_topic = next((t for t in WRENCH_TOPICS if t in topics), None)
    contact_topic = next((t for t in CONTACT_TOPICS if t in topics), None)
    wanted = {x for x in (joint_topic, wrench_topic, contact_topic) if x}
    for extra in (STATUS_TOPIC, COMMAND_TOPIC):
        if extra in topics:
            wanted.add(extra)
    joints: list[tuple[float, list[float]]] = []
    joint_names: list[str] = []
    wrench: list[tuple[float, list[float]]] = []
    contact: list[tuple[float, list[float]]] = []
    status: list[tuple[float, dict[str, str]]] = []
    commands: list[tuple[float, list[float]]] = []
    raw: dict[str, list[tuple[int, int, Any]]] = {}
    for topic, type_name, t_ns, data in reader.messages(sorted(wanted)):
        msg = fg_msgs_py.deserialize(data, type_name)
        raw.setdefault(topic, []).append((_sample_ns(msg), t_ns, msg))
    timed: list[tuple[str, float, Any]] = []
    for topic, rows in raw.items():
        stamped = any(s for s, _, _ in rows)
        timed += [(topic, (s if stamped else log) * 1e-9, msg) for s, log, msg in rows]
    for topic, t, msg in timed:
        if topic == joint_topic:
            if not joint_names:
                joint_names = list(msg.name) or [f"q{i}" for i in range(len(msg.position))]
            joints.append((t, list(msg.position)))
        elif topic == wrench_topic:
            w = msg.wrench
            wrench.append((t, [w.force.x, w.force.y, w.torque.z]))
        elif topic == contact_topic:
            contact.append((t, [float(f) for f in getattr(decode_view(msg), "forces")]))  # noqa: B009
        elif topic == STATUS_TOPIC:
            for st in msg.status:
                status.append((t, {kv.key: kv.value for kv in st.values}))
        elif topic == COMMAND_TOPIC:
            try:
                qd = getattr(decode_view(msg), "qd_des")  # noqa: B009
            except (ValueError, TypeError, AttributeError):
                continue  # not a ServoCommand: no velocity commands from it
            commands.append((t, [float(x) for x in qd]))
    ncontact = len(contact[0][1]) if contact else 3
    return RunData(
        path=Path(path),
        joints=_series(joint_topic, joints, joint_names) if joint_topic else None,
        wrench=_series(wrench_topic, wrench, ("f_x", "f_y", "m_z")) if wrench_topic else None,
        contact=(
            _series(contact_topic, contact, [f"fixel {i + 1}" for i in range(ncontact)])
            if contact_topic
            else None
        ),
        status=status,
        topics=tuple(sorted(topics)),
        velocity_command=(
            _series(COMMAND_TOPIC, commands, ("q1_dot_des", "q2_dot_des", "q4_dot_des"))
            if commands
            else None
        ),
    )
