"""Serving one run: bind the socket, print the URL, run uvicorn until Ctrl-C or SIGTERM,
then save the program and stop the run.

The runner is given (the command line builds it with its backend) and runs on its own
thread; the server's event loop runs on the calling (main) thread, so signals reach it.
"""

from __future__ import annotations

import asyncio
import contextlib
import signal
import socket
from collections.abc import Callable, Generator
from dataclasses import dataclass
from pathlib import Path

import uvicorn

from ..runtime.runner import Runner
from .app import Pages, make_app
from .document import Document
from .hub import Hub, SimSource
from .security import Access

WS_MAX_BYTES = 16 * 1024 * 1024  # frames above this close the connection; above 1 MiB: error


@dataclass
class Served:
    """How a served run ended: whether FILE holds the final text."""

    saved: bool
    save_error: str | None


class _Server(uvicorn.Server):
    """uvicorn, with our own signal handling: the first Ctrl-C or SIGTERM shuts down
    gracefully (and is not re-raised afterwards), a second one forces it."""

    @contextlib.contextmanager
    def capture_signals(self) -> Generator[None, None, None]:
        yield


def bind(host: str, port: int) -> socket.socket:
    """A listening socket (`port` 0: a free one); OSError if it cannot be had."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    # proto given explicitly: asyncio turns Nagle's algorithm off (TCP_NODELAY) only on
    # sockets whose proto is IPPROTO_TCP, and accepted sockets copy the listener's. With
    # Nagle on, a second small frame (the `program` after a `check`) waits for the page's
    # delayed ACK, about 40 ms.
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    try:
        sock.bind((host, port))
        sock.listen(128)
    except OSError:
        sock.close()
        raise
    sock.set_inheritable(True)
    return sock


def serve(runner: Runner, path: Path, shown_name: str, raw_text: str, *,
          sock: socket.socket, access: Access, sim: SimSource | None = None,
          on_ready: Callable[[], None] | None = None) -> Served:
    """Serve the run until a signal; the runner is started here and stopped at the end."""
    return asyncio.run(_main(runner, path, shown_name, raw_text, sock, access, sim, on_ready))


async def _main(runner: Runner, path: Path, shown_name: str, raw_text: str,
                sock: socket.socket, access: Access, sim: SimSource | None,
                on_ready: Callable[[], None] | None) -> Served:
    hub = Hub(runner, shown_name, sim)
    document = Document(path, shown_name, runner, hub.send, hub.notify, raw_text=raw_text)
    # permessage-deflate on (when the page offers it, as browsers do): moving the bytes is
    # not free even on loopback. Chromium reads a WebSocket that is mostly quiet in
    # 1000-byte pieces, each handed on to the page's renderer on its own, so a 300-state
    # `program` (58 kB, about 6 kB deflated) reached the page's JavaScript 4-8 ms after the
    # small `update` written just before it, and 1-2 ms after it deflated
    # (bench/edit_path_bench.py, load 8-10). Deflating it costs the server about 0.6 ms,
    # a `state` message about 5 us; the browser inflates it off the page's main thread.
    config = uvicorn.Config(make_app(Pages(hub, document), access), log_level="warning",
                            lifespan="off", ws="websockets-sansio", ws_max_size=WS_MAX_BYTES,
                            ws_per_message_deflate=True, access_log=False,
                            timeout_graceful_shutdown=2)
    server = _Server(config)
    loop = asyncio.get_running_loop()

    def on_signal() -> None:
        if server.should_exit:
            server.force_exit = True
        server.should_exit = True

    for number in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(NotImplementedError, RuntimeError, ValueError):
            loop.add_signal_handler(number, on_signal)
    runner.start()
    try:
        await document.start()
        hub.start()
        if on_ready is not None:
            loop.call_soon(on_ready)
        await server.serve(sockets=[sock])
    finally:
        saved = await document.close()
        await hub.stop()
        runner.stop("the server stopped")
        if runner.busy_for_s() is not None:
            runner.interrupt()  # a block that never returns must not hold the exit
        await asyncio.to_thread(runner.join, 5.0)
    error = document.last_save.get("error") if document.last_save and not saved else None
    return Served(saved, error)
