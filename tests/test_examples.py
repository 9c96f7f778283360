"""Every program in examples/ parses and runs, and each does what its comment says."""

from __future__ import annotations

from pathlib import Path

import pytest

import lrp
from lrp.language.check import check

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.lrp"))


class Silent:
    """A stand-in for every device: calls do nothing, reads are dark, bumpers unpressed."""

    def read(self) -> int:
        return 0

    def is_pressed(self) -> bool:
        return False

    def forward(self, distance: float) -> None:
        pass

    def backward(self, distance: float) -> None:
        pass


DEVICES = {
    name: Silent() for name in ("light", "bumper", "range", "motors", "leftmotor", "rightmotor")
}


def run(path: Path, seconds: float, step_ms: float = 10) -> lrp.Interpreter:
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(path.read_text(), bindings=DEVICES, clock=clock,
                                  filename=path.name)
    for _ in range(int(seconds * 1000 / step_ms)):
        interpreter.step()
        clock.advance(step_ms)
    return interpreter


def example(name: str) -> Path:
    return next(path for path in EXAMPLES if path.name == name)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda path: path.name)
def test_example_passes_a_strict_check(path):
    assert check(lrp.parse(path.read_text(), path.name)) == []


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda path: path.name)
def test_example_parses_and_runs_without_notifications(path):
    interpreter = run(path, seconds=3)
    assert interpreter.active_states()
    assert interpreter.notifications == []


def test_escapement_alternates_every_500_ms():
    interpreter = run(example("escapement.lrp"), seconds=0)
    clock = interpreter.clock
    assert isinstance(clock, lrp.ManualClock)
    seen = []
    for _ in range(200):
        interpreter.step()
        seen.append(interpreter.active_states()[0])
        clock.advance(10)
    changes = [i for i in range(1, len(seen)) if seen[i] != seen[i - 1]]
    assert changes == [50, 100, 150]
    assert interpreter.variables()["ticks"] == 2


def test_timer_rings_after_ten_seconds_while_the_clock_counts_minutes():
    interpreter = run(example("timer.lrp"), seconds=9.9)
    assert "timer/waiting" in interpreter.active_states()
    clock = interpreter.clock
    assert isinstance(clock, lrp.ManualClock)
    for _ in range(20):
        interpreter.step()
        clock.advance(10)
    assert "timer/ringing" in interpreter.active_states()
    for _ in range(12_000):
        interpreter.step()
        clock.advance(10)
    values = interpreter.variables()
    assert values["rang"] is True
    assert (values["minutes"], values["seconds"]) == (2, 10)


def test_concurrency_runs_two_children_of_one_state_side_by_side():
    interpreter = run(example("concurrency.lrp"), seconds=3.05)
    paths = [i.path for i in interpreter.instances()]
    assert paths == ["both", "both/active/blinker", "both/active/beeper"]
    assert interpreter.variables() == {"blinks": 6, "beeps": 5}


def test_two_top_level_spawns_are_two_root_machines():
    interpreter = run(example("timer.lrp"), seconds=1)
    assert [root.path for root in interpreter.roots] == ["timer", "clock"]


def test_inline_event_fires_when_its_condition_holds():
    interpreter = run(example("inline_events.lrp"), seconds=1)
    assert interpreter.active_states() == ["counter/done"]
    assert interpreter.variables()["x"] == 4
    assert interpreter.last_transition("counter") == "t-done"
