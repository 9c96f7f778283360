"""The ASGI application of `lrp edit`: the page, its static files, and one WebSocket per page
whose messages become runner commands and document edits (docs/protocol.md).

Nothing a page sends can stop the server or the run: every message is validated, every
failure answered with an `error`, and nothing here waits for the run (a runner command's
answer is awaited in a task of its own, so an Interrupt still gets through while a block
never returns).
"""

from __future__ import annotations

import asyncio
import mimetypes
import time
from collections.abc import Awaitable, Callable
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, PlainTextResponse, Response
from starlette.routing import Route, WebSocketRoute
from starlette.websockets import WebSocket, WebSocketDisconnect

from ..runtime.pacing import parse_speed_factor
from ..runtime.snapshot import to_json
from . import static_root
from .breakpoints import MESSAGES as BREAKPOINT_MESSAGES
from .document import Document, Stale
from .hub import Client, Hub
from .protocol import ACTIONS, ProtocolError, decode, delay_ms, encode, field, literal
from .security import Access, Guard

#: What one page may send: a burst of this many messages, then this many a second. Beyond
#: it the server reads that page's socket no faster (TCP pushes back on the sender), so a
#: flood costs the run a bounded share of the CPU; a person typing sends about 10 a second.
BURST, PER_SECOND = 200, 1000.0

mimetypes.add_type("text/javascript", ".js")
mimetypes.add_type("text/javascript", ".mjs")


def static_files(root: Path) -> dict[str, Path]:
    """Every regular file under `root`, by its relative URL path: the only files served."""
    found: dict[str, Path] = {}
    for path in sorted(root.rglob("*")):
        if path.is_file() and not path.is_symlink() and root in path.resolve().parents:
            found[path.relative_to(root).as_posix()] = path
    return found


class Limiter:
    """A token bucket: `wait()` returns at once while the page is within its rate."""

    def __init__(self, burst: int = BURST, rate: float = PER_SECOND) -> None:
        self.burst = burst
        self.rate = rate
        self.tokens = float(burst)
        self.stamp = time.monotonic()

    async def wait(self) -> None:
        now = time.monotonic()
        self.tokens = min(self.burst, self.tokens + (now - self.stamp) * self.rate)
        self.stamp = now
        self.tokens -= 1.0
        if self.tokens < 0:
            await asyncio.sleep(-self.tokens / self.rate)


class Pages:
    """Everything the routes share: the hub of pages, the document, the static files."""

    def __init__(self, hub: Hub, document: Document, root: Path | None = None) -> None:
        self.hub = hub
        self.document = document
        self.files = static_files(root or static_root())
        self._tasks: set[asyncio.Task[Any]] = set()

    # -- HTTP ---------------------------------------------------------------------------

    async def index(self, request: Request) -> Response:
        return self._file("index.html")

    async def favicon(self, request: Request) -> Response:
        if "favicon.ico" in self.files:
            return self._file("favicon.ico")
        return Response(status_code=204)

    async def static(self, request: Request) -> Response:
        return self._file(str(request.path_params["path"]))

    def _file(self, name: str) -> Response:
        path = self.files.get(name)
        if path is None:
            return PlainTextResponse("404 Not Found\n", status_code=404)
        kind = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
        return FileResponse(path, media_type=kind)

    # -- the WebSocket ------------------------------------------------------------------

    async def websocket(self, socket: WebSocket) -> None:
        await socket.accept()
        client = self.hub.add(socket.send_text)
        sender = asyncio.ensure_future(self.hub.serve(client))
        limiter = Limiter()
        try:
            await socket.send_text(encode(self.hub.hello(client, self.document)))
            while True:
                await limiter.wait()
                message = await socket.receive()
                if message["type"] == "websocket.disconnect":
                    return
                raw = message.get("text")
                if raw is None:
                    raw = message.get("bytes")
                self.handle(client, raw)
                if sender.done():  # the page stopped reading: its connection is gone
                    return
        except (WebSocketDisconnect, RuntimeError, ConnectionError):
            return
        finally:
            self.hub.remove(client)
            sender.cancel()

    def handle(self, client: Client, raw: str | bytes | None) -> None:
        """One frame from a page: act on it, or answer with an `error` (never raise)."""
        seq: int | None = None
        try:
            message = decode(raw)
            given = message.get("seq")
            if isinstance(given, bool) or not isinstance(given, int):
                raise ProtocolError("out-of-order", "every message needs 'seq', an integer "
                                    "growing with each message")
            if given <= client.last_seq:
                raise ProtocolError("out-of-order", f"seq {given} after {client.last_seq}: "
                                    "messages must come in order")
            client.last_seq = seq = given
            self.dispatch(client, seq, message)
        except ProtocolError as error:
            client.put({"type": "error", "code": error.code, "message": error.message,
                        "in_reply_to": seq})
        except Exception as error:  # a server bug: say so, keep the connection
            client.put({"type": "error", "code": "internal",
                        "message": f"internal error: {type(error).__name__}: {error}"[:300],
                        "in_reply_to": seq})

    def dispatch(self, client: Client, seq: int, message: dict[str, Any]) -> None:
        kind = message["type"]
        runner = self.hub.runner
        if kind == "edit":
            text = field(message, "text", str)
            base = field(message, "base_version", int)
            try:
                self.document.edit(client.id, seq, text, base)
            except Stale as error:
                raise ProtocolError("stale", str(error)) from None
        elif kind == "command":
            action = message.get("action")
            if action not in ACTIONS:
                raise ProtocolError("bad-message", f"'command' needs 'action', one of "
                                    f"{', '.join(ACTIONS)}")
            if action == "interrupt":
                if runner.interpreter is None:
                    raise ProtocolError("not-running", "nothing runs yet")
                runner.interrupt()
                return
            if runner.interpreter is None:
                raise ProtocolError("not-running", "nothing runs yet: the text has never "
                                    "parsed")
            commands: dict[str, Callable[[], Future[Any]]] = {
                "pause": runner.pause, "resume": runner.resume, "step": runner.step,
                "restart": runner.restart}
            future = commands[str(action)]()
            self._answer(client, seq, asyncio.wrap_future(future), "not-paused")
        elif kind == "set_variable":
            scope = field(message, "scope", str)
            name = field(message, "name", str)
            value = literal(field(message, "literal", str))
            if runner.interpreter is None:
                raise ProtocolError("not-running", "nothing runs yet")
            future = runner.set_variable(name, value, scope or None)
            self._answer(client, seq, asyncio.wrap_future(future), "unknown-variable",
                         {"type": "variable_set", "in_reply_to": seq, "scope": scope,
                          "name": name, "value": to_json(value)})
        elif kind == "delay":
            runner.set_delay(delay_ms(message.get("ms")))
        elif kind == "speed":
            if self.hub.sim is None:
                raise ProtocolError("no-sim", "speed applies to the simulator only "
                                    "(lrp edit --sim WORLD)")
            try:
                factor = parse_speed_factor(message.get("factor"))
            except ValueError as error:
                raise ProtocolError("bad-message", str(error)) from None
            runner.set_speed(factor)
        elif kind in BREAKPOINT_MESSAGES:
            self.hub.breakpoints.handle(client.id, seq, kind, message, client.put)
        elif kind == "ping":
            client.put({"type": "pong", "in_reply_to": seq})
        elif kind == "program_deltas":
            client.program_deltas = True
        else:
            raise ProtocolError("bad-message", f"unknown message type {kind!r}")

    def _answer(self, client: Client, seq: int, done: Awaitable[Any], code: str,
                success: dict[str, Any] | None = None) -> None:
        """Await a runner command in a task; its failure becomes an `error` reply, its
        success the `success` reply (when given)."""
        async def wait() -> None:
            try:
                await done
            except (KeyError, RuntimeError, ValueError) as error:
                text = error.args[0] if isinstance(error, KeyError) and error.args else error
                client.put({"type": "error", "code": code, "message": str(text),
                            "in_reply_to": seq})
            else:
                if success is not None:
                    client.put(success)

        task = asyncio.ensure_future(wait())
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)


def make_app(pages: Pages, access: Access) -> Guard:
    """The application: routes behind the Guard (token, Host, Origin, headers)."""
    app = Starlette(routes=[
        Route("/", pages.index),
        Route("/favicon.ico", pages.favicon),
        Route("/static/{path:path}", pages.static),
        WebSocketRoute("/ws", pages.websocket),
    ])
    return Guard(app, access)
