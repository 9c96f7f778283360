"""Breakpoints through the protocol against a real server: shared by every page, hits shown
as `breakpoint_hit` and `paused_at`, errors as data, moved by a renaming edit."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from .helpers import start_server

TICKER = """\
(var count := [0])
(machine m
  (state a (running [count = count + 1]))
  (state b)
  (ontime 30 a -> b t-ab)
  (ontime 30 b -> a))
(spawn m a)
"""


@pytest.fixture
def ticker(tmp_path: Path):
    path = tmp_path / "ticker.lrp"
    path.write_text(TICKER)
    running = start_server(path, "--delay", "1")
    yield running
    assert running.stop(signal.SIGTERM) == 0


def paused_at(page, name: str) -> dict:
    return page.until(lambda m: m["type"] == "state" and m["status"] == "paused"
                      and (m.get("paused_at") or [{}])[0].get("breakpoint") == name,
                      f"paused at {name}")


def test_a_breakpoint_set_by_one_page_is_shared_hit_and_cleared(ticker):
    first, second = ticker.page(), ticker.page()
    assert first.hello["breakpoints"] == [] and first.hello["state"]["paused_at"] is None
    seq = first.send("add_breakpoint", where="m/b")
    reply = first.of("breakpoints", in_reply_to=seq)
    assert reply["breakpoints"] == [{"where": "m/b", "kind": "state", "target": "m/b"}]
    assert second.of("breakpoints")["breakpoints"] == reply["breakpoints"]
    hit = first.of("breakpoint_hit")
    assert (hit["breakpoint"], hit["kind"], hit["instance"], hit["state"]) == \
        ("m/b", "state", "m", "b")
    assert hit["message"] == "entered m/b" and hit["transition"] is None
    state = paused_at(first, "m/b")
    assert state["step"] == hit["step"]
    assert paused_at(second, "m/b")["step"] == hit["step"]
    third = ticker.page()  # a page opened now sees the breakpoint and the pause
    assert third.hello["breakpoints"] == reply["breakpoints"]
    assert third.hello["state"]["paused_at"][0]["breakpoint"] == "m/b"
    # cleared before resuming: still set, it would stop the run again at the next entry
    seq = second.send("remove_breakpoint", where="m/b")
    assert second.of("breakpoints", in_reply_to=seq)["breakpoints"] == []
    assert first.of("breakpoints")["breakpoints"] == []
    second.send("command", action="resume")
    first.until(lambda m: m["type"] == "state" and m["status"] == "running"
                and m["paused_at"] is None, "running again")
    seq = first.send("add_breakpoint", where="t-ab")
    first.of("breakpoints", in_reply_to=seq)
    hit = first.of("breakpoint_hit", breakpoint="t-ab")
    assert (hit["kind"], hit["transition"], hit["state"]) == ("transition", "t-ab", None)
    assert hit["message"] == "transition t-ab (a->b) in m"
    paused_at(first, "t-ab")
    seq = first.send("list_breakpoints")
    assert [b["where"] for b in first.of("breakpoints", in_reply_to=seq)["breakpoints"]] == \
        ["t-ab"]
    for page in (first, second, third):
        page.close()


def test_bad_breakpoints_are_answered_with_errors(ticker):
    page = ticker.page()
    seq = page.send("add_breakpoint", where="m/bb")
    error = page.of("error", in_reply_to=seq)
    assert error["code"] == "bad-breakpoint"
    assert error["message"] == ("breakpoint m/bb: machine 'm' has no state 'bb' "
                                "(did you mean 'b'?)")
    seq = page.send("remove_breakpoint", where="m/a")
    error = page.of("error", in_reply_to=seq)
    assert error["code"] == "unknown-breakpoint" and "no breakpoint m/a" in error["message"]
    seq = page.send("add_breakpoint")
    assert page.of("error", in_reply_to=seq)["code"] == "bad-message"
    seq = page.send("add_breakpoint", where="  ")
    assert page.of("error", in_reply_to=seq)["code"] == "bad-message"
    seq = page.send("list_breakpoints")
    assert page.of("breakpoints", in_reply_to=seq)["breakpoints"] == []
    page.close()


def test_a_renaming_edit_moves_the_breakpoint_and_the_pages_are_told(ticker):
    page = ticker.page()
    seq = page.send("add_breakpoint", where="a->b")
    page.of("breakpoints", in_reply_to=seq)
    renamed = TICKER.replace("(state b)", "(state c)").replace("-> b", "-> c").replace(
        "(ontime 30 b ->", "(ontime 30 c ->")
    page.send("edit", text=renamed, base_version=page.hello["text_version"])
    moved = page.until(lambda m: m["type"] == "breakpoints" and m["in_reply_to"] is None,
                       "the breakpoints after the update")
    assert moved["breakpoints"] == [{"where": "a->c", "kind": "transition", "target": "a->c"}]
    page.close()
