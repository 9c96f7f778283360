"""A real `lrp edit` server in a subprocess (port 0), and WebSocket clients for it."""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from websockets.sync.client import ClientConnection, connect

WAIT_S = 20.0  # the most a test waits for the server; it normally takes well under a second
#: The most a test waits for a server to start and print its URL, only so a broken build
#: fails instead of hanging: the start (a fresh interpreter importing the server, building
#: the simulator's world maps) is seconds of CPU, which on a loaded machine (load 35 on
#: two cores) was once more than `WAIT_S` of wall time before the URL came.
START_S = 300.0
ROOT = Path(__file__).resolve().parents[2]


@dataclass
class Server:
    process: subprocess.Popen[str]
    url: str
    file: Path
    stderr: list[str] = field(default_factory=list)

    @property
    def port(self) -> int:
        return int(self.url.split(":")[2].split("/")[0])

    @property
    def token(self) -> str:
        return self.url.split("token=")[1]

    @property
    def origin(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def http(self, path: str) -> str:
        return f"{self.origin}{path}"

    def page(self, **options: Any) -> Page:
        options.setdefault("origin", self.origin)
        socket = connect(f"ws://127.0.0.1:{self.port}/ws?token={self.token}",
                         open_timeout=WAIT_S, max_size=None, **options).__enter__()
        return Page(socket)

    def stop(self, sig: int = signal.SIGTERM) -> int:
        if self.process.poll() is None:
            self.process.send_signal(sig)
        try:
            return self.process.wait(WAIT_S)
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait(WAIT_S)
            assert self.process.stdout is not None
            self.process.stdout.close()

    def errors(self) -> str:
        return (self.file.parent / "server.err").read_text()


def start_server(file: Path, *args: str) -> Server:
    env = {**os.environ, "CI": "true", "PYTHONUNBUFFERED": "1"}
    with open(file.parent / "server.err", "w") as errors:
        process = subprocess.Popen(
            [sys.executable, "-m", "lrp", "edit", str(file), "--port", "0", "--no-browser",
             *args], stdout=subprocess.PIPE, stderr=errors, text=True, env=env,
            cwd=file.parent)
    assert process.stdout is not None
    selector = selectors.DefaultSelector()
    selector.register(process.stdout, selectors.EVENT_READ)
    deadline = time.monotonic() + START_S
    while time.monotonic() < deadline:
        if not selector.select(timeout=deadline - time.monotonic()):
            break
        line = process.stdout.readline()
        if not line:
            break
        if line.startswith("http"):
            return Server(process, line.strip(), file)
    process.kill()
    out, _ = process.communicate()
    raise AssertionError(f"no URL from lrp edit: {out} {(file.parent / 'server.err').read_text()}")


class Page:
    """A WebSocket client speaking the protocol: numbered messages, typed reads."""

    def __init__(self, socket: ClientConnection) -> None:
        self.socket = socket
        self.seq = 0
        self.seen: list[dict[str, Any]] = []  # every message read after hello
        self.hello = json.loads(socket.recv(timeout=WAIT_S))
        assert self.hello["type"] == "hello"

    def send(self, kind: str, **fields: Any) -> int:
        self.seq += 1
        self.socket.send(json.dumps({"type": kind, "seq": self.seq, **fields}))
        return self.seq

    def raw(self, data: str | bytes) -> None:
        self.socket.send(data)

    def until(self, predicate: Any, what: str) -> dict[str, Any]:
        """Read messages until one satisfies `predicate`."""
        deadline = time.monotonic() + WAIT_S
        while True:
            left = deadline - time.monotonic()
            assert left > 0, f"timed out waiting for {what}"
            message = json.loads(self.socket.recv(timeout=left))
            self.seen.append(message)
            if predicate(message):
                return message

    def seen_or_until(self, predicate: Any, what: str) -> dict[str, Any]:
        """A message already read that satisfies `predicate`, or the next one that does."""
        for message in self.seen:
            if predicate(message):
                return message
        return self.until(predicate, what)

    def of(self, kind: str, **match: Any) -> dict[str, Any]:
        return self.until(lambda m: m["type"] == kind and all(m.get(k) == v for k, v in
                                                               match.items()),
                          f"{kind} {match}")

    def step_now(self) -> int:
        """The step count of the next state message."""
        return self.of("state")["step"]

    def close(self) -> None:
        self.socket.close()
