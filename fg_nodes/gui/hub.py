"""The state the GUI shows, shared between the host node's thread and the web server's.

The node side (:mod:`fg_nodes.gui.bridge`) calls :meth:`Hub.publish` with events (JSON-ready
dicts); the hub folds each into its snapshot and hands it to every connected page through
that page's own queue on the server's event loop. The server side puts the page's requests
in :attr:`Hub.requests`, which the node drains on its own thread, and answers through the
``reply`` callable given with each request. Nothing here touches the middleware.
"""

from __future__ import annotations

import asyncio
import copy
import queue
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

#: plot samples kept per series for a page that connects later (the live window)
HISTORY = 2000
#: events waiting for one page beyond which new ones are not queued for it
PAGE_BACKLOG = 1000


@dataclass
class Request:
    """One request of a page, answered through ``reply`` (from any thread)."""

    body: dict[str, Any]
    reply: Callable[[dict[str, Any]], None]


class Hub:
    """Snapshot, subscribers and the request queue (module docstring)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._snapshot: dict[str, Any] = {
            "boards": {},  # node -> {"schema": board, "present": bool, "values": {...}}
            "specs": {},  # schema board -> [spec dicts]
            "sequencer": {},  # the last /sequencer/status key/values
            "diagnostics": {},  # status name -> {level, message, hardware_id, values, wall}
            "sequences": [],
            "sim_time": 0.0,
            "host": {},
        }
        self._series: dict[str, deque[tuple[float, list[float]]]] = {}
        self._series_labels: dict[str, list[str]] = {}
        self._subscribers: list[tuple[asyncio.AbstractEventLoop, asyncio.Queue[Any]]] = []
        self.requests: queue.Queue[Request] = queue.Queue()
        #: events not queued for a page that had PAGE_BACKLOG waiting
        self.dropped = 0

    # -- node side ------------------------------------------------------------------------
    def set(self, key: str, value: Any) -> None:
        """Replace one top-level entry of the snapshot (no event)."""
        with self._lock:
            self._snapshot[key] = value

    def publish(self, event: dict[str, Any]) -> None:
        """Fold ``event`` into the snapshot and send it to every page."""
        with self._lock:
            self._fold(event)
            subs = list(self._subscribers)
        for loop, q in subs:
            if q.qsize() >= PAGE_BACKLOG:
                # the page (or its connection) cannot keep up: it misses this event, and
                # a reload gets the whole state from the snapshot
                self.dropped += 1
                continue
            try:
                loop.call_soon_threadsafe(q.put_nowait, event)
            except RuntimeError:  # the loop has closed: the page is gone
                self.unsubscribe(q)

    def _fold(self, ev: dict[str, Any]) -> None:
        snap = self._snapshot
        kind = ev.get("type")
        if kind == "board":
            snap["boards"].setdefault(ev["node"], {"values": {}}).update(
                {k: v for k, v in ev.items() if k in ("schema", "present", "error")}
            )
            if "values" in ev:
                snap["boards"][ev["node"]]["values"].update(ev["values"])
        elif kind == "param":
            entry = snap["boards"].setdefault(ev["node"], {"values": {}})
            entry["values"][ev["name"]] = ev["value"]
        elif kind == "sequencer":
            snap["sequencer"] = ev["status"]
        elif kind == "diagnostic":
            snap["diagnostics"][ev["name"]] = {k: v for k, v in ev.items() if k != "type"}
        elif kind == "samples":
            hist = self._series.setdefault(ev["series"], deque(maxlen=HISTORY))
            self._series_labels[ev["series"]] = ev["labels"]
            hist.extend(zip(ev["t"], ev["v"], strict=True))
            if ev["t"]:
                snap["sim_time"] = max(snap["sim_time"], ev["t"][-1])
        elif kind == "host":
            snap["host"].update(ev["host"])

    # -- server side ----------------------------------------------------------------------
    def snapshot(self) -> dict[str, Any]:
        """A deep copy of the state, with the live plot history."""
        with self._lock:
            snap = copy.deepcopy(self._snapshot)
            snap["series"] = {
                name: {
                    "labels": self._series_labels[name],
                    "t": [t for t, _ in rows],
                    "v": [v for _, v in rows],
                }
                for name, rows in self._series.items()
            }
        return snap

    def snapshot_q(self) -> list[float] | None:
        """The arm's last configuration seen (rad, joints 1, 2, 4), None before any."""
        with self._lock:
            q = self._snapshot.get("q")
            return None if q is None else list(q)

    def values(self, node: str) -> dict[str, Any]:
        """A copy of the parameter values last seen on ``node``."""
        with self._lock:
            return dict(self._snapshot["boards"].get(node, {}).get("values", {}))

    def subscribe(self, loop: asyncio.AbstractEventLoop) -> asyncio.Queue[Any]:
        """A queue on ``loop`` that receives every event from now on."""
        q: asyncio.Queue[Any] = asyncio.Queue()
        with self._lock:
            self._subscribers.append((loop, q))
        return q

    def unsubscribe(self, q: asyncio.Queue[Any]) -> None:
        """Stop sending events to ``q``."""
        with self._lock:
            self._subscribers = [(lp, s) for lp, s in self._subscribers if s is not q]

    @property
    def subscriber_count(self) -> int:
        """How many pages are connected."""
        with self._lock:
            return len(self._subscribers)
