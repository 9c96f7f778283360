"""The document in-process: saving keeps line endings, conflicts keep both texts, a file
that cannot be written is reported and the text kept."""

from __future__ import annotations

import asyncio
import os
from concurrent.futures import Future
from pathlib import Path
from types import SimpleNamespace

import pytest

from lrp import parse
from lrp.runtime.backend import HeadlessBackend
from lrp.runtime.pacing import Pacing
from lrp.runtime.records import UpdateResult
from lrp.runtime.runner import Runner
from lrp.ui import document as document_module
from lrp.ui.document import Document, Stale

from .conftest import COUNTER

WAIT_S = 60.0  # the most a test waits for the document or the run; it normally takes ms


class Sent:
    def __init__(self) -> None:
        self.messages: list[tuple[dict, str | None, str | None]] = []
        self.notes: list[tuple[str, str, str]] = []

    def send(self, message, to=None, exclude=None) -> None:
        self.messages.append((message, to, exclude))

    def notify(self, kind, severity, message) -> None:
        self.notes.append((kind, severity, message))

    def of(self, kind: str) -> list[dict]:
        return [m for m, _, _ in self.messages if m["type"] == kind]


def scenario(path: Path, body, raw: str | None = None):
    """Run `body(document, sent)` on an event loop with a running runner."""
    raw = path.read_bytes().decode() if raw is None else raw
    runner = Runner(HeadlessBackend(manual=True), parse(raw.replace("\r\n", "\n")),
                    pacing=Pacing(delay_ms=1))
    runner.start()
    sent = Sent()

    async def main():
        document = Document(path, path.name, runner, sent.send, sent.notify, raw_text=raw)
        await document.start()
        try:
            return await asyncio.wait_for(body(document, sent), WAIT_S)
        finally:
            await document.close()

    try:
        return asyncio.run(main())
    finally:
        runner.stop()
        runner.join(WAIT_S)


async def until(condition, what: str) -> None:
    for _ in range(int(WAIT_S / 0.01)):
        if condition():
            return
        await asyncio.sleep(0.01)
    raise AssertionError(f"timed out waiting for {what}")


def test_a_save_keeps_crlf_line_endings(tmp_path, monkeypatch):
    monkeypatch.setattr(document_module, "SAVE_AFTER_S", 0.01)
    path = tmp_path / "crlf.lrp"
    path.write_bytes(COUNTER.replace("\n", "\r\n").encode())

    async def body(document, sent):
        assert "\r" not in document.text
        document.edit("p1", 1, document.text.replace("[5]", "[7]"), document.text_version)
        await until(lambda: sent.of("saved"), "a save")
        assert sent.of("saved")[-1]["ok"]

    scenario(path, body)
    data = path.read_bytes()
    assert b"[7]" in data and data.count(b"\r\n") == COUNTER.count("\n")
    assert b"\n" not in data.replace(b"\r\n", b"")
    assert [p.name for p in tmp_path.iterdir()] == ["crlf.lrp"]  # no temporary left


def test_disk_and_page_both_changed_keep_the_disk_and_copy_the_page(tmp_path, monkeypatch):
    monkeypatch.setattr(document_module, "SAVE_AFTER_S", 60.0)  # the page's edit stays unsaved
    path = tmp_path / "both.lrp"
    path.write_text(COUNTER)
    page_text = COUNTER.replace("[5]", "[8]")
    disk_text = COUNTER.replace("[5]", "[9]")

    async def body(document, sent):
        document.edit("p1", 1, page_text, document.text_version)
        path.write_text(disk_text)
        await document.disk_changed()
        return document

    document = scenario(path, body)
    assert path.read_text() == disk_text and document.text == disk_text
    copies = sorted(tmp_path.glob("both.lrp.conflict-*.lrp"))
    assert len(copies) == 1 and copies[0].read_text() == page_text


def test_an_edit_on_top_of_a_disk_change_is_stale(tmp_path):
    path = tmp_path / "stale.lrp"
    path.write_text(COUNTER)

    async def body(document, sent):
        version = document.text_version
        document.edit("p1", 1, COUNTER.replace("[5]", "[1]"), version)
        document.edit("p1", 2, COUNTER.replace("[5]", "[2]"), version)  # own: not stale
        path.write_text(COUNTER.replace("[5]", "[3]"))
        await document.disk_changed()
        with pytest.raises(Stale):
            document.edit("p1", 3, COUNTER.replace("[5]", "[4]"), version + 2)
        document.edit("p1", 4, COUNTER.replace("[5]", "[4]"), document.text_version)

    scenario(path, body)


def test_a_file_that_cannot_be_written_is_reported_and_the_text_kept(tmp_path, monkeypatch):
    from lrp.ui import files

    monkeypatch.setattr(document_module, "SAVE_AFTER_S", 0.01)
    folder = tmp_path / "locked"
    folder.mkdir()
    path = folder / "locked.lrp"
    path.write_text(COUNTER)
    folder.chmod(0o500)
    if os.geteuid() == 0:  # root writes read-only folders anyway: refuse as the kernel would
        def refuse(*args, **kwargs):
            raise PermissionError(13, "Permission denied")

        monkeypatch.setattr(files.tempfile, "mkstemp", refuse)
    try:
        async def body(document, sent):
            document.edit("p1", 1, COUNTER.replace("[5]", "[6]"), document.text_version)
            await until(lambda: sent.of("saved"), "a save attempt")
            assert not sent.of("saved")[-1]["ok"]
            assert sent.of("saved")[-1]["error"] == "permission denied"
            assert sent.notes[-1][0] == "write-failed"
            return document.text

        assert "[6]" in scenario(path, body)
    finally:
        folder.chmod(0o700)
    assert path.read_text() == COUNTER


def test_a_save_to_a_full_disk_is_reported(tmp_path, monkeypatch):
    from lrp.ui import files

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(document_module, "SAVE_AFTER_S", 0.01)
    monkeypatch.setattr(files.os, "write", full)
    path = tmp_path / "full.lrp"
    path.write_text(COUNTER)

    async def body(document, sent):
        document.edit("p1", 1, COUNTER.replace("[5]", "[6]"), document.text_version)
        await until(lambda: sent.of("saved"), "a save attempt")
        return sent.of("saved")[-1]

    saved = scenario(path, body)
    assert not saved["ok"] and saved["error"] == "no space left on the device"
    assert path.read_text() == COUNTER
    assert [p.name for p in tmp_path.iterdir()] == ["full.lrp"]


def replies(sent: Sent) -> list[dict]:
    return [c for c in sent.of("check") if c["in_reply_to"] is not None]


def test_edits_are_read_incrementally_and_run_what_a_full_parse_gives(tmp_path, monkeypatch):
    """After the first text, an edit is re-read from the last text that parsed (a syntax
    error in between changes nothing of that), and the running program is the one a full
    parse of the text gives, positions included."""
    path = tmp_path / "counter.lrp"
    path.write_text(COUNTER)
    full_parses: list[str] = []
    real_parse = document_module.parse

    def counting_parse(text, filename="<program>"):
        full_parses.append(text)
        return real_parse(text, filename)

    monkeypatch.setattr(document_module, "parse", counting_parse)
    texts = [COUNTER.replace("(state other)", "(state other2)"),
             COUNTER.replace("(state other)", "(state other2"),  # a syntax error
             COUNTER.replace("(state other)", "(state other2)\n  (state third)")]

    async def body(document, sent):
        for seq, text in enumerate(texts, 1):
            document.edit("p1", seq, text, document.text_version)
            await until(lambda n=seq: len(replies(sent)) == n, f"the check of edit {seq}")
        await until(lambda: document.runner.view().run.program.source == texts[-1],
                    "the last program running")
        return [c["ok"] for c in replies(sent)], document.runner.view().run.program

    oks, running = scenario(path, body)
    assert oks == [True, False, True]
    assert full_parses == [COUNTER]  # the text at the start; every edit was re-read
    whole = parse(texts[-1], path.name)
    assert running == whole
    spans = [(s.name, s.span) for s in whole.machines[0].states]
    assert [(s.name, s.span) for s in running.machines[0].states] == spans


def test_a_save_on_disk_whose_change_watchfiles_drops_is_still_taken(tmp_path, monkeypatch):
    """watchfiles clears its pending changes when its wait times out, so a save recorded
    just then is lost (under load it happens): here the filter drops every change on
    purpose, so only the check at each time-out can see the save."""
    real_awatch = document_module.watchfiles.awatch

    def dropping_everything(*paths, **options):
        return real_awatch(*paths, **{**options, "watch_filter": lambda change, path: False})

    monkeypatch.setattr(document_module.watchfiles, "awatch", dropping_everything)
    path = tmp_path / "counter.lrp"
    path.write_text(COUNTER)
    saved = COUNTER.replace("(state other)", "(state saved)").replace("-> other", "-> saved")

    async def body(document, sent):
        temporary = tmp_path / ".counter.lrp.tmp"  # as editors save: write, then rename
        temporary.write_text(saved)
        os.replace(temporary, path)
        await until(lambda: document.text == saved, "the save on disk taken")
        return [m["origin"] for m in sent.of("text")]

    assert scenario(path, body) == ["disk"]


def kinds(sent: Sent, start: int) -> list[str]:
    """The answers sent from message `start` on, in order (a `check` twice: to its author,
    and to every other page)."""
    return [m["type"] for m, _, _ in sent.messages[start:]
            if m["type"] in ("check", "update", "program")]


def test_a_text_goes_to_the_run_before_it_is_checked(tmp_path):
    """A text that parses is handed to the run first: its update and program go out, then
    its check, to its author and to every other page."""
    path = tmp_path / "counter.lrp"
    path.write_text(COUNTER)

    async def body(document, sent):
        start = len(sent.messages)
        document.edit("p1", 1, COUNTER.replace("(state other)", "(state other2)"),
                      document.text_version)
        await until(lambda: len(replies(sent)) == 1, "the check")
        return kinds(sent, start), replies(sent)[0]

    order, check = scenario(path, body)
    assert order == ["update", "program", "check", "check"]
    assert check["ok"] and check["applied"] and check["in_reply_to"] == 1


def test_a_check_does_not_wait_for_a_run_busy_in_a_long_step(tmp_path):
    """While a block sleeps (1 s), the run takes an update only after that step: the check
    of the text comes first (after CHECK_WAIT_S, 50 ms), then the update and program."""
    path = tmp_path / "slow.lrp"
    slow = COUNTER.replace("count = count + 1]",
                           "count = count + 1; import time; time.sleep(1)]")
    path.write_text(slow)

    async def body(document, sent):
        await asyncio.sleep(0.1)  # the run is in a step now, most likely asleep
        start = len(sent.messages)
        document.edit("p1", 1, slow.replace("(state other)", "(state other2)"),
                      document.text_version)
        await until(lambda: len(replies(sent)) == 1, "the check")
        await until(lambda: sent.of("program"), "the program")
        return kinds(sent, start)

    assert scenario(path, body) == ["check", "check", "update", "program"]


def test_every_edit_is_answered_in_order_when_edits_come_faster_than_the_run(tmp_path):
    """Edits handed to the run one after the other, and a syntax error among them: each
    edit gets its check, in the order of the texts, and the newest text's check is the one
    a page that opens now gets."""
    path = tmp_path / "counter.lrp"
    path.write_text(COUNTER)
    texts = [COUNTER.replace("(state other)", "(state other2)"),
             COUNTER.replace("(state other)", "(state other3)"),
             COUNTER.replace("(state other)", "(state other4"),  # a syntax error
             COUNTER.replace("(state other)", "(state other5)")]

    async def body(document, sent):
        for seq, text in enumerate(texts, 1):
            document.edit("p1", seq, text, document.text_version)
        await until(lambda: len(replies(sent)) == len(texts), "every check")
        return replies(sent), document.check, document.text_version

    checks, newest, version = scenario(path, body)
    assert [c["in_reply_to"] for c in checks] == [1, 2, 3, 4]
    assert [c["ok"] for c in checks] == [True, True, False, True]
    assert newest["text_version"] == version and newest["ok"]


class BusyRun:
    """A run in a step that does not end while the test looks: it never takes an update."""

    has_program = True

    def __init__(self) -> None:
        self.taken: list[Future] = []

    def update(self, program) -> Future:
        self.taken.append(Future())
        return self.taken[-1]

    def view(self) -> SimpleNamespace:
        return SimpleNamespace(run=None)  # nothing runs yet


def test_a_closed_document_answers_nothing_the_run_had_not_taken(tmp_path, monkeypatch):
    """Closing cancels the timer that would answer a text the run had not taken yet
    (CHECK_WAIT_S), and the run taking it afterwards sends no update either."""
    monkeypatch.setattr(document_module, "CHECK_WAIT_S", 0.05)
    monkeypatch.setattr(document_module, "SAVE_AFTER_S", 60.0)
    path = tmp_path / "counter.lrp"
    path.write_text(COUNTER)
    run, sent = BusyRun(), Sent()

    async def main():
        document = Document(path, path.name, run, sent.send, sent.notify, raw_text=COUNTER)
        await document.start()
        document.edit("p1", 1, COUNTER.replace("[5]", "[6]"), document.text_version)
        assert len(run.taken) == 1 and not replies(sent)
        await document.close()
        await asyncio.sleep(0.2)  # the cancelled timer was due after 0.05 s
        run.taken[0].set_result(UpdateResult(applied=True))  # too late to tell anyone
        await asyncio.sleep(0.1)
        return document

    document = asyncio.run(main())
    assert replies(sent) == [] and sent.of("update") == []
    assert path.read_text() == COUNTER.replace("[5]", "[6]")  # the close saved the text
    assert document.text_version == 2
