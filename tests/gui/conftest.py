"""A GUI-serving alignment graph in a subprocess, and a websocket client of its page."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

#: generous: the machines are shared and often busy
START_TIMEOUT = 120.0
URL_LINE = re.compile(r"GUI at (http://\S+)")


class GuiGraph:
    """``fg launch alignment gui:=true gui_port:=0 ...`` in ``cwd``; the page's URL from its log."""

    def __init__(self, cwd: Path, *args: str, processes: bool = False) -> None:
        self.cwd = cwd
        env = dict(os.environ, ROS_DOMAIN_ID=str(1 + (os.getpid() * 17 + len(args)) % 200))
        env.pop("FG_BACKEND", None)
        self.env = env
        cmd = [sys.executable, "-m", "fg_nodes", "launch", "alignment", "gui:=true"]
        cmd += ["gui_port:=0", "bag_path:=bags/run", *args]
        if processes:
            cmd.append("--processes")
        self.proc = subprocess.Popen(
            cmd,
            cwd=cwd,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        self.log: list[str] = []
        self._url = threading.Event()
        self.url = ""
        threading.Thread(target=self._read, daemon=True).start()
        if not self._url.wait(START_TIMEOUT):
            self.stop()
            raise AssertionError("no 'GUI at' line within the timeout:\n" + "".join(self.log[-40:]))

    def _read(self) -> None:
        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            self.log.append(line)
            m = URL_LINE.search(line)
            if m and not self.url:
                self.url = m.group(1)
                self._url.set()

    def get(self, path: str) -> Any:
        with urllib.request.urlopen(self.url.rstrip("/") + path, timeout=30) as r:
            return json.loads(r.read())

    def stop(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(60)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(10)


class Page:
    """A websocket client of the page's ``/ws``: requests and the events that arrive."""

    def __init__(self, url: str, origin: str | None = None) -> None:
        from websockets.sync.client import connect

        ws_url = url.replace("http://", "ws://").rstrip("/") + "/ws"
        headers = {"Origin": origin} if origin else None
        self.ws = connect(ws_url, additional_headers=headers, open_timeout=30).__enter__()
        self.events: list[dict[str, Any]] = []
        self._next = 1
        first = self._recv(30.0)
        assert first is not None and first["type"] == "snapshot"
        self.snapshot = first

    def _recv(self, timeout: float) -> dict[str, Any] | None:
        try:
            ev: dict[str, Any] = json.loads(self.ws.recv(timeout=timeout))
        except TimeoutError:
            return None
        self.events.append(ev)
        return ev

    def wait_for(self, pred: Callable[[dict[str, Any]], bool], timeout: float = 60.0) -> Any:
        """The first event (seen or to come) for which ``pred`` holds; AssertionError at timeout."""
        for ev in self.events:
            if pred(ev):
                return ev
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            ev = self._recv(max(0.01, end - time.monotonic()))
            if ev is not None and pred(ev):
                return ev
        raise AssertionError(f"no such event within {timeout} s; last: {self.events[-5:]}")

    def request(self, op: str, timeout: float = 60.0, **body: Any) -> dict[str, Any]:
        rid = self._next
        self._next += 1
        self.ws.send(json.dumps({"id": rid, "op": op, **body}))
        reply: dict[str, Any] = self.wait_for(
            lambda e: e.get("type") == "reply" and e.get("id") == rid, timeout
        )
        return reply

    def values(self, node: str) -> dict[str, Any]:
        """The node's parameter values: the snapshot's, then every event since."""
        vals = dict(self.snapshot["boards"].get(node, {}).get("values", {}))
        for ev in self.events:
            if ev.get("type") == "board" and ev.get("node") == node and "values" in ev:
                vals.update(ev["values"])
            elif ev.get("type") == "param" and ev.get("node") == node:
                vals[ev["name"]] = ev["value"]
        return vals

    def present(self, node: str) -> bool:
        """Whether the page was last told that ``node`` is in the graph."""
        seen = bool(self.snapshot["boards"].get(node, {}).get("present"))
        for ev in self.events:
            if ev.get("type") == "board" and ev.get("node") == node and "present" in ev:
                seen = bool(ev["present"])
        return seen

    def state(self) -> dict[str, str]:
        """The last sequencer status seen."""
        st = dict(self.snapshot.get("sequencer", {}))
        for ev in self.events:
            if ev.get("type") == "sequencer":
                st = ev["status"]
        return st

    def close(self) -> None:
        self.ws.close()


def sequencer_state(name: str) -> Callable[[dict[str, Any]], bool]:
    """An event predicate: the sequencer's status with ``state`` (or ``outcome``) ``name``."""
    return lambda e: (
        e.get("type") == "sequencer"
        and name
        in (
            e["status"].get("state"),
            e["status"].get("outcome"),
        )
    )


@pytest.fixture(scope="module")
def gui_graph(tmp_path_factory: pytest.TempPathFactory) -> Iterator[GuiGraph]:
    """One in-process alignment graph serving the GUI, for the module."""
    g = GuiGraph(tmp_path_factory.mktemp("gui"))
    try:
        yield g
    finally:
        g.stop()
