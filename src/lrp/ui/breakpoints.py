"""Breakpoints from the pages (docs/protocol.md, "Breakpoints"): the `add_breakpoint`,
`remove_breakpoint` and `list_breakpoints` messages, the `breakpoints` list every page is
sent, and the `breakpoint_hit` records.

The run's breakpoints (`Interpreter.breakpoints`) are changed and read only on the runner's
thread, through its command queue: this module sends the command and, when it is done,
tells every page the new list, so all pages of a run share one set. A hit arrives as the
interpreter's ``breakpoint`` record; while the run stays paused at it, the `state` message
carries it as `paused_at`.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

from ..runtime.breakpoints import STATE, TRANSITION, Breakpoint
from ..runtime.records import Record
from ..runtime.runner import PAUSED, Runner
from .protocol import ProtocolError, field

MESSAGES = ("add_breakpoint", "remove_breakpoint", "list_breakpoints")
#: (message, to: only this page, exclude: every page but this one); None: every page.
Send = Callable[[dict[str, Any], str | None, str | None], None]
Reply = Callable[[dict[str, Any]], None]


def breakpoint_json(breakpoint: Breakpoint) -> dict[str, str]:
    return {"where": str(breakpoint), "kind": breakpoint.kind, "target": breakpoint.target}


def hit_json(record: Record) -> dict[str, Any]:
    """A ``breakpoint`` record as a page sees it: what was hit and where."""
    name = record.name or ""
    try:
        breakpoint = Breakpoint.parse(name)
    except ValueError:  # never for a record the interpreter made
        breakpoint = Breakpoint(TRANSITION, name)
    state = breakpoint.target.rpartition("/")[2] if breakpoint.kind == STATE else None
    return {"breakpoint": name, "kind": breakpoint.kind, "instance": record.path,
            "state": state,
            "transition": breakpoint.target if breakpoint.kind == TRANSITION else None,
            "message": record.message, "step": record.step, "time_ms": record.time}


class PageBreakpoints:
    """The breakpoints as the pages know them, and the hits of the last pause."""

    def __init__(self, runner: Runner, send: Send) -> None:
        self.runner = runner
        self._send = send
        self.listed: list[dict[str, str]] = []
        self.hits: list[dict[str, Any]] = []  # of the last step that hit (one pause)
        self._tasks: set[asyncio.Task[Any]] = set()

    # -- what pages send (on the server's event loop) ------------------------------------

    def handle(self, client: str, seq: int, kind: str, message: dict[str, Any],
               reply: Reply) -> None:
        """One of `MESSAGES`: queue it for the runner; the answer comes when it is done."""
        where = "" if kind == "list_breakpoints" else field(message, "where", str).strip()
        if kind != "list_breakpoints" and not where:
            raise ProtocolError("bad-message", f"'{kind}' needs 'where', e.g. "
                                "\"follower/looking\" or \"t-bumpturn\"")
        if self.runner.interpreter is None:
            raise ProtocolError("not-running", "nothing runs yet: the text has never parsed")
        future = self.runner.submit(lambda: self._on_run(kind, where))
        self._spawn(self._answer(asyncio.wrap_future(future), client, seq, reply))

    def _on_run(self, kind: str, where: str) -> list[dict[str, str]]:
        """On the runner's thread: change the run's breakpoints, then list them."""
        interpreter = self.runner.interpreter
        if interpreter is None:
            raise RuntimeError("nothing runs yet: the text has never parsed")
        if kind == "add_breakpoint":
            interpreter.breakpoints.add(where)
        elif kind == "remove_breakpoint":
            interpreter.breakpoints.remove(where)
        return [breakpoint_json(b) for b in interpreter.breakpoints]

    async def _answer(self, done: asyncio.Future[list[dict[str, str]]], client: str | None,
                      seq: int | None, reply: Reply | None) -> None:
        try:
            listed = await done
        except (KeyError, ValueError, RuntimeError) as error:
            if reply is not None:
                code = {KeyError: "unknown-breakpoint", ValueError: "bad-breakpoint"}.get(
                    type(error), "not-running")
                text = error.args[0] if isinstance(error, KeyError) and error.args else error
                reply({"type": "error", "code": code, "message": str(text),
                       "in_reply_to": seq})
            return
        news = listed != self.listed
        self.listed = listed
        message = {"type": "breakpoints", "breakpoints": listed, "in_reply_to": None}
        if client is not None:
            self._send(dict(message, in_reply_to=seq), client, None)
        if news:
            self._send(message, None, client)

    # -- what the run did (on the server's event loop, from the hub's ticker) -----------

    def refresh(self) -> None:
        """The run may have changed them itself (a live update moved or dropped some):
        list them again, and tell the pages if they changed."""
        if self.runner.interpreter is None:
            return
        future: Future[list[dict[str, str]]] = self.runner.submit(
            lambda: self._on_run("list_breakpoints", ""))
        self._spawn(self._answer(asyncio.wrap_future(future), None, None, None))

    def hit(self, record: Record) -> dict[str, Any]:
        """A ``breakpoint`` record: the `breakpoint_hit` message to send every page."""
        shown = hit_json(record)
        if not self.hits or self.hits[0]["step"] != shown["step"]:
            self.hits = []
        self.hits.append(shown)
        return {"type": "breakpoint_hit", **shown}

    def paused_at(self, status: str, step: int) -> list[dict[str, Any]] | None:
        """The hits the run is paused at now (None when it is not paused at a hit)."""
        if status == PAUSED and self.hits and self.hits[0]["step"] == step:
            return list(self.hits)
        return None

    def _spawn(self, coroutine: Any) -> None:
        task = asyncio.ensure_future(coroutine)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
