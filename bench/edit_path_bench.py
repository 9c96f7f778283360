"""Where a keystroke's time goes between the page and `lrp edit`'s server, leg by leg.

page_bench.py (a) times a keystroke in the page; this one also timestamps the server, so the
legs in between are seen apart: the page sending the edit, the server reading it, the run
taking the live update, the `update` and `program` written to the socket, the page's
JavaScript getting them, and the diagram painted. The server is this checkout's `lrp edit`
run with a probe (this file, re-run with ``--serve``: it wraps a few of the server's
methods with timestamps and writes them out at exit; nothing in `lrp` is changed). The page
wraps its WebSocket (an init script) to stamp every message it gets. Both sides read the
same wall clock (the page: `performance.timeOrigin + performance.now()`, the server:
`time.time()`), so legs across the two processes are differences of one clock; the smallest
`state` latency printed says how far off that can be.

Each keystroke renames a state, as in page_bench (a): the 300-state ring by default
(``--program follower`` for the line follower on the simulator). ``--no-browser`` times the
server alone with a WebSocket client (edit -> `program`), leg by leg.
Run: ``python bench/edit_path_bench.py [--keys 30] [--program ring|follower] [--no-browser]``.
Prints medians and 90th percentiles (ms); asserts nothing. Say the load when quoting it.
To compare another checkout, copy this file into its bench/ and run it there (the server is
always the checkout the file is in); alternate the runs, as the legs move with the load.
"""

from __future__ import annotations

import argparse
import atexit
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


# -- the server's side: `lrp edit` with timestamps -------------------------------------------

def serve(out: str, argv: list[str]) -> None:
    """Run ``lrp edit ARGV`` with the probe; its events go to `out` (JSON lines) at exit."""
    from lrp.runtime import runner as runner_module
    from lrp.ui import app, document, hub

    log: list[list[Any]] = []

    def now() -> float:
        return time.time() * 1000.0

    handle = app.Pages.handle

    def timed_handle(self: Any, client: Any, raw: Any) -> None:
        head = raw[:40] if isinstance(raw, str | bytes) else ""
        edit = ('"edit"' in head) if isinstance(head, str) else (b'"edit"' in head)
        if edit:
            log.append(["read", now()])
        handle(self, client, raw)
        if edit:
            log.append(["submitted", now()])

    update = runner_module.Runner._update

    def timed_update(self: Any, *args: Any, **kwargs: Any) -> Any:
        started = now()
        try:
            return update(self, *args, **kwargs)
        finally:
            log.append(["applied", started, now()])

    updated = document.Document._updated

    def timed_updated(self: Any, *args: Any, **kwargs: Any) -> None:
        started = now()
        try:
            updated(self, *args, **kwargs)
        finally:
            log.append(["answered", started, now()])

    add = hub.Hub.add

    def timed_add(self: Any, send: Any) -> Any:
        async def timed_send(text: str) -> None:
            # stamped before: the write happens inside the call, and the call may return
            # many ms after it (the event loop's thread losing the CPU or the GIL)
            started = now()
            await send(text)
            log.append(["written", message_type(text), started, len(text), now()])
        return add(self, timed_send)

    app.Pages.handle = timed_handle
    runner_module.Runner._update = timed_update
    document.Document._updated = timed_updated
    hub.Hub.add = timed_add

    @atexit.register
    def dump() -> None:
        with open(out, "w") as file:
            for event in log:
                file.write(json.dumps(event) + "\n")

    from lrp.cli import entry
    sys.argv = ["lrp", *argv]
    entry()


#: The messages that carry a new program: the page asks for deltas (docs/protocol.md), the
#: WebSocket client of --no-browser gets the `program` whole.
PROGRAM = ("program", "program_delta")


def message_type(text: str) -> str:
    """The `type` of a message's JSON text (the first key, as the server writes it)."""
    if text.startswith('{"type":"'):
        return text[9:text.index('"', 9)]
    return "?"


def edits_of(events: list[list[Any]]) -> list[dict[str, float]]:
    """The server's events grouped per edit: read, submitted, applied, answered, and when
    its `update` and `program` were written."""
    edits: list[dict[str, float]] = []
    for event in events:
        kind = event[0]
        if kind == "read":
            edits.append({"read": event[1]})
        elif not edits:
            continue
        elif kind == "submitted":
            edits[-1]["submitted"] = event[1]
        elif kind == "applied":
            edits[-1]["applied0"], edits[-1]["applied1"] = event[1], event[2]
        elif kind == "answered":
            edits[-1]["answered0"], edits[-1]["answered1"] = event[1], event[2]
        elif kind == "written" and event[1] in ("update", *PROGRAM):
            edits[-1].setdefault("update" if event[1] == "update" else "program", event[2])
    return [e for e in edits if "program" in e and "applied0" in e and "answered0" in e]


def show(title: str, legs: list[tuple[str, list[float]]]) -> None:
    from page_bench import pct  # (on the path: `main` put this folder there)

    print(title)
    for label, values in legs:
        if values:
            print(f"  {label:<46}{statistics.median(values):>8.1f}"
                  f"{pct(values, 0.9):>8.1f}")


SERVER_LEGS = (
    ("server reads -> edit parsed, queued for the run", "read", "submitted"),
    ("queued -> the run takes the update", "submitted", "applied0"),
    ("the run's live update", "applied0", "applied1"),
    ("taken -> the event loop hears of it", "applied1", "answered0"),
    ("`update` and `program` made", "answered0", "answered1"),
    ("made -> `program` written to the socket", "answered1", "program"),
    ("server reads -> `program` written", "read", "program"),
)


def server_legs(edits: list[dict[str, float]]) -> list[tuple[str, list[float]]]:
    return [(label, [e[b] - e[a] for e in edits]) for label, a, b in SERVER_LEGS]


# -- the programs ---------------------------------------------------------------------------

def program(name: str) -> tuple[str, str, tuple[str, ...]]:
    """(text, machine whose state `k0` the keys rename, extra `lrp edit` options)."""
    sys.path.insert(0, str(HERE))
    from page_bench import ring

    if name == "follower":
        text = (ROOT / "examples" / "line_follower.lrp").read_text().replace(
            "  (state end))", "  (state end)\n  (state k0))")
        return text, "follower", ("--sim", "line")
    return ring(300, 50).replace("  (state s0)", "  (state s0)\n  (state k0)", 1), "big", ()


def start_probed(file: Path, out: Path, extra: tuple[str, ...]) -> Any:
    sys.path.insert(0, str(HERE))
    from page_bench import start

    command = f"{sys.executable} {Path(__file__).resolve()} --serve {out} --"
    return start(file, *extra, command=command)


# -- without a browser ----------------------------------------------------------------------

def no_browser(text: str, keys: int, extra: tuple[str, ...]) -> None:
    from urllib.parse import urlsplit

    from websockets.sync.client import connect

    from page_bench import stop

    with tempfile.TemporaryDirectory() as folder:
        file, out = Path(folder) / "program.lrp", Path(folder) / "probe.jsonl"
        file.write_text(text)
        process, url = start_probed(file, out, extra)
        trips = []
        try:
            parts = urlsplit(url)
            with connect(f"ws://{parts.netloc}/ws?{parts.query}",
                         origin=f"http://{parts.netloc}", max_size=None) as socket:
                version = json.loads(socket.recv(timeout=60))["text_version"]
                name = "k0"
                for seq in range(1, keys + 1):
                    name += str((seq - 1) % 9 + 1)
                    started = time.perf_counter()
                    socket.send(json.dumps({
                        "type": "edit", "seq": seq, "base_version": version,
                        "text": text.replace("(state k0)", f"(state {name})")}))
                    while True:
                        raw = socket.recv(timeout=30)
                        kind = message_type(str(raw))
                        if kind == "check":
                            version = json.loads(raw)["text_version"]
                        elif kind == "program":
                            break
                    trips.append((time.perf_counter() - started) * 1000.0)
                    time.sleep(0.15)
        finally:
            stop(process)
        edits = edits_of([json.loads(line) for line in out.read_text().splitlines()])
    show(f"the server alone, {len(edits)} edits (load {os.getloadavg()[0]:.1f}), ms: median, p90",
         [("client sends edit -> client has `program`", trips), *server_legs(edits)])


# -- with the page in Chromium --------------------------------------------------------------

#: Stamps every message the page's WebSocket gets: [wall ms, type, length].
STAMP_MESSAGES = """(() => {
  const Native = window.WebSocket; window.__lrpMessages = [];
  const Stamped = function (...args) {
    const socket = new Native(...args);
    socket.addEventListener("message", (event) => {
      const text = String(event.data), at = text.indexOf('"', 9);
      window.__lrpMessages.push([performance.timeOrigin + performance.now(),
                                 text.startsWith('{"type":"') ? text.slice(9, at) : "?",
                                 text.length, Date.now()]);
    });
    return socket;
  };
  Stamped.prototype = Native.prototype;
  for (const k of ["CONNECTING", "OPEN", "CLOSING", "CLOSED"]) Stamped[k] = Native[k];
  window.WebSocket = Stamped;
})();"""

def stamps_of(figures: list[float], keydown: float) -> list[float]:
    """A keystroke's page_bench figures (ms after its keydown, or between its stages: see
    page_bench.WAIT_FOR_NODE) as stamps on the page's clock: [keydown, edit sent, `program`
    handled, painted]."""
    painted, sent, checked, program = figures[:4]
    return [keydown, keydown + sent, keydown + sent + checked + program, keydown + painted]


def page_clock(received: list[list[Any]]) -> Any:
    """The page's `performance` clock (ms since the epoch: `timeOrigin + now()`) onto the
    server's `time.time()`: the two drift apart (performance.now() follows the monotonic
    clock, the wall clock is slewed; over half a minute they drifted >10 ms apart here), so
    the page's `Date.now()` (whole ms of the wall clock) stamped beside each message gives a
    least-squares line from one to the other."""
    if len(received) < 2:
        return lambda t: t
    t0 = received[0][0]
    xs = [m[0] - t0 for m in received]
    ys = [m[3] + 0.5 - m[0] for m in received]  # Date.now() truncates: +0.5 ms on average
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    var = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / var if var else 0.0
    base = my - slope * mx
    print(f"(the page's clock drifted {slope * 1000:+.2f} ms/s from the wall clock; corrected)")
    return lambda t: t + base + slope * (t - t0)


def browser(text: str, machine: str, keys: int, extra: tuple[str, ...]) -> None:
    from playwright.sync_api import sync_playwright

    from page_bench import CHROMIUM_ARGS, WAIT_FOR_NODE, ready_to_type, stop

    with tempfile.TemporaryDirectory() as folder, sync_playwright() as playwright:
        file, out = Path(folder) / "program.lrp", Path(folder) / "probe.jsonl"
        file.write_text(text)
        chromium = playwright.chromium.launch(executable_path="/usr/bin/chromium",
                                              args=CHROMIUM_ARGS)
        process, url = start_probed(file, out, extra)
        try:
            page = chromium.new_page(viewport={"width": 1280, "height": 800})
            page.add_init_script(STAMP_MESSAGES)
            page.goto(url)
            page.wait_for_selector(f'[data-lrp-state^="{machine}/"]', timeout=120_000)
            ready_to_type(page, text)
            name, stamps, warm = "k0", [], 3
            for i in range(keys + warm):
                digit = str(i % 9 + 1)
                name += digit
                page.evaluate(WAIT_FOR_NODE, f"{machine}/{name}")
                page.keyboard.press(digit)
                figures = page.evaluate("window.__drawn")
                if figures is None:
                    raise SystemExit(f"the diagram never showed {machine}/{name} (30 s)")
                if i >= warm:
                    keydown = page.evaluate("performance.timeOrigin + window.__keydown")
                    stamps.append(stamps_of(figures, keydown))
                page.wait_for_timeout(150)
            received = page.evaluate("window.__lrpMessages")
            page.close()
        finally:
            stop(process)
            chromium.close()
        events = [json.loads(line) for line in out.read_text().splitlines()]
    wall = page_clock(received)
    received = [[wall(m[0]), *m[1:]] for m in received]
    stamps = [[wall(t) for t in figures] for figures in stamps]
    written = [e for e in events if e[0] == "written"]
    got = [m for m in received if m[1] != "hello"]  # the hello is written before the probe
    count = min(len(written), len(got))
    for i in range(count):
        if (written[i][1], written[i][3]) != (got[i][1], got[i][2]):
            raise SystemExit(f"the page's messages do not line up with the server's at {i}: "
                             f"{written[i]} {got[i]}")
    if os.environ.get("EDIT_PATH_DUMP"):
        Path(os.environ["EDIT_PATH_DUMP"]).write_text(json.dumps(
            {"events": events, "received": received, "stamps": stamps}))
    edits = edits_of(events)
    legs: dict[str, list[float]] = {k: [] for k in (
        "key", "up", "server", "update", "program", "handled", "painted", "total")}
    for keydown, sent, handled, painted in stamps:
        edit = next((e for e in edits if e["read"] >= sent - 1.0), None)
        if edit is None:
            continue
        at = next(i for i in range(count) if written[i][1] in PROGRAM
                  and written[i][2] >= edit["program"])
        update_at = at - 1 if at and written[at - 1][1] == "update" else at
        legs["key"].append(sent - keydown)
        legs["up"].append(edit["read"] - sent)
        legs["server"].append(edit["program"] - edit["read"])
        legs["update"].append(got[update_at][0] - written[update_at][2])
        legs["program"].append(got[at][0] - got[update_at][0])
        legs["handled"].append(handled - got[at][0])
        legs["painted"].append(painted - handled)
        legs["total"].append(painted - keydown)
    idle = [got[i][0] - written[i][2] for i in range(count) if written[i][1] == "state"]
    show(f"keystroke -> painted diagram, {len(legs['total'])} keys (load "
         f"{os.getloadavg()[0]:.1f}), ms: median, p90", [
             ("keydown -> edit sent (the page)", legs["key"]),
             ("edit sent -> server reads it", legs["up"]),
             ("server reads -> `program` written", legs["server"]),
             ("`update` written -> the page's JS gets it", legs["update"]),
             ("`update` -> `program` in the page's JS", legs["program"]),
             ("`program` got -> handled (JSON.parse)", legs["handled"]),
             ("`program` handled -> diagram painted", legs["painted"]),
             ("keydown -> diagram painted", legs["total"]),
             ("every `state` written -> the page's JS gets it", idle),
         ])
    print(f"  (smallest `state` latency {min(idle):.2f} ms: the two clocks agree at least to"
          " that)" if idle else "")
    show("  the server's part, per edit", server_legs(edits))


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--serve":
        sys.path.insert(0, str(ROOT / "src"))  # this checkout's server
        rest = sys.argv[3:]
        serve(sys.argv[2], rest[1:] if rest[:1] == ["--"] else rest)
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keys", type=int, default=30)
    parser.add_argument("--program", choices=("ring", "follower"), default="ring",
                        help="the 300-state ring (default) or the line follower on the sim")
    parser.add_argument("--no-browser", action="store_true",
                        help="the server alone, with a WebSocket client")
    args = parser.parse_args()
    sys.path.insert(0, str(HERE))
    text, machine, extra = program(args.program)
    if args.no_browser:
        no_browser(text, args.keys, extra)
    else:
        browser(text, machine, args.keys, extra)


if __name__ == "__main__":
    main()
