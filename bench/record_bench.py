"""Recording and replaying: memory while recording a 10-minute simulated run, the file's
size, and how fast `lrp replay` re-runs it.

The wanderer on the `maze` world (it never stops reading its range sensor and bumper) runs
for 10 simulated minutes, 60,000 steps, once without and once with `--record`; the resident
set size is sampled after 1, 2, 5 and 10 simulated minutes (flat means the process does not
grow with the recording; the file does). Then the recording is replayed as fast as possible.
Run: ``python bench/record_bench.py``.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from lrp.cli.record import RecordedBackend  # noqa: E402
from lrp.cli.simulated import SimBackend  # noqa: E402
from lrp.recording import read_recording, replay  # noqa: E402
from lrp.recording.replay import divergence  # noqa: E402
from lrp.runtime import Interpreter  # noqa: E402

PROGRAM = ROOT / "examples" / "wanderer.lrp"
STEP_MS = 10.0
MINUTES = (1, 2, 5, 10)


def rss_mb() -> float:
    """The resident set size now (not the peak), MB."""
    with open("/proc/self/statm") as statm:
        pages = int(statm.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def run(record: Path | None) -> tuple[list[float], float]:
    """RSS (MB) after each of MINUTES, and the wall time of the whole run."""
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
    begin = time.perf_counter()
    for step in range(1, checkpoints[-1] + 1):
        interpreter.step()
        backend.after_step(STEP_MS)
        if step in checkpoints:
            samples.append(rss_mb())
    wall = time.perf_counter() - begin
    backend.close()
    return samples, wall


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "run.mcap"
        plain, plain_wall = run(None)
        recorded, recorded_wall = run(path)
        size = path.stat().st_size
        print(f"{'simulated minutes':<28}" + "".join(f"{m:>9}" for m in MINUTES))
        print(f"{'RSS without --record (MB)':<28}" + "".join(f"{v:>9.1f}" for v in plain))
        print(f"{'RSS with --record (MB)':<28}" + "".join(f"{v:>9.1f}" for v in recorded))
        print(f"run of 10 simulated minutes: {plain_wall:.2f} s wall without, "
              f"{recorded_wall:.2f} s with --record")
        print(f"recording: {size / 1e6:.1f} MB for 60,000 steps ({size / 60_000:.0f} B/step)")
        begin = time.perf_counter()
        recording = read_recording(path)
        read_s = time.perf_counter() - begin
        result = replay(recording)
        same = divergence(recording.records, result.records) == []
        total = read_s + result.wall_s
        print(f"replay --speed max: read {read_s:.2f} s + run {result.wall_s:.2f} s = "
              f"{total:.2f} s for 600 s recorded ({600 / total:,.0f}x real time, "
              f"{result.steps / result.wall_s:,.0f} steps/s); same transitions: {same}")


if __name__ == "__main__":
    main()
