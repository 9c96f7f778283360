"""Recording and replaying: memory while recording a 10-minute simulated run, the file's
size, what recording costs the run, and how fast `lrp replay` re-runs it.

The wanderer on the `maze` world (it never stops reading its range sensor and bumper) runs
for 10 simulated minutes, 60,000 steps, once without and once with `--record`; the resident
set size is sampled after 1, 2, 5 and 10 simulated minutes (flat means the process does not
grow with the recording; the file does). Then the recording is replayed as fast as possible,
in rounds: its read and its run apart (thread CPU time, the fairer clock on a shared
machine, and wall time; the best round), the same file read by the `mcap` package's own
stream reader (its records only, no JSON: the in-run reference for the read), and the whole
``lrp replay --speed max`` command as a process, start-up included.
Run: ``python bench/record_bench.py [--rounds N]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from lrp.cli.record import RecordedBackend  # noqa: E402
from lrp.cli.simulated import SimBackend  # noqa: E402
from lrp.recording import read_recording, replay  # noqa: E402
from lrp.recording.replay import divergence, record_steps  # noqa: E402
from lrp.runtime import Interpreter  # noqa: E402

PROGRAM = ROOT / "examples" / "wanderer.lrp"
STEP_MS = 10.0
MINUTES = (1, 2, 5, 10)
RECORDED_S = MINUTES[-1] * 60.0


def rss_mb() -> float:
    """The resident set size now (not the peak), MB."""
    with open("/proc/self/statm") as statm:
        pages = int(statm.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def run(record: Path | None) -> tuple[list[float], float, float]:
    """RSS (MB) after each of MINUTES; the wall and thread CPU time of the whole run."""
    inner = SimBackend("maze")
    backend = RecordedBackend(inner, str(record)) if record is not None else inner
    backend.setup()
    interpreter = Interpreter(PROGRAM.read_text(), backend.bindings(), backend.clock,
                              filename=str(PROGRAM), subscribers=[backend.on_record])
    started = getattr(backend, "started", None)
    if started is not None:
        started(interpreter)
    samples = []
    checkpoints = [int(m * 60_000 / STEP_MS) for m in MINUTES]
    begin, cpu = time.perf_counter(), time.thread_time()
    for step in range(1, checkpoints[-1] + 1):
        interpreter.step()
        backend.after_step(STEP_MS)
        if step in checkpoints:
            samples.append(rss_mb())
    backend.close()
    return samples, time.perf_counter() - begin, time.thread_time() - cpu


def timed(action):  # type: ignore[no-untyped-def]
    """(result, thread CPU s, wall s) of `action()`."""
    begin, cpu = time.perf_counter(), time.thread_time()
    result = action()
    return result, time.thread_time() - cpu, time.perf_counter() - begin


def mcap_stream_read(path: Path) -> int:
    """Every record of `path` through the mcap package's StreamReader (no JSON)."""
    from mcap.stream_reader import StreamReader

    with open(path, "rb") as stream:
        return sum(1 for _ in StreamReader(stream).records)


def command(path: Path) -> tuple[float, float, str]:
    """Wall and CPU time (user + system) of ``lrp replay PATH --speed max``; its last line."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    begin = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "lrp", "replay", str(path), "--speed", "max"],
                          capture_output=True, text=True, check=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    wall = time.perf_counter() - begin
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stderr.strip().splitlines()[-1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    rounds = parser.parse_args().rounds
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "run.mcap"
        plain, plain_wall, plain_cpu = run(None)
        recorded, recorded_wall, recorded_cpu = run(path)
        size = path.stat().st_size
        print(f"{'simulated minutes':<28}" + "".join(f"{m:>9}" for m in MINUTES))
        print(f"{'RSS without --record (MB)':<28}" + "".join(f"{v:>9.1f}" for v in plain))
        print(f"{'RSS with --record (MB)':<28}" + "".join(f"{v:>9.1f}" for v in recorded))
        print(f"run of 10 simulated minutes: {plain_cpu:.2f} s CPU ({plain_wall:.2f} s wall) "
              f"without, {recorded_cpu:.2f} s CPU ({recorded_wall:.2f} s wall) with --record: "
              f"{recorded_cpu / plain_cpu:.1f}x, "
              f"{(recorded_cpu - plain_cpu) / 60_000 * 1e6:.0f} us per step for the recording")
        print(f"recording: {size / 1e6:.1f} MB for 60,000 steps ({size / 60_000:.0f} B/step)")
        reads, runs, streams, same = [], [], [], True
        for _ in range(rounds):
            recording, read_cpu, read_wall = timed(lambda: read_recording(path))
            result, run_cpu, run_wall = timed(lambda: replay(recording))  # noqa: B023
            same = same and divergence(recording.records, result.records, record_steps(
                recording.records, recording.steps), result.record_steps) == []
            reads.append((read_cpu, read_wall))
            runs.append((run_cpu, run_wall))
            streams.append(timed(lambda: mcap_stream_read(path))[1:])
        read_cpu, read_wall = min(reads)
        run_cpu, run_wall = min(runs)
        stream_cpu, stream_wall = min(streams)
        total = read_cpu + run_cpu
        print(f"replay --speed max, best of {rounds}: read {read_cpu:.3f} s + run {run_cpu:.3f} s "
              f"= {total:.3f} s CPU for {RECORDED_S:.0f} s recorded "
              f"({RECORDED_S / total:,.0f}x real time; {result.steps / run_cpu:,.0f} steps/s "
              f"run); wall {read_wall:.3f} + {run_wall:.3f} s; same transitions: {same}")
        print(f"the same file through mcap's StreamReader (records only, no JSON): "
              f"{stream_cpu:.3f} s CPU ({stream_wall:.3f} s wall), "
              f"{stream_cpu / read_cpu:.1f}x the replay's whole read")
        wall, cpu, last = min(command(path) for _ in range(rounds))
        print(f"lrp replay --speed max as a process, start-up included, best of {rounds}: "
              f"{wall:.3f} s wall, {cpu:.3f} s CPU ({RECORDED_S / wall:,.0f}x real time)")
        print(f"  it says: {last}")


if __name__ == "__main__":
    main()
