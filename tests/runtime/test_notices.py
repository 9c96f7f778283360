"""Subscribers that say which kinds of event they want hear only those, in order."""

from __future__ import annotations

from typing import Any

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


def test_an_object_with_a_call_method_is_called_as_ever_and_reported_as_subscribed(make):
    # a subscriber whose class defines `__call__` is called through that method bound to
    # it (a cheaper call); a static `__call__` and a failing one behave as they would
    class Counter:
        def __init__(self) -> None:
            self.kinds: list[str] = []

        def __call__(self, record: Any) -> None:
            self.kinds.append(record.kind)

    class Static:
        kinds: list[str] = []

        @staticmethod
        def __call__(record: Any) -> None:
            Static.kinds.append(record.kind)

    class Broken:
        record_kinds = frozenset({"enter"})

        def __call__(self, record: Any) -> None:
            raise ValueError("bug in the UI")

        def __repr__(self) -> str:
            return "<the broken one>"

    it = make(FLIP)
    counter = Counter()
    it.subscribe(counter)
    it.subscribe(Static())
    it.subscribe(Broken())
    it.step()
    # (a notification's `kind` is its own: the broken subscriber's, heard by the others)
    assert counter.kinds == Static.kinds == ["exit", "transition", "enter", Kind.SUBSCRIBER]
    problem = only(it, Kind.SUBSCRIBER).message
    assert "subscriber <the broken one> raised ValueError: bug in the UI" in problem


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


def test_an_exit_or_entry_nobody_hears_is_not_made_but_a_step_record_still_has_it(
        make, monkeypatch):
    from lrp.runtime import lifecycle, records

    made: list[str] = []

    def counted_state(kind: str, *args: Any) -> Record:
        made.append(kind)
        return records.state_record(kind, *args)

    def counted_transition(*args: Any) -> Record:
        made.append("transition")
        return records.transition_record(*args)

    it = make(FLIP)
    it.subscribe(wants("transition")(lambda record: None))
    # the lifecycle makes a step's records with these two (and `Record` for the rarer kinds)
    monkeypatch.setattr(lifecycle, "state_record", counted_state)
    monkeypatch.setattr(lifecycle, "transition_record", counted_transition)
    it.tick()
    assert made == ["transition"]  # no exit, no entry: nobody hears them
    assert [r.kind for r in it.step().records] == ["exit", "transition", "enter"]
    heard: list[str] = []
    it.subscribe(wants("exit", "enter")(lambda record: heard.append(record.kind)))
    it.tick()
    assert heard == ["exit", "enter"]


def test_a_spawn_or_stop_nobody_hears_is_not_made_but_a_step_record_still_has_it(
        make, monkeypatch):
    from lrp.runtime import lifecycle, records

    made: list[str] = []

    def counted_state(kind: str, *args: Any) -> Record:
        made.append(kind)
        return records.state_record(kind, *args)

    def counted_record(kind: str, *args: Any, **options: Any) -> Record:
        made.append(kind)
        return records.Record(kind, *args, **options)

    it = make("(machine m (state a (machine n (state x)) (onentry (spawn n x))) (state b)"
              " (eps a -> b go) (eps b -> a back)) (spawn m a)")
    it.subscribe(wants("transition")(lambda record: None))
    monkeypatch.setattr(lifecycle, "state_record", counted_state)
    monkeypatch.setattr(lifecycle, "Record", counted_record)
    it.tick()  # a -> b: n stops
    it.tick()  # b -> a: n is spawned again
    assert made == []
    assert [r.kind for r in it.step().records] == ["exit", "stop", "exit", "transition",
                                                   "enter"]
    assert [r.kind for r in it.step().records] == ["exit", "transition", "enter", "spawn",
                                                   "enter"]
    heard: list[str] = []
    it.subscribe(wants("spawn", "stop")(lambda record: heard.append(record.kind)))
    it.tick()
    it.tick()
    assert heard == ["stop", "spawn"]
