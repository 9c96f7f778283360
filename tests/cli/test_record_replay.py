"""Record a run to MCAP and replay it: the same program reproduces the recorded transitions
exactly; an edited one reports where it first diverges; a cut-short file still replays; a
foreign or corrupt file is one line and status 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from mcap.reader import make_reader

from lrp.cli import main
from lrp.recording import read_recording, replay
from lrp.recording.replay import divergence

from .helpers import invoke

ROOT = Path(__file__).resolve().parents[2]
FOLLOWER = ROOT / "examples" / "line_follower.lrp"


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    """A line-follower run on the simulator, recorded: long enough to bump the first box."""
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    result = invoke("run", FOLLOWER, "--sim", "line", "--speed", "max", "--duration", "62",
                    "-q", "--record", path)
    assert result.exit_code == 0, result.output
    assert "recording" in result.output
    return path


def test_replaying_the_recorded_program_reproduces_its_transitions_exactly(recorded):
    recording = read_recording(recorded)
    assert recording.complete and recording.robot
    names = [t["name"] for t in recording.transitions()]
    assert "t-bumpturn" in names and len(names) > 100
    result = replay(recording)
    assert result.steps == len(recording.steps)
    strip = [{k: v for k, v in r.items() if k != "t"} for r in recording.records]
    assert result.records == strip  # every transition, entry and exit, at the same times
    assert divergence(recording.records, result.records) == []


def test_the_replay_command_says_same_behaviour(recorded):
    result = invoke("replay", recorded, "--speed", "max")
    assert result.exit_code == 0, result.output
    assert "same behaviour:" in result.output
    assert "x real time" in result.output


def test_an_edited_program_reports_its_first_divergence(recorded, tmp_path):
    edited = tmp_path / "edited.lrp"
    edited.write_text(FOLLOWER.read_text().replace("(var maxlook := [100])",
                                                   "(var maxlook := [60])"))
    trace = tmp_path / "out.jsonl"
    result = invoke("replay", recorded, "--program", edited, "--speed", "max",
                    "--trace", trace)
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    first = next(line for line in lines if line.startswith("first divergence"))
    assert " instead of " in first
    assert any(" entries instead of " in line for line in lines)
    assert "open loop" in result.output and "do not change its inputs" in result.output
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    kinds = {r["kind"] for r in records}
    assert {"transition", "enter", "command"} <= kinds


def test_an_unchanged_program_given_as_edited_does_not_diverge(recorded, tmp_path):
    same = tmp_path / "same.lrp"
    same.write_text(FOLLOWER.read_text())
    result = invoke("replay", recorded, "--program", same, "--speed", "max")
    assert "same behaviour:" in result.output


def test_the_divergence_wording():
    old = [{"kind": "transition", "instance": "follower", "name": "t-bumpturn", "time": 12910.0},
           *[{"kind": "enter", "instance": "follower", "state": "looking"}] * 17]
    new = [{"kind": "transition", "instance": "follower", "name": "t-bumpturn", "time": 12300.0},
           *[{"kind": "enter", "instance": "follower", "state": "looking"}] * 14]
    assert divergence(old, new) == [
        "first divergence, transition 1: t-bumpturn at 12.30 s instead of 12.91 s "
        "[instance follower]",
        "follower/looking: 14 entries instead of 17",
    ]


def test_a_recording_cut_short_replays_up_to_its_last_complete_chunk(recorded, tmp_path):
    data = recorded.read_bytes()
    full = read_recording(recorded)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])  # what a killed process leaves
    recording = read_recording(cut)
    assert not recording.complete
    assert 0 < len(recording.steps) < len(full.steps)
    result = replay(recording)
    replayed = [r for r in result.transitions()]
    recorded_prefix = [{k: v for k, v in r.items() if k != "t"} for r in full.transitions()]
    assert replayed == recorded_prefix[: len(replayed)] and replayed
    shown = invoke("replay", cut, "--speed", "max")
    assert shown.exit_code == 0
    assert "was cut short" in shown.output and "same behaviour" in shown.output


@pytest.mark.parametrize("content", [b"", b"hello, not a recording\n", b"\x89MCAP0\r\n" + b"\0" * 7,
                                     bytes(range(256)) * 10])
def test_a_foreign_or_corrupt_file_is_one_line_and_status_2(tmp_path, content):
    path = tmp_path / "bad.mcap"
    path.write_bytes(content)
    result = invoke("replay", path)
    assert result.exit_code == 2
    (line,) = result.output.strip().splitlines()
    assert line.startswith(f"error: {path}: ")


def test_an_mcap_file_that_is_not_an_lrp_recording_is_refused(tmp_path):
    from mcap.writer import Writer

    path = tmp_path / "other.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start()
        writer.finish()
    result = invoke("replay", path)
    assert result.exit_code == 2
    assert result.output.strip() == f"error: {path}: not an lrp recording (no /lrp/program channel)"


def test_channels_are_json_with_json_schemas_for_foxglove(recorded):
    with open(recorded, "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    topics = {channel.topic: channel for channel in summary.channels.values()}
    assert {"/lrp/program", "/lrp/step", "/lrp/record", "/lrp/variables", "/sensor/light",
            "/sensor/bumper", "/robot/pose", "/robot/command"} <= set(topics)
    for channel in topics.values():
        assert channel.message_encoding == "json"
        schema = summary.schemas[channel.schema_id]
        assert schema.encoding == "jsonschema"
        assert json.loads(schema.data)["type"] == "object"


def test_variables_are_recorded_only_when_they_change(recorded):
    with open(recorded, "rb") as stream:
        messages = [json.loads(m.data) for _, _, m in
                    make_reader(stream).iter_messages(topics=["/lrp/variables"])]
    assert messages[0]["step"] == 0 and messages[0]["globals"]["lightthresh"] == 128
    later = [m for m in messages[1:] if "nobump" in m["instances"].get("follower", {})]
    assert [m["instances"]["follower"]["nobump"] for m in later] == [False]


def test_record_needs_the_mcap_extension_and_not_an_input(tmp_path):
    result = invoke("run", FOLLOWER, "--ticks", "1", "--record", tmp_path / "run.txt")
    assert result.exit_code == 2 and "--record" in result.output
    assert main is not None


def test_a_process_killed_mid_run_leaves_a_recording_that_replays(tmp_path):
    """SIGKILL (no chance to finish the file): what was written replays exactly."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from .helpers import CI_ENV

    path = tmp_path / "killed.mcap"
    process = subprocess.Popen(
        [sys.executable, "-m", "lrp", "run", ROOT / "examples" / "wanderer.lrp", "--sim",
         "maze", "--speed", "max", "--duration", "100000", "-q", "--record", path],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        env=CI_ENV,
    )
    try:
        deadline = time.monotonic() + 120  # only so a broken build fails instead of hanging
        while not (path.exists() and path.stat().st_size > 150_000):  # several chunks
            assert process.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        os.kill(process.pid, signal.SIGKILL)
        process.wait(30)
    finally:
        if process.poll() is None:
            process.kill()
    recording = read_recording(path)
    assert not recording.complete and len(recording.steps) > 1000
    result = replay(recording)
    recorded = [{k: v for k, v in r.items() if k != "t"} for r in recording.transitions()]
    assert result.transitions()[: len(recorded)] == recorded and recorded


def test_live_updates_are_recorded_and_replayed_where_they_happened(tmp_path):
    import lrp
    from lrp.recording import Recorder

    before = "(var n := [0]) (machine m (state a (running [n = n + 1])) (state b)" \
             " (ontime 30 a -> b t-ab) (ontime 30 b -> a t-ba)) (spawn m a)"
    after = before.replace("(ontime 30 b -> a t-ba)", "(ontime 50 b -> a t-back)")
    path = tmp_path / "updates.mcap"
    with open(path, "wb") as stream:
        recorder = Recorder(stream)
        clock = lrp.ManualClock()
        it = lrp.Interpreter(before, clock=clock, subscribers=[recorder])
        recorder.started(it)

        def step() -> None:
            it.step()
            end = it.time()
            clock.advance(10)
            recorder.after_step(it, end, None)

        for _ in range(7):
            step()
        assert it.update(after).applied
        for _ in range(12):
            step()
        recorder.close()
    recording = read_recording(path)
    assert [p.version for p in recording.programs] == [1, 2]
    assert recording.programs[1].step == 7
    result = replay(recording)
    assert result.records == [{k: v for k, v in r.items() if k != "t"}
                              for r in recording.records]
    assert "t-back" in [t["name"] for t in result.transitions()]


def test_the_divergence_wording_tells_close_times_apart():
    old = [{"kind": "transition", "instance": "m", "name": "t-lit", "time": 587.0}]
    close = [{"kind": "transition", "instance": "m", "name": "t-lit", "time": 593.0}]
    assert divergence(old, close) == [
        "first divergence, transition 1: t-lit at 0.593 s instead of 0.587 s [instance m]"]
    closer = [{"kind": "transition", "instance": "m", "name": "t-lit", "time": 587.4}]
    assert divergence(old, closer, [3], [4]) == [
        "first divergence, transition 1: t-lit at 0.587 s instead of 0.587 s, "
        "step 4 instead of 3 [instance m]"]
