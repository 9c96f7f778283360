"""A run that never waits writes its log and trace in chunks (`Log.batch`, `Trace.batch`,
`Flusher`): the same lines, fewer writes, and nothing left unwritten when the batch ends.
(`lrp run --clock manual` runs are batched: test_run.py checks their whole output.)"""

from __future__ import annotations

import io
import json
import threading

from lrp.cli.report import Flusher, Log, Trace
from lrp.runtime.records import Record

WAIT_S = 60.0


class CountingStream(io.StringIO):
    """A stream that counts its writes and says when one came."""

    def __init__(self) -> None:
        super().__init__()
        self.writes = 0
        self.written = threading.Event()

    def write(self, text: str) -> int:
        self.writes += 1
        self.written.set()
        return super().write(text)


def transition(time_ms: float) -> Record:
    return Record("transition", time_ms, "m", "t", "a", "b")


def test_a_batched_log_writes_nothing_until_flushed_then_every_line_at_once():
    stream = CountingStream()
    log = Log(stream, "p.lrp")
    log.batch()
    for time_ms in (10.0, 20.0, 30.0):
        log(transition(time_ms))
    assert stream.getvalue() == "" and stream.writes == 0
    log.flush()
    assert stream.writes == 1
    assert stream.getvalue().splitlines() == [
        f"[   0.0{n}0 s] m: a -> b (t)" for n in (1, 2, 3)]


def test_ending_a_batch_writes_what_is_left_and_lines_go_out_one_by_one_again():
    stream = CountingStream()
    log = Log(stream, "p.lrp")
    log.batch()
    log.write("first")
    log.batch(False)
    assert stream.getvalue() == "first\n"
    log.write("second")
    assert stream.getvalue() == "first\nsecond\n" and stream.writes == 2


def test_a_batched_trace_holds_the_same_objects_in_the_same_order():
    plain, batched = io.StringIO(), io.StringIO()
    traces = Trace(plain), Trace(batched)
    traces[1].batch()
    for trace in traces:
        for time_ms in (10.0, 20.0):
            trace(transition(time_ms))
        trace.message(30.0, "warning: something")
    assert batched.getvalue() == ""
    written: list[str] = []
    batched.close = lambda: written.append(batched.getvalue())  # type: ignore[method-assign]
    traces[1].close()  # closing ends the batch first
    assert written == [plain.getvalue()]
    assert [json.loads(line)["kind"] for line in plain.getvalue().splitlines()] == [
        "transition", "transition", "message"]


def test_the_flusher_writes_out_on_its_own_thread_and_everything_when_stopped():
    stream = CountingStream()
    log = Log(stream, "p.lrp")
    flusher = Flusher([log], every_s=0.001).start()
    try:
        log.write("soon")
        assert stream.written.wait(WAIT_S)  # without another record or a flush() call
    finally:
        flusher.stop()
    log.write("after")
    assert stream.getvalue() == "soon\nafter\n"

