"""The trace and the log read in the order things happen, and everything `lrp run` prints
is traced (issue 6, part A: an `update` record came after the records it caused, with an
earlier time; `--watch` read problems had no time and were missing from the trace)."""

from __future__ import annotations

import io
import json
import queue

import pytest

import lrp
from lrp.cli.report import InOrder, Log, Tally, Trace
from lrp.cli.runner import Limits, make_runner, no_pacing
from lrp.cli.watch import Edit
from lrp.runtime.backend import HeadlessBackend

from .test_process import Process, rewrite

FIRST = "(machine m (state a))\n(spawn m a)\n"
#: The update adds a machine whose start takes 2 s of interpreter time (a manual clock).
SECOND = FIRST + "(machine slow (state s (onentry [lrp.sleep(2)])))\n(spawn slow s)\n"


def run_with_edits(*edits: Edit) -> tuple[list[dict], list[str]]:
    """Run FIRST for 3 steps on the manual clock, applying `edits` between steps."""
    stream, log_stream = io.StringIO(), io.StringIO()
    trace, log = Trace(stream, "t.jsonl"), Log(log_stream, "p.lrp")
    outputs = InOrder([trace, log])
    pending: queue.Queue[Edit] = queue.Queue()
    for edit in edits:
        pending.put(edit)
    backend = HeadlessBackend(manual=True)
    runner = make_runner(lrp.parse(FIRST, "p.lrp"), backend, [Tally(), outputs], step_ms=10.0,
                         pacer=no_pacing(), limits=Limits(ticks=3), tally=Tally(),
                         edits=pending, holding=outputs.holding)
    runner.run()
    return [json.loads(line) for line in stream.getvalue().splitlines()], \
        log_stream.getvalue().splitlines()


def test_an_update_comes_before_the_records_it_caused_and_time_never_goes_back():
    records, log = run_with_edits(Edit(SECOND))
    kinds = [(r["kind"], r.get("instance")) for r in records]
    update = kinds.index(("update", None))
    assert kinds[update + 1:update + 3] == [("spawn", "slow"), ("enter", "slow")]
    times = [r["time"] for r in records]
    assert times == sorted(times)
    assert records[update]["time"] <= records[update + 1]["time"]
    [applied] = [i for i, line in enumerate(log) if "update applied" in line]
    after = [line for line in log[applied + 1:] if not line.startswith("    ")]
    assert after[0].endswith(" s] slow: spawned in s")


def test_without_an_update_records_pass_straight_through():
    seen: list[object] = []
    outputs = InOrder([seen.append])
    outputs("a")
    with outputs.holding():
        outputs("b")
        with outputs.holding():
            outputs("c")
        assert seen == ["a"]
    assert seen == ["a", "b", "c"]


def test_held_records_are_delivered_even_when_the_update_is_interrupted():
    seen: list[object] = []
    outputs = InOrder([seen.append])
    with pytest.raises(KeyboardInterrupt), outputs.holding():
        outputs("spawn")
        raise KeyboardInterrupt
    assert seen == ["spawn"]


def test_a_watch_problem_has_a_time_and_is_traced():
    problem = "error: cannot read 'p.lrp': no such file; still running the last good program"
    stream = io.StringIO()
    trace = Trace(stream)
    trace.message(1220.0, problem)
    assert json.loads(stream.getvalue()) == {
        "time": 1220.0, "kind": "message", "severity": "error", "message": problem}


def read_trace(path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_real_watched_run_traces_what_it_prints_in_order(write, tmp_path):
    program, trace = write(FIRST), tmp_path / "trace.jsonl"
    process = Process("run", program, "--watch", "--delay", "5", "--trace", trace)
    try:
        process.expect(f"watching {program} for changes")
        rewrite(program, FIRST + "(machine n (state b (onentry [lrp.sleep(0.05)])))\n"
                         "(spawn n b)\n")
        process.expect("update applied:")
        process.expect("n: spawned in b")
        program.unlink()
        problem = process.expect("cannot read")
        program.write_text(FIRST)
        assert process.interrupt() == 0
    finally:
        process.close()
    assert problem.startswith("[") and "s] error: cannot read" in problem
    records = read_trace(trace)
    times = [r["time"] for r in records]
    assert times == sorted(times)
    kinds = [r["kind"] for r in records]
    assert kinds[0] == "message" and "watching" in records[0]["message"]
    update = kinds.index("update")
    assert (records[update + 1]["kind"], records[update + 1]["instance"]) == ("spawn", "n")
    messages = [r for r in records if r["kind"] == "message" and r["severity"] == "error"]
    assert any("cannot read" in r["message"] for r in messages)
    assert kinds[-1] == "summary"
    printed = [line for line in process.seen if "cannot read" in line]
    assert [line.split("] ", 1)[1] for line in printed] == [
        r["message"] for r in messages if "cannot read" in r["message"]]
