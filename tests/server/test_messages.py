"""The protocol against a real server: bad messages get errors while the run steps on,
commands, variables, edits seen by every page, saving."""

from __future__ import annotations

import ast
import json

import pytest

from lrp.runtime.snapshot import to_json

from .conftest import COUNTER


def errors_for(page, sent: int) -> list[dict]:
    """Read until `sent` error replies have arrived."""
    found: list[dict] = []
    while len(found) < sent:
        found.append(page.of("error"))
    return found


def test_garbage_huge_and_out_of_order_messages_get_errors_while_the_run_steps(shared_server):
    page = shared_server.page()
    before = page.step_now()
    bad = [
        "not json", "[1, 2]", "{}", '{"type": 5}', json.dumps({"type": "edit", "seq": 1}),
        json.dumps({"type": "nonsense", "seq": 2}), "\u0000\u00ff", "9" * 5000,
        '{"type": "edit", "seq": 1, "text": "\\ud800", "base_version": 1}',
        json.dumps({"type": "command", "seq": 3, "action": "explode"}),
        json.dumps({"type": "delay", "seq": 4, "ms": -1}),
        json.dumps({"type": "speed", "seq": 5, "factor": 2}),
        json.dumps({"type": "set_variable", "seq": 6, "scope": "", "name": "count",
                    "literal": "__import__('os').system('touch /tmp/pwned')"}),
        json.dumps({"type": "ping", "seq": 6}),  # out of order: seq not growing
        json.dumps({"type": "ping"}),  # no seq
        json.dumps({"type": "ping", "seq": True}),
        "{" * 100_000,  # deep nesting
        json.dumps({"type": "edit", "seq": 7, "text": "x" * (1024 * 1024 + 10),
                    "base_version": 1}),  # over 1 MiB
    ]
    for frame in bad:
        page.raw(frame)
    page.raw(b"\x00\x01binary")
    replies = errors_for(page, len(bad) + 1)
    codes = [reply["code"] for reply in replies]
    assert codes == ["bad-json", "bad-message", "bad-message", "bad-message", "bad-message",
                     "bad-message", "bad-json", "bad-json", "bad-json", "bad-message",
                     "bad-message",
                     "no-sim", "bad-literal", "out-of-order", "out-of-order", "out-of-order",
                     "bad-json", "too-large", "binary"], codes
    assert all(isinstance(reply["message"], str) and reply["message"] for reply in replies)
    page.seq = 100  # past the numbers the raw frames used
    page.send("ping")
    assert page.of("pong")["in_reply_to"] == page.seq  # the connection still works
    after = page.step_now()
    assert after > before  # the interpreter kept stepping
    page.close()
    assert shared_server.process.poll() is None


def test_set_variable_parses_a_literal_and_refuses_bad_input(shared_server):
    page = shared_server.page()
    seq = page.send("set_variable", scope="", name="limit", literal="[1, 2.5, 'x']")
    assert page.of("variable_set", in_reply_to=seq) == {
        "type": "variable_set", "in_reply_to": seq, "scope": "", "name": "limit",
        "value": [1, 2.5, "x"]}
    # the state showing it may come before the reply (the reply waits for the command's
    # future on the event loop, the 30 Hz frame does not)
    page.seen_or_until(lambda m: m["type"] == "state"
                       and m["variables"].get("", {}).get("limit") == [1, 2.5, "x"],
                       "the new value")
    seq = page.send("set_variable", scope="", name="limit", literal="1 +")
    error = page.of("error", in_reply_to=seq)
    assert error["code"] == "bad-literal" and "literal" in error["message"]
    seq = page.send("set_variable", scope="counter", name="nope", literal="1")
    error = page.of("error", in_reply_to=seq)
    assert error["code"] == "unknown-variable" and "nope" in error["message"]
    seq = page.send("set_variable", scope="counter", name="n", literal="-1000000")
    assert page.of("variable_set", in_reply_to=seq)["scope"] == "counter"
    page.until(lambda m: m["type"] == "state" and
               m["variables"].get("counter", {}).get("n", 0) < 0, "the machine variable")
    page.send("ping")  # refused ones got no success reply: only errors answered them
    page.of("pong", in_reply_to=page.seq)
    assert not [m for m in page.seen if m["type"] == "variable_set"
                and m["in_reply_to"] in (seq - 1, seq - 2)]
    page.close()


def test_pause_step_resume_and_the_status(server):
    page = server.page()
    page.send("command", action="pause")
    paused = page.until(lambda m: m["type"] == "state" and m["status"] == "paused", "paused")
    page.send("command", action="step")
    stepped = page.until(lambda m: m["type"] == "state" and m["step"] > paused["step"],
                         "one step")
    assert stepped["step"] == paused["step"] + 1 and stepped["status"] == "paused"
    page.send("command", action="resume")
    page.until(lambda m: m["type"] == "state" and m["status"] == "running"
               and m["step"] > stepped["step"] + 5, "running again")
    seq = page.send("command", action="step")
    assert page.of("error", in_reply_to=seq)["code"] == "not-paused"
    page.close()


def test_an_edit_is_checked_applied_saved_and_seen_by_the_other_page(server):
    first, second = server.page(), server.page()
    version = first.hello["text_version"]
    text = COUNTER.replace("(state other)", "(state other) (state third)")
    seq = first.send("edit", text=text, base_version=version)
    # a text that parses goes to the run first: its update and program, then its check
    update = first.of("update")
    assert update["applied"] and not update["restarted"]
    assert update["added"] == ["state counter/third"]
    program = first.of("program")
    assert "third" in [s["name"] for s in program["machines"][0]["states"]]
    check = first.of("check", in_reply_to=seq)
    assert check["ok"] and check["applied"] and check["text_version"] == version + 1
    seen = second.of("text")
    assert seen["text"] == text and seen["origin"] == "page"
    assert seen["client_id"] == first.hello["client_id"]
    first.of("saved", ok=True)
    assert server.file.read_text() == text
    # the second page's edit based on the old version is stale; on the new one it is fine
    seq = second.send("edit", text=COUNTER, base_version=version)
    assert second.of("error", in_reply_to=seq)["code"] == "stale"
    broken = text.replace("(state third)", "(state third")
    seq = second.send("edit", text=broken, base_version=seen["text_version"])
    check = second.of("check", in_reply_to=seq)
    assert not check["ok"] and not check["applied"]
    assert check["diagnostics"][0]["severity"] == "error"
    assert first.of("text")["text"] == broken
    assert second.step_now() < second.step_now()  # the last good program keeps running
    first.close()
    second.close()


def test_messages_are_deflated_for_a_page_that_offers_it(shared_server):
    """The client offers permessage-deflate (websockets does, as browsers do); the server
    takes it, so a big `program` reaches a browser page in a few socket reads rather than
    one per kilobyte; the messages read back the same."""
    page = shared_server.page()
    offered = page.socket.request.headers.get("Sec-WebSocket-Extensions")
    assert offered is not None and "permessage-deflate" in offered
    taken = page.socket.response.headers.get("Sec-WebSocket-Extensions")
    assert taken is not None and "permessage-deflate" in taken
    assert page.hello["type"] == "hello" and page.hello["program"]["machines"]
    seq = page.send("ping")
    assert page.of("pong", in_reply_to=seq)["in_reply_to"] == seq
    page.close()


def test_messages_go_uncompressed_to_a_page_that_does_not_offer_deflate(shared_server):
    """Compression is the page's choice: a client without the extension reads plain frames."""
    page = shared_server.page(compression=None)
    assert page.socket.request.headers.get("Sec-WebSocket-Extensions") is None
    assert page.socket.response.headers.get("Sec-WebSocket-Extensions") is None
    assert page.hello["program"]["machines"]
    page.close()


def test_a_reopened_page_gets_the_current_text_and_state(server):
    page = server.page()
    text = COUNTER.replace("(var limit := [5])", "(var limit := [6])")
    page.send("edit", text=text, base_version=page.hello["text_version"])
    page.of("update")
    page.close()
    again = server.page()
    hello = again.hello
    assert hello["text"] == text and hello["check"]["ok"]
    assert hello["state"]["full"] and hello["state"]["variables"][""]["limit"] == 6
    assert [i["path"] for i in hello["state"]["instances"]] == ["counter"]
    assert hello["program"]["machines"][0]["path"] == "counter"
    again.close()


def test_a_change_on_disk_reaches_the_pages(server):
    page = server.page()
    changed = COUNTER.replace("(state other)", "(state fromdisk)").replace(
        "counting -> other", "counting -> fromdisk")
    server.file.write_text(changed)
    seen = page.until(lambda m: m["type"] == "text" and m["origin"] == "disk", "disk text")
    assert seen["text"] == changed
    update = page.of("update")
    assert update["applied"]
    page.close()


@pytest.mark.parametrize("literal", ["-5", "'text'", "{'a': (1, 2)}", "None", "1e3"])
def test_literals_of_every_kind_are_accepted(shared_server, literal):
    page = shared_server.page()
    seq = page.send("set_variable", scope="", name="limit", literal=literal)
    reply = page.until(lambda m: m["type"] in ("variable_set", "error")
                       and m["in_reply_to"] == seq, "the answer")
    assert reply["type"] == "variable_set"
    assert reply["value"] == json.loads(json.dumps(to_json(ast.literal_eval(literal))))
    page.close()


RUNAWAY = """\
(var n := [0])
(machine m
  (state idle (running [n = n + 1]))
  (state spin (onentry [while True: pass]))
  (state after)
  (on go idle -> spin)
  (event go [n > 3])
  (eps spin -> after))
(spawn m idle)
"""


def test_a_runaway_block_shows_as_stuck_and_is_interrupted_from_the_page(tmp_path):
    from .helpers import start_server

    path = tmp_path / "runaway.lrp"
    path.write_text(RUNAWAY)
    # The watchdog is off: this is the page's interrupt. With `lrp edit`'s default 2,000 ms
    # block timeout, a loaded machine could let the watchdog end the spin before the page
    # had connected, and then no state message ever says "stuck".
    server = start_server(path, "--block-timeout", "0")
    try:
        page = server.page()
        stuck = page.until(lambda m: m["type"] == "state" and m["stuck"], "stuck")["stuck"]
        assert "onentry of state 'spin'" in stuck["where"] and stuck["line"] == 4
        page.send("command", action="interrupt")
        seen: dict[str, dict] = {}

        def both(message: dict) -> bool:
            if message["type"] == "notifications":
                for item in message["items"]:
                    if item["kind"] == "interrupted":
                        seen["note"] = item
            if (message["type"] == "state" and "instances" in message
                    and message["instances"][0]["state"] == "after"):
                seen["after"] = message
            return len(seen) == 2

        page.until(both, "the interrupt notification and the program going on")
        item, after = seen["note"], seen["after"]
        assert item["line"] == 4 and item["instance"] == "m"
        assert after["stuck"] is None
        page.close()
    finally:
        assert server.stop() == 0
