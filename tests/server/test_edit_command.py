"""`lrp edit` as a user runs it: the URL line, a new file, a broken file, stopping cleanly,
and kill -9 in the middle of saves."""

from __future__ import annotations

import random
import signal
import time

from .conftest import COUNTER
from .helpers import start_server


def test_a_missing_file_is_created_from_the_template_and_runs(tmp_path):
    path = tmp_path / "new.lrp"
    server = start_server(path)
    try:
        page = server.page()
        assert page.hello["check"]["ok"] and page.hello["text"] == path.read_text()
        page.until(lambda m: m["type"] == "state" and m["status"] == "running"
                   and m["step"] > 3, "the template running")
        page.close()
    finally:
        assert server.stop(signal.SIGINT) == 0
    assert "created" in server.errors()


def test_a_file_with_a_syntax_error_opens_with_the_error_and_runs_once_it_parses(tmp_path):
    path = tmp_path / "broken.lrp"
    broken = COUNTER.replace("(state other)", "(state other")
    path.write_text(broken)
    server = start_server(path)
    try:
        page = server.page()
        hello = page.hello
        assert not hello["check"]["ok"] and hello["program"] is None
        assert hello["state"]["status"] == "stopped"
        error = hello["check"]["diagnostics"][0]
        assert error["severity"] == "error" and error["line"] >= 6
        seq = page.send("command", action="pause")
        assert page.of("error", in_reply_to=seq)["code"] == "not-running"
        page.send("edit", text=COUNTER, base_version=hello["text_version"])
        update = page.of("update")
        assert update["applied"] and update["reason"] == "the program started"
        page.until(lambda m: m["type"] == "state" and m["status"] == "running", "running")
        page.close()
    finally:
        assert server.stop(signal.SIGTERM) == 0
    assert path.read_text() == COUNTER


def test_ctrl_c_saves_the_last_edit_and_exits_0(tmp_path):
    path = tmp_path / "quit.lrp"
    path.write_text(COUNTER)
    server = start_server(path)
    page = server.page()
    text = COUNTER.replace("[5]", "[55]")
    page.send("edit", text=text, base_version=page.hello["text_version"])
    page.of("check")
    assert server.stop(signal.SIGINT) == 0  # before the debounced save: saved on exit
    assert path.read_text() == text
    assert server.url.startswith("http://127.0.0.1:") and "?token=" in server.url


def test_a_public_host_warns_and_still_needs_the_token(tmp_path):
    import httpx

    path = tmp_path / "public.lrp"
    path.write_text(COUNTER)
    server = start_server(path, "--host", "0.0.0.0")
    try:
        assert httpx.get(server.http("/"), timeout=10).status_code == 403
        assert httpx.get(server.url, timeout=10).status_code == 303
    finally:
        assert server.stop() == 0
    assert "warning: listening on 0.0.0.0" in server.errors()


def test_kill_9_in_the_middle_of_saves_leaves_the_old_or_a_new_text(tmp_path):
    path = tmp_path / "killed.lrp"
    path.write_text(COUNTER)
    sent = {COUNTER}
    pad = "; " + "x" * 200 + "\n"
    rounds = random.Random(8)
    saved_new = 0
    for round_ in range(3):
        before = path.read_text()
        server = start_server(path)
        page = server.page()
        version = page.hello["text_version"]
        deadline = time.monotonic() + 1.5 + rounds.random()
        number = 0
        while time.monotonic() < deadline:
            number += 1
            text = COUNTER + f"; round {round_} edit {number}\n" + pad * 2000  # ~400 KB
            sent.add(text)
            seq = page.send("edit", text=text, base_version=version)
            version = page.of("check", in_reply_to=seq)["text_version"]
        server.process.send_signal(signal.SIGKILL)
        server.stop()
        on_disk = path.read_text()
        assert on_disk in sent, f"round {round_}: FILE holds a mix ({len(on_disk)} chars)"
        saved_new += on_disk != before
        leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
        for name in leftovers:  # a temporary the kill interrupted: never FILE itself
            assert name.startswith(".killed.lrp.")
    assert saved_new >= 1  # saves did happen while editing, so the kills hit a saving server
