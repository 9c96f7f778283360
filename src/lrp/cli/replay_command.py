"""``lrp replay RUN.mcap [--program EDITED.lrp] [--trace OUT.jsonl] [--speed X|max]``.

Re-runs a recording open-loop (see `lrp.recording.replay`) and says whether the behaviour is
the recorded one, or where it first diverges. Exit status: 0 when replayed (whatever the
divergence), 1 when the edited program has a syntax error, 2 when the recording cannot be
used (not MCAP, not an lrp recording, unreadable) or an option is wrong.
"""

from __future__ import annotations

import json
import math
import time
from typing import Any

import click

from ..language import LRPSyntaxError, parse
from .option_types import parse_speed
from .outputs import Input, Output, check_outputs
from .source import fail, read_or_exit


@click.command()
@click.argument("recording", metavar="RUN.mcap")
@click.option("--program", metavar="EDITED.lrp",
              help="Replay the recorded inputs against this program instead.")
@click.option("--trace", metavar="OUT.jsonl",
              help="Write every record of the replay as one JSON object per line.")
@click.option("--speed", metavar="X", callback=parse_speed,
              help="Recorded time per wall time: 1 is real time [default], max does not wait.")
def replay(recording: str, program: str | None, trace: str | None,
           speed: float | None) -> None:
    """Replay RUN.mcap (from lrp run --record): the recorded program, or --program, on the
    recorded sensor values, open-loop; print where its transitions first diverge."""
    from ..recording import RecordingError, read_recording
    from ..recording.replay import divergence, record_steps
    from ..recording.replay import replay as run_replay

    inputs = [Input("the recording", recording)]
    if program is not None:
        inputs.append(Input("the program", program))
    check_outputs([Output("--trace", trace)] if trace is not None else [], inputs)
    begin = time.perf_counter()
    try:
        recorded = read_recording(recording)
    except RecordingError as error:
        fail(f"error: {error}", 2)
    read_s = time.perf_counter() - begin
    text = None
    if program is not None:
        text = read_or_exit(program)
        try:
            parse(text, program)
        except LRPSyntaxError as error:
            fail(str(error), 1)
    say = _say
    first = recorded.programs[0]
    steps = len(recorded.steps)
    end_ms = recorded.steps[-1][2] if recorded.steps else 0.0
    say(f"replaying {recording}: {steps} steps, {end_ms / 1000.0:.2f} s recorded, "
        f"program {first.filename}" + (f" ({len(recorded.programs)} versions)"
                                       if len(recorded.programs) > 1 else ""))
    if not recorded.complete:
        say(f"warning: {recording} was cut short (it has no end): replaying up to its last "
            f"complete chunk, {steps} steps")
    if program is not None:
        say(f"against {program}, open loop: its motor commands are recorded (in --trace, as "
            "'command' records) but do not change its inputs, which are the recorded sensor "
            "values")
    out = open(trace, "w", encoding="utf-8") if trace is not None else None  # noqa: SIM115
    try:
        result = run_replay(recorded, text, program or "<program>",
                            observer=_tracer(out) if out is not None else None,
                            pace=_pacer(speed if speed is not None else 1.0))
    finally:
        if out is not None:
            out.close()
    lines = divergence(recorded.records, result.records,
                       record_steps(recorded.records, recorded.steps), result.record_steps)
    transitions = len(result.transitions())
    if not lines:
        say(f"same behaviour: {transitions} transitions, the recorded ones at the recorded "
            "times")
    for line in lines:
        say(line)
    total_s = read_s + result.wall_s
    rate = (end_ms / 1000.0) / total_s if total_s > 0 else math.inf
    say(f"replayed {result.steps} steps in {total_s:.3f} s, reading the file "
        f"{read_s:.3f} s of it ({rate:,.0f}x real time); {result.commands} motor commands "
        "went nowhere (open loop)")


def _say(line: str) -> None:
    click.echo(line, err=True)


def _tracer(stream: Any) -> Any:
    def write(event: Any) -> None:
        to_dict = getattr(event, "to_dict", None)
        if to_dict is not None:
            stream.write(json.dumps(to_dict(), default=repr) + "\n")
        elif isinstance(event, dict):  # a motor command of the replayed program
            stream.write(json.dumps(event, default=repr) + "\n")

    return write


def _pacer(speed: float) -> Any:
    if math.isinf(speed):
        return None
    origin: list[float] = []

    def pace(time_ms: float) -> None:
        now = time.perf_counter()
        if not origin:
            origin.extend((now, time_ms))
        wait = origin[0] + (time_ms - origin[1]) / 1000.0 / speed - now
        if wait > 0:
            time.sleep(wait)

    return pace


__all__ = ["replay"]

