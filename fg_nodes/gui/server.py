"""The GUI's web server: a Starlette app on uvicorn, in a thread of the host's process.

Routes: ``/`` (the page), ``/static/...`` (its script and style), ``/api/state`` (the
hub's snapshot, JSON), ``/api/bags`` (the recorded bags under the bag directory, newest
first), ``/api/bag?path=...`` (one bag's joint angles, endpoint forces and contact forces,
decimated) and the websocket ``/ws``. On the websocket the server sends the snapshot,
then every event of the hub; the page sends requests ``{"id", "op", ...}``:

* ``{"op": "set", "node", "name", "text"}``: a parameter set through the node's
  parameter services (the text parsed as ``ros2 param set`` parses it);
* ``{"op": "call", "service"}``: a ``std_srvs/Trigger`` call (start, step, pause,
  abort, calibrate, reset_safety);
* ``{"op": "check", "edits"}``: the stability margin of the sequencer's parameters with
  ``edits`` (name → text) applied, computed here and sent nowhere.

Each is answered by ``{"type": "reply", "id", "ok", ...}``. A websocket whose ``Origin``
is not the page's own host is refused (another site open in the same browser cannot
drive the robot).
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import json
import logging
import socket
import threading
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

from fg_nodes.gui.hub import Hub, Request
from fg_nodes.gui.margin import stability_margin

STATIC = Path(__file__).with_name("static")
#: points per series sent for a recorded bag
BAG_POINTS = 4000


class GuiError(ValueError):
    """The GUI cannot serve at ``gui_address``:``gui_port`` (a busy port, an address
    this machine does not have); the node does not start."""


def is_loopback(address: str) -> bool:
    """True for 127.0.0.0/8, ::1 and ``localhost``."""
    if address == "localhost":
        return True
    try:
        return ipaddress.ip_address(address).is_loopback
    except ValueError:
        return False


def list_bags(root: Path) -> list[dict[str, Any]]:
    """The bags under ``root`` (directories holding an ``.mcap`` file), newest first."""
    if not root.is_dir():
        return []
    found = []
    for mcap in root.rglob("*.mcap"):
        st = mcap.stat()
        rel = str(mcap.parent.relative_to(root))
        found.append({"path": rel, "mtime": st.st_mtime, "bytes": st.st_size})
    unique = {b["path"]: b for b in found}
    return sorted(unique.values(), key=lambda b: -float(b["mtime"]))


def _decimate(t: Any, v: Any, points: int) -> dict[str, Any]:
    step = max(1, len(t) // points)
    return {"t": t[::step].tolist(), "v": v[::step].tolist()}


def bag_series(root: Path, rel: str) -> dict[str, Any]:
    """A recorded bag's plots (``rel`` under ``root``); ValueError names a bad path or bag."""
    from fg_nodes.analysis.series import load_run
    from fg_nodes.bag import BagError

    base = root.resolve()
    path = (base / rel).resolve()
    if base not in path.parents and path != base:
        raise ValueError(f"{rel!r} is not under the bag directory")
    if not path.exists():
        raise ValueError(f"no bag {rel!r}")
    try:
        run = load_run(path, recover=True)
    except (BagError, OSError, ValueError) as exc:
        raise ValueError(f"{rel}: {exc}") from exc
    out: dict[str, Any] = {"path": rel, "series": {}, "status": []}
    for key in ("joints", "wrench", "contact"):
        s = getattr(run, key)
        if s is not None and len(s):
            out["series"][key] = {
                "topic": s.topic,
                "labels": list(s.labels),
                **_decimate(s.t, s.values, BAG_POINTS),
            }
    last: dict[str, str] = {}
    for t, kv in run.status:
        now = {k: kv.get(k, "") for k in ("state", "outcome")}
        if now != last:
            out["status"].append({"t": t, **now, "reason": kv.get("reason", "")})
            last = now
    return out


def make_app(hub: Hub, bag_root: Path, sequencer: str = "/sequencer") -> Any:
    """The Starlette app serving ``hub``."""
    from starlette.applications import Starlette
    from starlette.requests import Request as HttpRequest
    from starlette.responses import FileResponse, JSONResponse, Response
    from starlette.routing import Mount, Route, WebSocketRoute
    from starlette.staticfiles import StaticFiles
    from starlette.websockets import WebSocket, WebSocketDisconnect

    async def index(request: HttpRequest) -> Response:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})

    async def state(request: HttpRequest) -> Response:
        return JSONResponse(hub.snapshot())

    async def bags(request: HttpRequest) -> Response:
        return JSONResponse({"root": str(bag_root), "bags": list_bags(bag_root)})

    async def bag(request: HttpRequest) -> Response:
        rel = request.query_params.get("path", "")
        try:
            data = await asyncio.to_thread(bag_series, bag_root, rel)
        except ValueError as exc:
            return JSONResponse({"error": str(exc)}, status_code=404)
        return JSONResponse(data)

    def same_origin(ws: WebSocket) -> bool:
        origin = ws.headers.get("origin")
        if origin is None:
            return True  # not a browser page (a script on this machine)
        return urlparse(origin).netloc == ws.headers.get("host", "")

    async def socket_endpoint(ws: WebSocket) -> None:
        if not same_origin(ws):
            await ws.close(code=1008)
            return
        await ws.accept()
        loop = asyncio.get_running_loop()
        events = hub.subscribe(loop)

        def reply_from(req_id: Any) -> Any:
            def reply(body: dict[str, Any]) -> None:
                msg = {"type": "reply", "id": req_id, **body}
                with contextlib.suppress(RuntimeError):
                    loop.call_soon_threadsafe(events.put_nowait, msg)

            return reply

        async def sender() -> None:
            while True:
                ev = await events.get()
                await ws.send_text(json.dumps(ev, allow_nan=False, default=str))

        task = asyncio.create_task(sender())
        try:
            await ws.send_text(json.dumps({"type": "snapshot", **hub.snapshot()}, default=str))
            while True:
                body = json.loads(await ws.receive_text())
                if not isinstance(body, dict):
                    continue
                reply = reply_from(body.get("id"))
                if body.get("op") == "check":
                    edits = {str(k): str(v) for k, v in dict(body.get("edits", {})).items()}
                    q = hub.snapshot_q()
                    result = await asyncio.to_thread(
                        stability_margin, hub.values(sequencer), edits, q
                    )
                    reply({"ok": True, "margin": result})
                else:
                    hub.requests.put(Request(body, reply))
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            hub.unsubscribe(events)
            task.cancel()

    return Starlette(
        routes=[
            Route("/", index),
            Route("/api/state", state),
            Route("/api/bags", bags),
            Route("/api/bag", bag),
            WebSocketRoute("/ws", socket_endpoint),
            Mount("/static", StaticFiles(directory=STATIC), name="static"),
        ]
    )


class GuiServer:
    """uvicorn serving :func:`make_app` in a daemon thread; the socket is bound at start."""

    def __init__(self, app: Any, address: str, port: int) -> None:
        import uvicorn

        family = socket.AF_INET6 if ":" in address else socket.AF_INET
        self._sock = socket.socket(family, socket.SOCK_STREAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self._sock.bind((address, port))
            self._sock.listen(64)
        except OSError as exc:
            self._sock.close()
            raise GuiError(
                f"gui_address/gui_port: cannot listen on {address}:{port}: {exc.strerror}"
            ) from exc
        self.address, self.port = self._sock.getsockname()[:2]
        # no per-message compression: small messages on loopback, and zlib under a busy
        # node thread (the GIL) made the sender fall behind the events for good
        config = uvicorn.Config(
            app, log_level="warning", lifespan="off", ws="auto", ws_per_message_deflate=False
        )
        self._server = uvicorn.Server(config)
        logging.getLogger("uvicorn.error").propagate = False
        self._thread = threading.Thread(target=self._run, name="fg-gui", daemon=True)

    @property
    def url(self) -> str:
        """The page's address."""
        host = f"[{self.address}]" if ":" in str(self.address) else self.address
        return f"http://{host}:{self.port}/"

    def _run(self) -> None:
        self._server.run(sockets=[self._sock])

    def start(self) -> None:
        """Serve from now on."""
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Stop serving and close the socket."""
        self._server.should_exit = True
        if self._thread.is_alive():
            self._thread.join(timeout)
        with contextlib.suppress(OSError):
            self._sock.close()
