"""Speed of the page of `lrp edit`, measured in a real browser (Debian's Chromium).

(a) keystroke to updated diagram: each keystroke renames a state (so every one changes the
machine's structure); the time runs from the key's `keydown` in the page to the browser
having drawn the frame with the new node (page clock: a task queued from the frame that
rendered the diagram, so style, layout and paint are in), median and p95, for the line
follower and for a 300-state machine (target: median under 50 ms). Keys are typed one at a
time, 150 ms apart: the editor sends a change at once when none went out in the last 40 ms
(its light debounce, which only coalesces faster typing), so no debounce wait is in these
figures; three keystrokes before them warm the page up. The parts (medians): key -> edit
sent (CodeMirror), sent -> `check` back (network, server reads, re-parses and checks),
`check` -> `program` (the runner's queue, the live update, the structure message),
`program` -> diagram drawn (waiting for the next frame, layout, SVG), drawn -> painted (the
browser's style, layout and paint).
With ``--cpu``, also the CPU time the page's main thread spent from each keydown to its
painted frame (Chromium's trace: thread time of its tasks, so a loaded machine inflates it
far less than the wall-clock figures; work the page leaves for after the diagram is not in
it), and the share of the thread's time its background work takes between keystrokes
(state messages, animations, the simulator view), which a longer wait also counts.
(b) frames of a 1,000-state machine whose active state changes 100 times a second: frame
times measured in the page (target 30 fps).
Run: ``python bench/page_bench.py [--keys 40] [--seconds 5] [--cpu]`` (needs `lrp edit`
and /usr/bin/chromium; `make browser` installs it). ``LRP_EDIT_COMMAND`` replaces
``python -m lrp`` (e.g. to measure another checkout side by side).
``--against CMD [--rounds 3]`` measures only (a), side by side in one run and one browser:
rounds alternate between CMD (e.g. ``env PYTHONPATH=/tmp/old/src python -m lrp``, another
checkout) and this one, and each round's figures and the pooled medians of both are printed,
so a loaded machine weighs on both alike.
"""

from __future__ import annotations

import argparse
import os
import queue
import shlex
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM_ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]


def ring(n: int, timeout_ms: int, name: str = "big") -> str:
    """A machine of `n` states in a ring of ontime transitions, and its spawn."""
    states = "\n".join(f"  (state s{i})" for i in range(n))
    moves = "\n".join(f"  (ontime {timeout_ms} s{i} -> s{(i + 1) % n})" for i in range(n))
    return f"(machine {name}\n{states}\n{moves})\n(spawn {name} s0)\n"


def start(file: Path, *extra: str, command: str | None = None,
          ) -> tuple[subprocess.Popen[str], str]:
    base = (shlex.split(command or os.environ.get("LRP_EDIT_COMMAND", ""))
            or [sys.executable, "-m", "lrp"])
    command = [*base, "edit", str(file), "--port", "0", "--no-browser", *extra]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in process.stdout or []],
                     daemon=True).start()
    while True:
        line = lines.get(timeout=60)
        if line.startswith("http"):
            return process, line.strip()


def stop(process: subprocess.Popen[str]) -> None:
    process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        process.kill()


def pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


#: Sets `window.__drawn`, a promise of the keystroke's figures, resolved once the diagram
#: holds the state `name` and the browser has painted that frame.
WAIT_FOR_NODE = """(name) => { window.__drawn = new Promise((resolve) => {
    const host = document.getElementById("lrp-diagram");
    const selector = `[data-lrp-state="${name}"]`;
    const figures = () => { const p = window.lrpPage, l = window.lrpLatency,
        k = window.__keydown;
      return [l.paintedAt - k, p.editSent - k, l.checkAt - p.editSent,
              p.programAt - l.checkAt, p.lastDiagramRender - p.programAt,
              l.paintedAt - p.lastDiagramRender, p.renderMs]; };
    const painted = () => {
      if (window.lrpLatency.paintedAt >= window.lrpPage.lastDiagramRender) {
        performance.mark("lrp-painted");
        resolve(figures());
      } else setTimeout(painted, 1);
    };
    const seen = new MutationObserver(() => {
      if (!host.querySelector(selector)) return;
      seen.disconnect();
      setTimeout(painted, 0);
    });
    seen.observe(host, {subtree: true, childList: true, attributes: true});
    setTimeout(() => resolve(null), 30000);
  }); }"""


#: Trace categories for `--cpu`: every task of every thread, and the page's marks.
CPU_CATEGORIES = "toplevel,blink.user_timing"
#: `--trace FILE`: also what the tasks did (V8 functions sampled, style, layout, paint, GC),
#: for a profile in Chromium's DevTools (its sampling inflates the CPU figures).
TRACE_CATEGORIES = ("toplevel,blink.user_timing,devtools.timeline,v8.execute,"
                    "disabled-by-default-v8.cpu_profiler")
#: The page's background work is measured from this long (ms) after a keystroke's frame.
QUIET_AFTER_MS = 60.0


def main_thread_cpu(events: list[dict[str, Any]]) -> tuple[list[float], float]:
    """Per keystroke, the CPU ms of the page's main thread from its `lrp-keydown` mark to
    its `lrp-painted` mark: the thread time (`tdur`) of the tasks run meanwhile, a task
    that straddles an end counted in proportion to its part inside. Also the thread's CPU
    ms per ms between keystrokes (from QUIET_AFTER_MS after a painted frame, when what the
    page shows after its diagram is done, to the next keydown): the page's background work
    (state messages, animations, the simulator view), which a longer wait for the frame
    also counts."""
    marks = sorted((e for e in events if e.get("name") in ("lrp-keydown", "lrp-painted")),
                   key=lambda e: e["ts"])
    if not marks:
        return [], 0.0
    thread = (marks[0]["pid"], marks[0]["tid"])
    tasks = [e for e in events if e.get("ph") == "X" and "tdur" in e and e.get("dur")
             and e.get("name") == "ThreadControllerImpl::RunTask"
             and (e["pid"], e["tid"]) == thread]

    def cpu(start: float, end: float) -> float:
        total = 0.0
        for task in tasks:
            inside = min(end, task["ts"] + task["dur"]) - max(start, task["ts"])
            if inside > 0:
                total += task["tdur"] * inside / task["dur"]
        return total / 1000.0

    times, quiet_cpu, quiet_ms = [], 0.0, 0.0
    for before, after in zip(marks, marks[1:], strict=False):
        if before["name"] == "lrp-keydown" and after["name"] == "lrp-painted":
            times.append(cpu(before["ts"], after["ts"]))
        elif before["name"] == "lrp-painted" and after["name"] == "lrp-keydown":
            start = before["ts"] + QUIET_AFTER_MS * 1000.0
            if after["ts"] > start:
                quiet_cpu += cpu(start, after["ts"])
                quiet_ms += (after["ts"] - start) / 1000.0
    return times, quiet_cpu / quiet_ms if quiet_ms else 0.0


def ready_to_type(page: Any, text: str) -> None:
    """Stamp every keydown in the page (`window.__keydown`, a `lrp-keydown` mark) and put
    the editor's cursor just after the `k0` of `(state k0)` in `text`: the state whose
    name the keystrokes change."""
    page.evaluate("document.addEventListener('keydown', () => {"
                  " window.__keydown = performance.now();"
                  " performance.mark('lrp-keydown'); }, true)")
    marker = "(state k0)"
    line = next(i for i, x in enumerate(text.splitlines()) if marker in x)
    row = text.splitlines()[line]
    back = len(row) - (row.index(marker) + len(marker) - 1)
    page.locator(".cm-content").click()
    page.keyboard.press("Control+Home")
    for _ in range(line):
        page.keyboard.press("ArrowDown")
    page.keyboard.press("End")
    for _ in range(back):  # to just after "k0"
        page.keyboard.press("ArrowLeft")


def keystrokes(browser: Any, text: str, machine: str, keys: int, *extra: str,
               cpu: bool = False, command: str | None = None, trace: str | None = None,
               ) -> tuple[list[list[float]], tuple[list[float], float]]:
    with tempfile.TemporaryDirectory() as folder:
        file = Path(folder) / "program.lrp"
        # the state whose name the keystrokes change, last in its machine
        file.write_text(text)
        process, url = start(file, *extra, command=command)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(url)
            page.wait_for_selector(f'[data-lrp-state^="{machine}/"]', timeout=120_000)
            ready_to_type(page, text)
            name, times, warm = "k0", [], 3  # the first keystrokes warm the page up
            cdp, events, traced = None, [], []
            if cpu:
                cdp = page.context.new_cdp_session(page)
                cdp.on("Tracing.dataCollected", lambda e: events.extend(e["value"]))
                cdp.on("Tracing.tracingComplete", lambda e: traced.append(True))
            for i in range(keys + warm):
                if cdp is not None and i == warm:
                    cdp.send("Tracing.start", {"categories": TRACE_CATEGORIES if trace
                                               else CPU_CATEGORIES})
                digit = str((i % 9) + 1)
                name += digit
                # Wait in the page without polling it (Playwright's wait_for_selector queries
                # the whole document every frame, which slows the page it measures): the
                # diagram's mutations are observed, then the painted-frame mark awaited.
                page.evaluate(WAIT_FOR_NODE, f"{machine}/{name}")
                page.keyboard.press(digit)
                figures = page.evaluate("window.__drawn")
                if figures is None:
                    raise SystemExit(f"the diagram never showed {machine}/{name} (30 s)")
                if i >= warm:
                    times.append(figures)
                page.wait_for_timeout(150)  # one keystroke at a time: the latency of one
            if cdp is not None:
                cdp.send("Tracing.end")
                while not traced:
                    page.wait_for_timeout(50)  # Playwright hands events over while it waits
            page.close()
            if trace:
                import json
                Path(trace).write_text(json.dumps({"traceEvents": events}))
            return times, main_thread_cpu(events)
        finally:
            stop(process)


def server_round_trips(text: str, keys: int, *extra: str) -> list[float]:
    """Edit -> `program` back over the WebSocket, without a browser (ms): the server's part."""
    import json
    from urllib.parse import urlsplit

    from websockets.sync.client import connect

    with tempfile.TemporaryDirectory() as folder:
        file = Path(folder) / "program.lrp"
        file.write_text(text)
        process, url = start(file, *extra)
        try:
            parts = urlsplit(url)
            origin = f"http://{parts.netloc}"
            with connect(f"ws://{parts.netloc}/ws?{parts.query}", origin=origin,
                         max_size=None) as socket:
                version = json.loads(socket.recv(timeout=60))["text_version"]
                name, times = "k0", []
                for seq in range(1, keys + 1):
                    name += str((seq - 1) % 9 + 1)
                    edit = text.replace("(state k0)", f"(state {name})")
                    started = time.perf_counter()
                    socket.send(json.dumps({"type": "edit", "seq": seq, "text": edit,
                                            "base_version": version}))
                    while True:
                        message = json.loads(socket.recv(timeout=30))
                        if message["type"] == "check":
                            version = message["text_version"]
                        elif message["type"] == "program":
                            break
                    times.append((time.perf_counter() - started) * 1000.0)
                    time.sleep(0.15)
            return times
        finally:
            stop(process)


def frames(browser: Any, seconds: float) -> tuple[list[float], int]:
    with tempfile.TemporaryDirectory() as folder:
        file = Path(folder) / "big.lrp"
        file.write_text(ring(1000, 10))
        process, url = start(file)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(url)
            page.wait_for_selector('[data-lrp-state="big/s999"]', timeout=180_000)
            page.evaluate("""() => {
                window.__changes = 0;
                new MutationObserver((records) => {
                    for (const r of records) if (r.target.getAttribute('data-active') === 'true')
                        window.__changes++;
                }).observe(document.querySelector('.lrp-nodes'),
                           {subtree: true, attributes: true, attributeFilter: ['data-active']});
                // frame times: the page asks for frames only when it has something to show,
                // so the benchmark's own loop asks for every one (and times it)
                window.__frames = [];
                let last = performance.now();
                const loop = (now) => { window.__frames.push(now - last); last = now;
                                        requestAnimationFrame(loop); };
                requestAnimationFrame(loop);
            }""")
            time.sleep(seconds)
            times = page.evaluate("window.__frames.slice(1)")
            changes = page.evaluate("window.__changes")
            page.close()
            return times, changes
        finally:
            stop(process)


def row(label: str, rows: list[list[float]], cpu: list[float], rate: float | None) -> str:
    """One printed row: the keystrokes' median, p95 and max, the medians of their parts,
    and with a trace the CPU figures."""
    t = [r[0] for r in rows]
    parts = [statistics.median(r[i] for r in rows) for i in (1, 2, 3, 4, 6, 5)]
    return (f"{label:<28}{len(t):>6}{statistics.median(t):>9.1f}{pct(t, 0.95):>9.1f}"
            f"{max(t):>9.1f}" + "".join(f"{p:>{8 if i == 2 else 7}.1f}"
                                        for i, p in enumerate(parts))
            + (f"{statistics.median(cpu):>7.1f}{pct(cpu, 0.95):>9.1f}"
               + (f"{rate * 100:>8.1f}%" if rate is not None else "") if cpu else ""))


def side_by_side(browser: Any, programs: list[tuple[str, str, str, tuple[str, ...]]],
                 against: str, rounds: int, keys: int, cpu: bool, trace: str | None = None,
                 ) -> None:
    """(a) for CMD and for this checkout, in alternating rounds; then both pooled."""
    pooled: dict[tuple[str, str], tuple[list[list[float]], list[float]]] = {}
    for number in range(1, rounds + 1):
        for label, text, machine, extra in programs:
            for who, command in (("before", against), ("after", None)):
                rows, (times, rate) = keystrokes(
                    browser, text, machine, keys, *extra, cpu=cpu, command=command,
                    trace=f"{trace}.{machine}.{who}{number}.json" if trace else None)
                kept = pooled.setdefault((label, who), ([], []))
                kept[0].extend(rows)
                kept[1].extend(times)
                print(row(f"{who} {number} {label[:18]}", rows, times, rate)
                      + f"  (load {os.getloadavg()[0]:.1f})", flush=True)
    print()
    for (label, who), (rows, times) in pooled.items():
        print(row(f"{who} all {label[:18]}", rows, times, None))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keys", type=int, default=40)
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--cpu", action="store_true",
                        help="also the page's main-thread CPU time per keystroke (a trace)")
    parser.add_argument("--trace", metavar="FILE",
                        help="with --cpu: save the keystrokes' Chromium trace in FILE (with"
                             " --against: FILE.MACHINE.WHOROUND.json per round, e.g."
                             " FILE.big.after1.json), for DevTools' Performance panel")
    parser.add_argument("--against", metavar="CMD",
                        help="measure (a) side by side: alternate with `CMD edit ...`")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of --against")
    parser.add_argument("--only", choices=("follower", "big"),
                        help="(a) for one of the two programs only")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    follower = (ROOT / "examples" / "line_follower.lrp").read_text().replace(
        "  (state end))", "  (state end)\n  (state k0))")
    big = ring(300, 50).replace("  (state s0)", "  (state s0)\n  (state k0)", 1)
    programs = [(label, text, machine, extra) for label, text, machine, extra in (
        ("line follower (--sim line)", follower, "follower", ("--sim", "line")),
        ("300-state machine", big, "big", ()),
    ) if args.only in (None, machine)]
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path="/usr/bin/chromium",
                                             args=CHROMIUM_ARGS)
        print(f"keystroke -> updated diagram, ms in the page (load {os.getloadavg()[0]:.1f});"
              " medians of its parts: key -> edit sent, sent -> check back, check -> program,"
              " program -> drawn (of which drawing the SVG), drawn -> painted"
              + ("; cpu: the page's main-thread CPU ms, keydown -> painted (median, p95), and"
                 " the thread's busy share between keystrokes (its background work)"
                 if args.cpu else ""))
        print(f"{'program':<28}{'keys':>6}{'median':>9}{'p95':>9}{'max':>9}"
              f"{'send':>7}{'check':>7}{'update':>8}{'page':>7}{'draw':>7}{'paint':>7}"
              + (f"{'cpu':>7}{'cpu p95':>9}{'quiet':>9}" if args.cpu else ""))
        if args.against:
            side_by_side(browser, programs, args.against, args.rounds, args.keys, args.cpu,
                         args.trace)
            browser.close()
            return
        for label, text, machine, extra in programs:
            rows, (cpu, rate) = keystrokes(browser, text, machine, args.keys, *extra,
                                           cpu=args.cpu, trace=args.trace)
            print(row(label, rows, cpu, rate))
        if args.trace:
            browser.close()
            return
        print()
        print("the server alone: edit -> program message back over the WebSocket (ms, no browser)")
        print(f"{'program':<28}{'edits':>6}{'median':>9}{'p95':>9}")
        for label, text, extra in (("line follower (--sim line)", follower, ("--sim", "line")),
                                   ("300-state machine", big, ())):
            t = server_round_trips(text, args.keys, *extra)
            print(f"{label:<28}{len(t):>6}{statistics.median(t):>9.1f}{pct(t, 0.95):>9.1f}")
        times, changes = frames(browser, args.seconds)
        fps = len(times) / (sum(times) / 1000.0)
        print()
        print("1,000-state machine, active state changing every 10 ms")
        print(f"{'frames':>8}{'fps':>8}{'median ms':>11}{'p95 ms':>9}{'max ms':>9}"
              f"{'changes/s seen':>16}")
        print(f"{len(times):>8}{fps:>8.1f}{statistics.median(times):>11.1f}"
              f"{pct(times, 0.95):>9.1f}{max(times):>9.1f}{changes / args.seconds:>16.1f}")
        browser.close()


if __name__ == "__main__":
    main()
