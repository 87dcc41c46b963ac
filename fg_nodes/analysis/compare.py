"""Two recorded runs, message by message: does a backend, a machine or a change alter a bag?

The lock-step graph records the same messages, byte for byte at the same log
times, whatever runs it (inproc, dds processes, rclpy, a mixed graph). Two
recordings of a run are compared topic by topic, with the two exceptions the
design has:

- ``/robot_description`` is latched and unstamped: it is logged when the
  recorder received it, so only its bytes are compared;
- on ``/diagnostics`` the host's statuses come from its wall-clock start-up
  (when it could reach the boards), so only the boards' tick-stamped statuses
  are compared.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from pathlib import Path

import fg_msgs_py

#: topics logged at receipt (latched, unstamped): compared by bytes only
UNSTAMPED_TOPICS = ("/robot_description",)
#: nodes whose /diagnostics statuses follow the wall clock
WALL_CLOCK_REPORTERS = ("host",)

Records = list[tuple[int, bytes]]


def messages_by_topic(bag: str | Path) -> dict[str, Records]:
    """Each topic's (log time ns, CDR bytes), in the bag's log-time order."""
    from fg_nodes.bag import BagReader

    out: dict[str, Records] = defaultdict(list)
    for m in BagReader(bag):
        out[m[0]].append((m[2], bytes(m[3])))
    return dict(out)


def board_diagnostics(records: Records) -> Records:
    """The ``/diagnostics`` records without the wall-clock reporters' statuses."""
    out = []
    for t, data in records:
        arr = fg_msgs_py.deserialize(data, "diagnostic_msgs/msg/DiagnosticArray")
        if all(st.name not in WALL_CLOCK_REPORTERS for st in arr.status):
            out.append((t, data))
    return out


def comparable(topic: str, records: Records) -> list[tuple[int, bytes]] | list[bytes]:
    """What of ``topic``'s records must be equal in two recordings of one run."""
    if topic in UNSTAMPED_TOPICS:
        return [b for _, b in records]
    if topic == "/diagnostics":
        return board_diagnostics(records)
    return records


def compare_runs(
    got: str | Path,
    want: str | Path,
    *,
    absent: Iterable[str] = (),
    extra: Iterable[str] = (),
    before_ns: int | None = None,
) -> list[str]:
    """The differences of bag ``got`` from bag ``want``, one line each; empty if none.

    ``absent``: topics of ``want`` that ``got`` does not carry (and must not).
    ``extra``: topics ``got`` carries that ``want`` does not (a node added to the graph).
    ``before_ns``: compare only the messages logged before this time (ns): a run a fault
    cut short against the whole run.
    """
    g, w = messages_by_topic(got), messages_by_topic(want)
    if before_ns is not None:
        g, w = ({t: [r for r in rs if r[0] < before_ns] for t, rs in d.items()} for d in (g, w))
    skip = set(absent)
    out = []
    for topic in sorted(set(w) - set(g) - skip):
        out.append(f"{topic}: missing ({len(w[topic])} messages in the reference)")
    for topic in sorted(set(g) - set(w) - set(extra)):
        out.append(f"{topic}: not in the reference ({len(g[topic])} messages)")
    for topic in sorted(skip & set(g)):
        out.append(f"{topic}: expected absent, has {len(g[topic])} messages")
    for topic in sorted((set(g) & set(w)) - skip):
        a, b = comparable(topic, g[topic]), comparable(topic, w[topic])
        if a == b:
            continue
        first = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), None)
        where = (
            f"first difference at message {first}"
            if first is not None
            else "one is a prefix of the other"
        )
        out.append(f"{topic}: {len(a)} messages against {len(b)}, {where}")
    return out
