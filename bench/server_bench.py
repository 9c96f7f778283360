"""Benchmarks of `lrp edit`'s server, on a real server subprocess and real WebSocket pages.

1. Garbage: the step rate of an idle run next to the step rate while one page sends 10,000
   malformed, oversized-field and out-of-order messages (each answered with an error).
2. CPU per page: the server process's CPU use (user + system, from /proc) while the line
   follower runs at 1 kHz (the simulator at x10: 10 ms of simulated time per step), with
   0, 1, 2 and 4 pages connected and reading everything they are sent.

Prints figures side by side; asserts nothing. Run: .venv/bin/python bench/server_bench.py
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.server.helpers import Page, Server, start_server  # noqa: E402

COUNTER = """\
(var count := [0])
(machine counter
  (var n := [0])
  (state counting (running [n = n + 1; count = count + 1]))
  (state other)
  (on never counting -> other)
  (event never [False]))
(spawn counter counting)
"""
TICK = os.sysconf("SC_CLK_TCK")


def cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def step_rate(page: Page, seconds: float) -> float:
    """Steps per second of the run, from the state messages over `seconds`."""
    first = page.of("state")
    start, begun = first["step"], time.monotonic()
    last = first
    while time.monotonic() - begun < seconds:
        last = page.of("state")
    return (last["step"] - start) / (time.monotonic() - begun)


def garbage(count: int) -> list[str]:
    kinds = ["not json", "[1, 2]", '{"type": 5}', '{"type": "ping"}',
             json.dumps({"type": "nonsense", "seq": 1}),
             json.dumps({"type": "set_variable", "seq": 1, "scope": "", "name": "count",
                         "literal": "__import__('os')"}), "{" * 2000]
    return [kinds[i % len(kinds)] for i in range(count)]


def bench_garbage(folder: Path, delay: str) -> tuple[float, float, float, int]:
    path = folder / f"garbage-{delay}.lrp"
    path.write_text(COUNTER)
    server = start_server(path, "--delay", delay)
    try:
        watcher, flooder = server.page(), server.page()
        step_rate(watcher, 1.0)  # warm up
        idle = step_rate(watcher, 3.0)
        frames = garbage(10_000)
        answered = threading.Event()
        errors = [0]

        def drain() -> None:  # until the pong that follows the flood
            while True:
                message = flooder.until(lambda m: m["type"] in ("error", "pong"), "replies")
                if message["type"] == "pong":
                    break
                errors[0] += 1
            answered.set()

        reader = threading.Thread(target=drain, daemon=True)
        reader.start()
        begun = time.monotonic()
        rates: list[float] = []
        def flood() -> None:
            for frame in frames:
                flooder.raw(frame)
            flooder.seq = 10**9
            flooder.send("ping")

        sender = threading.Thread(target=flood, daemon=True)
        sender.start()
        while not answered.is_set():
            rates.append(step_rate(watcher, 0.5))
        flood_s = time.monotonic() - begun
        during = sum(rates) / len(rates)
        return idle, during, flood_s, errors[0]
    finally:
        server.stop()


def bench_cpu(folder: Path, pages: int, seconds: float = 5.0) -> tuple[float, float]:
    path = folder / f"cpu-{pages}.lrp"
    path.write_text((ROOT / "examples" / "line_follower.lrp").read_text())
    server: Server = start_server(path, "--sim", "line")
    readers: list[threading.Thread] = []
    stop = threading.Event()
    try:
        control = server.page()
        control.send("speed", factor=10)
        step_rate(control, 1.0)

        def read(page: Page) -> None:
            try:
                while not stop.is_set():
                    page.socket.recv(timeout=5)
            except Exception:  # the server stopping at the end
                pass

        opened = [server.page() for _ in range(pages)]
        for page in opened:
            thread = threading.Thread(target=read, args=(page,), daemon=True)
            thread.start()
            readers.append(thread)
        control.close()
        time.sleep(1.0)
        before, begun = cpu_s(server.process.pid), time.monotonic()
        watcher = server.page()
        rate = step_rate(watcher, seconds)
        watcher.close()
        used = (cpu_s(server.process.pid) - before) / (time.monotonic() - begun)
        return used, rate
    finally:
        stop.set()
        server.stop()


def main() -> None:
    folder = Path(tempfile.mkdtemp(prefix="lrp-server-bench-"))
    print("1. 10,000 garbage messages vs an idle run (steps/s, headless counter)")
    print(f"   {'delay':>8} {'idle':>10} {'flooded':>10} {'change':>8} {'flood took':>11} "
          f"{'errors read':>12}")
    for delay in ("1", "0"):
        idle, during, took, errors = bench_garbage(folder, delay)
        print(f"   {delay + ' ms':>8} {idle:10.0f} {during:10.0f} "
              f"{(during - idle) / idle * 100:+7.1f}% {took:10.2f}s {errors:12d}")
    print("   (error replies a page has not read yet are kept up to 32; older ones dropped)")
    print("2. server CPU while the line follower runs at 1 kHz (--sim line, speed x10)")
    print("   (one extra page measures the step rate, so 'pages' + 1 are connected)")
    print(f"   {'pages':>6} {'CPU (cores)':>12} {'per page':>10} {'steps/s':>9}")
    base = None
    for pages in (0, 1, 2, 4):
        used, rate = bench_cpu(folder, pages)
        base = used if base is None else base
        per = "" if pages == 0 else f"{(used - base) / pages * 100:9.1f}%"
        print(f"   {pages:>6} {used * 100:11.1f}% {per:>10} {rate:9.0f}")


if __name__ == "__main__":
    main()
