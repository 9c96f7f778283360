"""Subscribers that say which kinds of event they want hear only those, in order."""

from __future__ import annotations

import pytest

import lrp
from lrp import NotificationKind as Kind
from lrp.runtime.notices import EVENT_KINDS, Notices, event_kind, kinds_wanted, wants
from lrp.runtime.records import Notification, Record, UpdateResult

from .helpers import only, steps

FLIP = "(machine m (state a) (state b) (eps a -> b go) (eps b -> a)) (spawn m a)"


def test_a_subscriber_marked_with_wants_hears_only_those_kinds(make):
    heard: list[str] = []

    @wants("transition")
    def transitions(record: object) -> None:
        heard.append(event_kind(record))

    everything: list[str] = []
    it = make(FLIP)
    it.subscribe(transitions)
    it.subscribe(lambda record: everything.append(event_kind(record)))
    steps(it, 2)
    assert heard == ["transition", "transition"]
    assert everything == ["exit", "transition", "enter"] * 2


def test_an_object_says_what_it_wants_with_record_kinds_and_hears_notifications(make):
    class Problems:
        record_kinds = frozenset({"notification"})

        def __init__(self) -> None:
            self.heard: list[object] = []

        def __call__(self, record: object) -> None:
            self.heard.append(record)

    problems = Problems()
    it = make("(machine m (state a (running [nothere]))) (spawn m a)")
    it.subscribe(problems)
    steps(it, 2)
    assert [n.kind for n in problems.heard] == [Kind.UNKNOWN_NAME]  # reported once (E4)


def test_unsubscribing_a_subscriber_that_wants_some_kinds_stops_it(make):
    heard: list[object] = []
    it = make(FLIP)
    unsubscribe = it.subscribe(wants("enter")(lambda record: heard.append(record)))
    it.step()
    unsubscribe()
    it.step()
    assert [r.kind for r in heard] == ["enter"]


def test_a_failing_subscriber_that_wants_some_kinds_is_still_reported(make):
    @wants("enter")
    def broken(record: object) -> None:
        raise ValueError("bug in the UI")

    it = make(FLIP)
    it.subscribe(broken)
    steps(it, 3)
    assert "ValueError: bug in the UI" in only(it, Kind.SUBSCRIBER).message


def test_events_go_in_the_order_of_subscription_whatever_each_wants():
    notices = Notices(lambda: 0.0)
    heard: list[tuple[str, str]] = []
    notices.subscribe(lambda e: heard.append(("all", event_kind(e))))
    notices.subscribe(lambda e: heard.append(("updates", event_kind(e))), kinds=["update"])
    notices.subscribe(lambda e: heard.append(("last", event_kind(e))))
    notices.emit(Record("enter", 0.0, "m", state="a"))
    notices.emit(UpdateResult(True))
    notices.emit(Notification("exception", "boom", "m", 1, 1, 0.0))
    assert heard == [("all", "enter"), ("last", "enter"),
                     ("all", "update"), ("updates", "update"), ("last", "update"),
                     ("all", "notification"), ("last", "notification")]


def test_an_event_of_a_kind_of_its_own_reaches_those_that_want_everything():
    class Custom(Record):
        __slots__ = ()

    notices = Notices(lambda: 0.0)
    heard: list[str] = []
    notices.subscribe(lambda e: heard.append("all"))
    notices.subscribe(lambda e: heard.append("some"), kinds=EVENT_KINDS)
    notices.emit(Custom("mark", 0.0, "m"))
    assert heard == ["all"]


def test_wants_refuses_a_kind_that_does_not_exist():
    with pytest.raises(ValueError, match="unknown event kinds"):
        wants("entered")


def test_kinds_wanted_is_the_union_or_none_when_one_wants_everything():
    first = wants("enter")(lambda record: None)
    second = wants("exit", "update")(lambda record: None)
    assert kinds_wanted([first, second]) == {"enter", "exit", "update"}
    assert kinds_wanted([first, print]) is None
    assert kinds_wanted([]) == frozenset()


def test_the_interpreters_own_breakpoints_still_hit_on_every_kind_that_can(make):
    it = make(FLIP)
    it.breakpoints.add("m/b")
    it.step()
    assert it.paused
    assert isinstance(it, lrp.Interpreter)


def test_an_exit_nobody_hears_is_not_made_but_a_step_record_still_has_it(make, monkeypatch):
    from lrp.runtime import lifecycle

    made: list[str] = []

    class Counted(Record):
        __slots__ = ()

        def __new__(cls, kind: str, *args: object, **fields: object) -> Record:
            made.append(kind)
            return Record(kind, *args, **fields)  # type: ignore[arg-type]

    it = make(FLIP)
    it.subscribe(wants("transition")(lambda record: None))
    monkeypatch.setattr(lifecycle, "Record", Counted)
    it.tick()
    assert made == ["transition", "enter"]  # no exit: nobody hears one
    assert [r.kind for r in it.step().records] == ["exit", "transition", "enter"]
    heard: list[str] = []
    it.subscribe(wants("exit")(lambda record: heard.append(record.kind)))
    it.tick()
    assert heard == ["exit"]
