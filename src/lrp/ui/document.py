"""The program text shared by every page and the file on disk: versions, edits, checks,
saving shortly after each change, picking up changes made on disk, and conflicts.

Runs on the server's event loop. Each accepted text gets the next `text_version`; a text
that parses is handed to the runner as a live update (the last good program keeps running
otherwise). A text that imports modules is linked with them (`lrp.language.modules`), and
every imported file is watched too: saving a module is a live update of the whole program,
while the pages keep editing FILE itself. Saves are atomic (`lrp.ui.files`), so nothing is
lost: when the disk and a page both changed, the disk version stays in FILE and the page's
text goes beside it.
"""

from __future__ import annotations

import asyncio
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from pathlib import Path
from typing import Any

import watchfiles

from ..language import LRPSyntaxError, Program, parse
from ..language.check import check
from ..language.errors import Diagnostic
from ..language.incremental import reparse
from ..language.modules import link
from ..runtime.records import UpdateResult
from ..runtime.runner import Runner
from .files import (
    SaveError,
    Stamp,
    atomic_write,
    conflict_path,
    file_stamp,
    newline_of,
    to_editor,
)
from .protocol import Encoded, ProgramEncoder, diagnostic_json, update_message

SAVE_AFTER_S = 0.3  # after the last change...
SAVE_WITHIN_S = 1.0  # ...but never later than this after the first unsaved one
#: The longest (s) a text's `check` waits for the run to take its update (a step may be
#: long: a block that sleeps, or one that never returns).
CHECK_WAIT_S = 0.05
#: (message, to: only this page, exclude: every page but this one); None: every page.
Send = Callable[[dict[str, Any], str | None, str | None], None]
Notify = Callable[[str, str, str], None]  # (kind, severity, message)


class Stale(Exception):
    """An edit based on a text someone else has replaced since."""


class Document:
    """FILE's text as the pages and the run see it."""

    def __init__(self, path: Path, shown_name: str, runner: Runner, send: Send,
                 notify: Notify, *, raw_text: str) -> None:
        self.path = path
        self.shown_name = shown_name
        self.runner = runner
        self._send = send
        self._notify = notify
        self.newline = newline_of(raw_text)
        self.text = to_editor(raw_text)
        self.disk_text: str | None = self.text  # what FILE holds, as far as we know
        self.text_version = 1
        self._authors: deque[tuple[int, str | None]] = deque(maxlen=1000)
        self._check: dict[str, Any] = {}  # the newest text's `check` sent (see `check`)
        self._check_version = 0
        #: Texts handed to the run whose `check` is still to come, by text version: (the
        #: program, the edit's seq, its author).
        self._unchecked: dict[int, tuple[Program, int | None, str | None]] = {}
        self.program_version_sent = 0
        self.last_update: dict[str, Any] | None = None
        self.last_save: dict[str, Any] | None = None
        self._save_handle: asyncio.TimerHandle | None = None
        self._saving: asyncio.Task[None] | None = None
        self._tasks: set[asyncio.Task[Any]] = set()
        self._stop_watch = asyncio.Event()
        self._rewatch = asyncio.Event()  # set to restart the watch (closing, new folders)
        self.modules: set[Path] = set()  # the files FILE's text imports, resolved
        self._writing: str | None = None  # the text a save is writing now
        self._started_with_program = runner.has_program
        self._unsaved_since = 0.0
        self._parsed: Program | None = None  # the last text that parsed, before linking
        self._program_json = ProgramEncoder()  # each version's `program`, encoded once
        #: The timers that answer a text the run has not taken yet (CHECK_WAIT_S), by text
        #: version: cancelled when the run takes it, and all of them on `close`.
        self._late: dict[int, asyncio.TimerHandle] = {}
        self._closed = False

    # -- texts --------------------------------------------------------------------------

    async def start(self) -> None:
        """Check the text FILE held at the start (and hand it to the run unless the run
        already started with it); start watching FILE."""
        self._apply(self.text, None, None, run=not self._started_with_program)
        # stamped now: a save from here on is seen even before the watch is in place
        self._spawn(self._watch(self._stamps()))

    def edit(self, client: str, seq: int, text: str, base_version: int) -> None:
        """A page's new text (Stale if another writer replaced the text after
        `base_version`)."""
        if base_version > self.text_version:
            raise Stale(f"base_version {base_version} is newer than the text "
                        f"({self.text_version})")
        others = [who for version, who in self._authors if version > base_version
                  and who != client]
        if others or base_version < self._oldest_known_version() - 1:
            raise Stale(f"the text changed since version {base_version} (now "
                        f"{self.text_version}, by another page or on disk)")
        if text == self.text:
            self._send(dict(self.check, in_reply_to=seq), client, None)
            return
        self._accept(text, client)
        self._send({"type": "text", "text": text, "text_version": self.text_version,
                    "origin": "page", "client_id": client}, None, client)
        self._apply(text, seq, client)
        self._schedule_save()

    def _oldest_known_version(self) -> int:
        return self._authors[0][0] if self._authors else self.text_version

    def _accept(self, text: str, author: str | None) -> None:
        self.text = text
        self.text_version += 1
        self._authors.append((self.text_version, author))

    @property
    def check(self) -> dict[str, Any]:
        """The `check` of the newest text (any check still to come is made now)."""
        self._finish_checks()
        return self._check

    def _apply(self, text: str, seq: int | None, author: str | None,
               run: bool = True) -> None:
        """Read `text`; when it parses, hand it to the run. Answered by a `check` (to the
        author, with `in_reply_to`, and to everyone else without): at once when the text
        does not parse (or is not run); otherwise once the run has taken the update, after
        its `update` and `program` (or after CHECK_WAIT_S, when the run is busy in a long
        step): the semantic check of a 300-state program takes about 1 ms, which the
        keystroke's diagram no longer waits for."""
        program: Program | None = None
        diagnostics: list[dict[str, Any]] = []
        try:
            program = link(self._read(text))  # its modules, if it imports any
        except LRPSyntaxError as error:
            diagnostics = [self._diagnostic(error.diagnostic)]
        except RecursionError:
            diagnostics = [{"line": 1, "column": 1, "end_line": 1, "end_column": 2,
                            "severity": "error", "code": "syntax-error",
                            "message": "the program nests too deeply to be parsed"}]
        else:
            self._watch_modules(program)
        version = self.text_version
        if program is not None and run:
            future = self.runner.update(program)
            self._unchecked[version] = (program, seq, author)
            self._when_taken(future, version)
            return
        if program is not None:
            diagnostics = self._diagnostics_of(program)
        self._finish_checks()  # those of older texts first: checks go out in order
        self._send_check(version, program is not None, diagnostics, seq, author)

    def _diagnostics_of(self, program: Program) -> list[dict[str, Any]]:
        return [self._diagnostic(d) for d in check(program)]

    def _finish_checks(self, upto: int | None = None) -> None:
        """Check and answer the texts handed to the run whose `check` is still to come
        (those up to text version `upto`; all by default), oldest first."""
        while self._unchecked:
            version = min(self._unchecked)
            if upto is not None and version > upto:
                return
            program, seq, author = self._unchecked.pop(version)
            self._send_check(version, True, self._diagnostics_of(program), seq, author)

    def _send_check(self, version: int, ok: bool, diagnostics: list[dict[str, Any]],
                    seq: int | None, author: str | None) -> None:
        message = {"type": "check", "text_version": version, "in_reply_to": None,
                   "ok": ok, "applied": ok, "diagnostics": diagnostics}
        if author is not None:
            self._send(dict(message, in_reply_to=seq), author, None)
        if version >= self._check_version:  # never an older text's over a newer one's
            self._check_version = version
            self._check = message
            self._send(message, None, author)

    def _read(self, text: str) -> Program:
        """`text` parsed: re-read incrementally from the last text that parsed (a keystroke
        in a 300-state program re-reads one item, not 300), whole when that one imports
        modules (its spans then span several files)."""
        base = self._parsed
        if base is None or base.imports:
            program = parse(text, self.shown_name)
        else:
            program = reparse(base, text)
        self._parsed = program
        return program

    def _diagnostic(self, diagnostic: Diagnostic) -> dict[str, Any]:
        """A diagnostic for the page, which shows FILE: one inside an imported module is
        shown on FILE's first line, naming the module's file and place."""
        shown = diagnostic_json(diagnostic)
        if diagnostic.filename != self.shown_name:
            shown.update(line=1, column=1, end_line=1, end_column=2,
                         message=f"in {diagnostic.headline()}")
        return shown

    def _watch_modules(self, program: Program) -> None:
        modules = {Path(m.filename).resolve() for m in program.modules}
        if modules == self.modules:
            return
        folders = {m.parent for m in self.modules}
        self.modules = modules
        if {m.parent for m in modules} - folders - {self.path.resolve().parent}:
            self._rewatch.set()  # a module in a folder not watched yet

    def _when_taken(self, future: Future[UpdateResult], text_version: int) -> None:
        """Answer the text of `text_version` once the run took it (`_updated`): the runner's
        thread hands its future to the loop in one wake-up (awaiting it in a task took the
        loop three more turns), and a timer sends the check first when the run is busy in
        a long step (CHECK_WAIT_S)."""
        loop = asyncio.get_running_loop()
        earlier = self._late.pop(text_version, None)  # the same text again (a module changed)
        if earlier is not None:
            earlier.cancel()  # its check is this one's now (`_unchecked`)
        self._late[text_version] = loop.call_later(CHECK_WAIT_S, self._answer_late,
                                                   text_version)

        def taken(done: Future[UpdateResult]) -> None:  # on the runner's thread, mostly
            try:
                loop.call_soon_threadsafe(self._updated, done, text_version)
            except RuntimeError:  # the loop has closed: no page to tell
                pass

        future.add_done_callback(taken)

    def _answer_late(self, text_version: int) -> None:
        """The run is busy in a long step: the `check` of `text_version` goes out first."""
        self._late.pop(text_version, None)
        self._finish_checks(text_version)

    def _updated(self, done: Future[UpdateResult], text_version: int) -> None:
        """The run took the text of `text_version`: its `update`, the `program`, then (once
        the pages' senders have sent those) its `check`. Nothing once the document closed."""
        late = self._late.pop(text_version, None)
        if late is not None:
            late.cancel()
        if self._closed:
            return
        try:
            result = done.result()
        except RuntimeError:  # the run has ended
            self._finish_checks(text_version)
            return
        view = self.runner.view().run
        program_version = view.program_version if view is not None else 0
        self.last_update = update_message(result, program_version, text_version)
        self._send(self.last_update, None, None)
        self.send_program()
        # The pages' senders were woken by those two messages (their turns are queued
        # first): they send before the check runs, about 1 ms for 300 states, which the
        # diagram would wait for otherwise.
        asyncio.get_running_loop().call_soon(self._finish_checks, text_version)

    def send_program(self) -> None:
        """Send `program` to every page when the running program changed."""
        view = self.runner.view().run
        if view is not None and view.program_version != self.program_version_sent:
            self.program_version_sent = view.program_version
            self._send(self._program_json.message(view.program, view.program_version), None,
                       None)

    def program(self) -> Encoded | None:
        """The `program` message of the running program (None before one runs)."""
        view = self.runner.view().run
        if view is None:
            return None
        return self._program_json.message(view.program, view.program_version)

    # -- saving ---------------------------------------------------------------------------

    def _schedule_save(self) -> None:
        loop = asyncio.get_running_loop()
        now = loop.time()
        if self._save_handle is not None and not self._save_handle.cancelled():
            if now - self._unsaved_since >= SAVE_WITHIN_S - SAVE_AFTER_S:
                return  # typing goes on: let the pending save happen
            self._save_handle.cancel()
        else:
            self._unsaved_since = now
        self._save_handle = loop.call_later(SAVE_AFTER_S, self._save_due)

    def _save_due(self) -> None:
        self._save_handle = None
        self._spawn(self.save())

    async def save(self) -> bool:
        """Write the text to FILE if it differs from what FILE holds; True if FILE holds
        the text afterwards."""
        while self._saving is not None and not self._saving.done():
            await asyncio.shield(self._saving)
        if self.text == self.disk_text:
            return True
        task = asyncio.ensure_future(self._write(self.text, self.text_version))
        self._saving = task
        await task
        return self.text == self.disk_text

    async def _write(self, text: str, version: int) -> None:
        self._writing = text
        try:
            await asyncio.to_thread(atomic_write, self.path, text, self.newline)
        except SaveError as error:
            self.last_save = {"type": "saved", "text_version": version, "ok": False,
                              "path": self.shown_name, "error": str(error),
                              "conflict_file": None}
            self._notify("write-failed", "error", f"cannot save {self.shown_name}: {error}; "
                         "the text stays in the page")
        else:
            self.disk_text = text
            self.last_save = {"type": "saved", "text_version": version, "ok": True,
                              "path": self.shown_name, "error": None, "conflict_file": None}
        finally:
            self._writing = None
        self._send(self.last_save, None, None)

    async def close(self) -> bool:
        """Stop watching and save what is unsaved; True if FILE holds the text."""
        self._stop_watch.set()
        self._rewatch.set()
        if self._save_handle is not None:
            self._save_handle.cancel()
        self._closed = True
        for late in self._late.values():  # no answer goes out after the document closed
            late.cancel()
        self._late.clear()
        saved = await self.save()
        for task in list(self._tasks):
            task.cancel()
        return saved

    # -- the file on disk ---------------------------------------------------------------

    def _stamps(self) -> dict[Path, Stamp]:
        return {path: file_stamp(path) for path in (self.path.resolve(), *self.modules)}

    async def _watch(self, stamps: dict[Path, Stamp]) -> None:
        """Watch FILE and every module its text imports (restarted when a module in another
        folder is imported).

        watchfiles drops a change recorded just as its wait times out (it reads the number
        of pending changes, then clears them under a second lock) or as the watch restarts:
        so every time-out also compares the files' identity, modification time and size
        with those last seen, as `lrp run --watch` does."""
        target = self.path.resolve()

        def matches(change: watchfiles.Change, path: str) -> bool:
            resolved = Path(path).resolve()
            return resolved == target or resolved in self.modules

        try:
            while not self._stop_watch.is_set():
                self._rewatch.clear()
                folders = sorted({target.parent, *(m.parent for m in self.modules)})
                async for changes in watchfiles.awatch(
                    *folders, watch_filter=matches, stop_event=self._rewatch,
                    step=50, recursive=False, rust_timeout=500, yield_on_timeout=True,
                ):
                    changed = {Path(path).resolve() for _, path in changes}
                    seen = self._stamps()
                    if not changes:  # a time-out: what changed without being yielded
                        changed = {path for path, stamp in seen.items()
                                   if path in stamps and stamps[path] != stamp}
                    # a path yielded is read now; any other keeps its stamp until it is read
                    stamps = {path: stamp if path in changed or path not in stamps
                              else stamps[path] for path, stamp in seen.items()}
                    if target in changed:
                        await self.disk_changed()
                    if changed & self.modules:
                        self.module_changed(sorted(changed & self.modules))
        except Exception as error:  # the watch failing must not take the server down
            self._notify("disk-change", "warning",
                         f"watching {self.shown_name} stopped: {error}")

    def module_changed(self, modules: list[Path]) -> None:
        """A module FILE imports changed on disk: the text, linked again with the modules
        as they are now, is a live update of the whole program."""
        names = ", ".join(str(m) for m in modules)
        self._notify("disk-change", "info", f"{names} changed on disk: applied to "
                     f"{self.shown_name}'s program")
        self._apply(self.text, None, None)

    async def disk_changed(self) -> None:
        """FILE changed on disk: take its text (keeping the page's as a conflict copy
        when the page had unsaved changes)."""
        try:
            raw = await asyncio.to_thread(self.path.read_bytes)
            disk = to_editor(raw.decode("utf-8-sig"))
        except (OSError, UnicodeDecodeError):
            return  # gone or half-written: the next change tells more
        if disk in (self.disk_text, self._writing) or not disk.strip():
            return  # our own save, or an editor that truncates before writing
        conflict: str | None = None
        if self.text != self.disk_text and self.text != disk:
            copy = conflict_path(self.path, time.time())
            try:
                await asyncio.to_thread(atomic_write, copy, self.text, self.newline)
                conflict = str(copy)
            except SaveError as error:
                self._notify("conflict", "error", f"{self.shown_name} changed on disk and in "
                             f"the page; the page's text could not be kept: {error}")
        self.disk_text = disk
        self.newline = newline_of(raw.decode("utf-8-sig", "replace"))
        self._accept(disk, None)
        self._send({"type": "text", "text": disk, "text_version": self.text_version,
                    "origin": "disk", "client_id": None}, None, None)
        if conflict is not None:
            self.last_save = {"type": "saved", "text_version": self.text_version, "ok": True,
                              "path": self.shown_name, "error": None,
                              "conflict_file": conflict}
            self._send(self.last_save, None, None)
            self._notify("conflict", "warning", f"{self.shown_name} changed on disk while the "
                         f"page had unsaved edits: the disk version is kept, the page's text "
                         f"is saved as {conflict}")
        else:
            self._notify("disk-change", "info", f"{self.shown_name} changed on disk: applied")
        self._apply(disk, None, None)

    def _spawn(self, coroutine: Any) -> None:
        task = asyncio.ensure_future(coroutine)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
