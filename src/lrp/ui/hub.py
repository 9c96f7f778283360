"""The pages of one run: who is connected, what each was last sent, and the 30 Hz frames.

A ticker looks at the run 30 times a second; when something changed it wakes each page's
sender, which sends that page what it has not seen: waiting replies first, then one `state`
(the difference between what this page was last sent and the newest view), a batch of
notifications and a simulator frame. A page that reads slowly gets fewer frames, never
stale ones, and nothing waits for it: the run publishes, the ticker reads.
"""

from __future__ import annotations

import asyncio
import itertools
import json
import math
import secrets
import time
from collections.abc import Awaitable, Callable
from typing import Any, Protocol

from ..runtime.feed import Feed
from ..runtime.records import Notification, Record, UpdateResult
from ..runtime.runner import Runner, RunnerView
from .breakpoints import PageBreakpoints
from .outbox import Outbox
from .program_delta import program_delta
from .protocol import Encoded, Frame, build_frame, notification_json, server_notification
from .protocol import variable_changes as changes_of

FRAME_S = 1 / 30
STUCK_AFTER_S = 0.5
MAX_FIRED = 50
MAX_NOTES_PER_FRAME = 200
HELLO_NOTES = 100
MAX_TRAIL = 5000


class SimSource(Protocol):
    """The simulator as the page sees it (given by the command line: the ui layer never
    imports the simulator): the static world, and one frame of the robot now."""

    def world(self) -> dict[str, Any]: ...

    def frame(self) -> dict[str, Any]: ...


class Client:
    """One connected page."""

    def __init__(self, client_id: str, send: Callable[[str], Awaitable[None]]) -> None:
        self.id = client_id
        self.send = send
        self.outbox = Outbox()
        self.wake = asyncio.Event()
        self.last_seq = 0
        self.sent_keys: tuple[tuple[Any, ...], ...] | None = None
        self.sent_vars: dict[str, dict[str, Any]] | None = None
        self.sent_state: tuple[Any, ...] | None = None
        self.notes_seen = 0
        self.fired_seen = 0
        self.trail_seen = 0
        self.last_frame = 0.0
        #: The page asked for `program_delta` messages (docs/protocol.md).
        self.program_deltas = False
        #: The `program` this page has (with the parts a delta is made from): its hello's,
        #: then each one sent.
        self.program_sent: Encoded | None = None

    def put(self, message: dict[str, Any]) -> None:
        self.outbox.put(message)
        self.wake.set()


class Hub:
    """Every page of a run, and the frames they are sent."""

    def __init__(self, runner: Runner, filename: str, sim: SimSource | None = None) -> None:
        self.runner = runner
        self.filename = filename
        self.sim = sim
        self.clients: dict[str, Client] = {}
        self.notes: Feed[dict[str, Any]] = Feed(2000)
        self.fired: Feed[dict[str, Any]] = Feed(2000)
        self._events_seen = 0
        self._frame: Frame | None = None
        self._frame_of: object = None
        self.trail: list[list[float]] = []
        self.trail_base = 0  # absolute index of trail[0]
        self.sim_frame: dict[str, Any] | None = None
        self._ids = itertools.count(1)
        self._ticker: asyncio.Task[None] | None = None
        self.breakpoints = PageBreakpoints(runner, self.send)

    # -- clients --------------------------------------------------------------------------

    def add(self, send: Callable[[str], Awaitable[None]]) -> Client:
        client = Client(f"p{next(self._ids)}-{secrets.token_hex(3)}", send)
        self.clients[client.id] = client
        return client

    def remove(self, client: Client) -> None:
        self.clients.pop(client.id, None)

    def send(self, message: dict[str, Any], to: str | None = None,
             exclude: str | None = None) -> None:
        """Queue `message` for one page (`to`), or every page but `exclude`."""
        if to is not None:
            client = self.clients.get(to)
            if client is not None:
                client.put(message)
            return
        for client in list(self.clients.values()):
            if client.id != exclude:
                client.put(message)

    def notify(self, kind: str, severity: str, message: str) -> None:
        """The server's own news (saves, conflicts) as a notification to every page."""
        view = self.runner.view().run
        self.notes.append(server_notification(kind, message, self.filename, severity,
                                              view.time_ms if view is not None else None))

    # -- the ticker -----------------------------------------------------------------------

    def start(self) -> None:
        self._ticker = asyncio.ensure_future(self._tick_forever())

    async def stop(self) -> None:
        if self._ticker is not None:
            self._ticker.cancel()

    async def _tick_forever(self) -> None:
        while True:
            try:
                self.tick()
            except Exception:  # a frame must never take the server down
                pass
            await asyncio.sleep(FRAME_S)

    def tick(self) -> None:
        """Collect what the run did since the last tick; wake pages that have news."""
        self._collect_events()
        if self.sim is not None:
            self._sample_sim()
        for client in self.clients.values():
            client.wake.set()

    def _collect_events(self) -> None:
        events, last, _missed = self.runner.feed.since(self._events_seen)
        self._events_seen = last
        updated = False
        for event in events:
            if isinstance(event, Notification):
                self.notes.append(notification_json(event, self.filename))
            elif isinstance(event, Record) and event.kind == "transition":
                self.fired.append({"instance": event.path, "label": event.name,
                                   "from": event.source, "to": event.target,
                                   "time_ms": event.time})
            elif isinstance(event, Record) and event.kind == "breakpoint":
                self.send(self.breakpoints.hit(event))
            elif isinstance(event, UpdateResult):
                updated = True
        if updated and self.breakpoints.listed:  # an update may have moved or dropped some
            self.breakpoints.refresh()

    def _sample_sim(self) -> None:
        assert self.sim is not None
        frame = self.sim.frame()
        pose = frame["pose"]
        point = [round(pose["x"], 1), round(pose["y"], 1)]
        if not self.trail or self.trail[-1] != point:
            self.trail.append(point)
            if len(self.trail) > MAX_TRAIL:
                cut = len(self.trail) - MAX_TRAIL
                del self.trail[:cut]
                self.trail_base += cut
        self.sim_frame = frame

    # -- frames ---------------------------------------------------------------------------

    def frame(self, view: RunnerView) -> Frame | None:
        run = view.run
        if run is None:
            return None
        if self._frame_of is not run:
            self._frame = build_frame(run)
            self._frame_of = run
        return self._frame

    def stuck(self) -> dict[str, Any] | None:
        busy = self.runner.busy_for_s()
        if busy is None or busy < STUCK_AFTER_S:
            return None
        block = self.runner.running_block()
        if block is None:  # between blocks (a subscriber, the robot backend)
            return {"where": "the step (outside any block)", "line": None, "column": None,
                    "for_ms": round(busy * 1000.0)}
        where = f"{block.where} in {block.path}" if block.path else block.where
        return {"where": where, "line": block.line, "column": None,
                "for_ms": round(busy * 1000.0)}

    def state_message(self, client: Client, full: bool) -> dict[str, Any] | None:
        """What `client` has not seen of the run, or None when nothing changed."""
        view = self.runner.view()
        frame = self.frame(view)
        stuck = self.stuck()
        speed: float | str = "max" if math.isinf(view.speed) else view.speed
        paused_at = self.breakpoints.paused_at(view.status, frame.step if frame else 0)
        summary = (view.status, frame.step if frame else 0, view.delay_ms, speed,
                   frame.program_version if frame else 0, stuck is not None,
                   paused_at is not None)
        fired, client.fired_seen, _ = self.fired.since(client.fired_seen, MAX_FIRED)
        keys = frame.instance_keys if frame else ()
        changed_tree = full or keys != client.sent_keys
        variables = changes_of(None if full else client.sent_vars,
                               frame.variables if frame else {})
        if not (full or changed_tree or variables or fired or stuck
                or summary != client.sent_state):
            return None
        client.sent_state = summary
        message: dict[str, Any] = {
            "type": "state", "full": full, "step": frame.step if frame else 0,
            "time_ms": frame.time_ms if frame else 0.0, "status": view.status,
            "steps_per_s": round(view.steps_per_s, 1), "delay_ms": view.delay_ms,
            "speed": speed, "program_version": frame.program_version if frame else 0,
            "variables": variables, "fired": fired if not full else [], "stuck": stuck,
            "paused_at": paused_at,
        }
        if changed_tree:
            message["instances"] = list(frame.instances) if frame else []
            client.sent_keys = keys
        client.sent_vars = frame.variables if frame else {}
        return message

    def notes_message(self, client: Client) -> dict[str, Any] | None:
        items, client.notes_seen, dropped = self.notes.since(client.notes_seen,
                                                             MAX_NOTES_PER_FRAME)
        if not items and not dropped:
            return None
        return {"type": "notifications", "items": items, "dropped": dropped}

    def sim_message(self, client: Client, full: bool = False) -> dict[str, Any] | None:
        if self.sim_frame is None:
            return None
        end = self.trail_base + len(self.trail)
        if not full and client.trail_seen == end:
            return None
        start = max(client.trail_seen - self.trail_base, 0) if not full else 0
        client.trail_seen = end
        speed = self.runner.view().speed
        return {"type": "sim", **self.sim_frame, "trail": self.trail[start:],
                "speed": "max" if math.isinf(speed) else speed}

    def hello(self, client: Client, document: Any) -> dict[str, Any]:
        """The first message: everything a page draws from."""
        from .protocol import hello_message

        state = self.state_message(client, full=True)
        client.notes_seen = self.notes.last
        client.fired_seen = self.fired.last
        recent, _, _ = self.notes.since(max(self.notes.last - HELLO_NOTES, 0))
        sim = None
        if self.sim is not None:
            if self.sim_frame is None:
                self._sample_sim()
            sim = {"world": self.sim.world(), "frame": self.sim_message(client, full=True)}
        program = client.program_sent = document.program()
        return hello_message(
            client_id=client.id, file=self.filename, text=document.text,
            text_version=document.text_version, check=document.check,
            program=None if program is None else json.loads(program.text), state=state,
            sim=sim, notifications=recent, last_update=document.last_update,
            save=document.last_save, breakpoints=self.breakpoints.listed,
            program_deltas=True,
        )

    def program_text(self, client: Client, program: Encoded) -> str:
        """The JSON `client` is sent for `program`: a `program_delta` from the program it
        has when it asked for those and that is shorter, the `program` otherwise."""
        base, client.program_sent = client.program_sent, program
        if client.program_deltas and base is not None:
            delta = program_delta(base, program)
            if delta is not None:
                return delta
        return program.text

    async def serve(self, client: Client) -> None:
        """Send `client` its messages until cancelled (throttled to 30 frames a second)."""
        from .protocol import encode

        while True:
            await client.wake.wait()
            client.wake.clear()
            for message in client.outbox.drain():
                if type(message) is Encoded and message["type"] == "program":
                    await client.send(self.program_text(client, message))
                else:
                    await client.send(encode(message))
            now = time.monotonic()
            if now - client.last_frame < FRAME_S:
                continue
            client.last_frame = now
            for news in (self.state_message(client, False), self.notes_message(client),
                         self.sim_message(client)):
                if news is not None:
                    await client.send(encode(news))
