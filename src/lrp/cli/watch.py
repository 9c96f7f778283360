"""``lrp run --watch``: a background thread that notices saves of the program file and of
the modules it imports.

The thread only reads the file and puts its text on a queue; between two steps the run
hands each one to `Runner.update` (`lrp.cli.runner`), the way `lrp edit` applies a page's
edit, and the runner applies it before the next step, on its own thread: the interpreter
and the robot are only ever touched by one thread, and there is one run loop.

watchfiles can drop a change: when its wait times out (every `WAKE_MS` without changes) it
reads the number of pending changes and then, under a second lock, clears them, so a change
recorded between the two is lost. So every time-out also compares the files' identity,
modification time and size with those last read, and reads them again if they differ.
"""

from __future__ import annotations

import queue
import threading
from dataclasses import dataclass
from pathlib import Path

import watchfiles

from ..language import LRPSyntaxError, Program, parse
from ..language.modules import link
from ..ui.files import Stamp, file_stamp
from .source import InputError, read_text

#: How often (ms) the watching thread wakes up without changes, to notice `close()`.
WAKE_MS = 200


@dataclass(frozen=True, slots=True)
class Edit:
    """A new version of the program text (with `program`, linked with its modules, when it
    imports any), or `problem`: why it could not be read or linked."""

    text: str | None
    problem: str | None = None
    program: Program | None = None


class FileWatcher:
    """Watches one file (through its directory, so editors that save by renaming work) and
    puts an `Edit` on `edits` whenever its text changes."""

    def __init__(self, path: str, last_text: str, modules: list[str] | None = None) -> None:
        self.path = path
        self.edits: queue.Queue[Edit] = queue.Queue()
        self._target = Path(path).resolve()
        self._modules = {Path(m).resolve() for m in modules or []}
        self._linked = bool(modules)
        self._last = last_text
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._read_stamps: dict[Path, Stamp] = {}
        self._thread = threading.Thread(target=self._watch, name="lrp-watch", daemon=True)

    def start(self, ready_timeout_s: float = 5.0) -> bool:
        """Start watching; returns once the watch is in place (False if that timed out)."""
        self._thread.start()
        return self._ready.wait(ready_timeout_s)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2 * WAKE_MS / 1000 + 1)

    def _matches(self, change: watchfiles.Change, path: str) -> bool:
        resolved = Path(path).resolve()
        return resolved == self._target or resolved in self._modules

    def _watch(self) -> None:
        folders = sorted({self._target.parent, *(m.parent for m in self._modules)})
        watching = watchfiles.watch(
            *folders, watch_filter=self._matches, stop_event=self._stop,
            step=50, rust_timeout=WAKE_MS, yield_on_timeout=True, recursive=False,
            raise_interrupt=False,
        )
        try:
            for changes in watching:
                if not self._ready.is_set():
                    self._ready.set()
                    self._reload()  # a save between the first read and the watch
                elif changes:
                    module = any(Path(p).resolve() in self._modules for _, p in changes)
                    self._reload(module)
                elif unread := self._unread():  # a change watchfiles dropped
                    self._reload(any(path in self._modules for path in unread))
        except Exception as error:  # the watch failing must not take the run down
            self.edits.put(Edit(None, f"error: watching '{self.path}' stopped: {error}"))
        finally:
            self._ready.set()

    def _unread(self) -> list[Path]:
        """The files (the program's, the modules') changed since they were last read."""
        changed = []
        for path in (self._target, *self._modules):
            stamp = file_stamp(path)
            if path not in self._read_stamps:  # a module linked since: from now on
                self._read_stamps[path] = stamp
            elif self._read_stamps[path] != stamp:
                changed.append(path)
        return changed

    def _reload(self, module: bool = False) -> None:
        # Stamped before reading: a save after the stamp shows at the next time-out.
        self._read_stamps = {path: file_stamp(path) for path in (self._target, *self._modules)}
        try:
            text = read_text(self.path)
        except InputError as error:
            self.edits.put(Edit(None, f"{error}; still running the last good program"))
            return
        if not text.strip():
            return  # an editor that truncates before writing: wait for the real save
        if text == self._last and not module:
            return
        self._last = text
        if not (self._linked or "import" in text):
            self.edits.put(Edit(text))
            return
        try:  # a program with modules is linked here, so the update sees all of them
            program = link(parse(text, self.path))
        except LRPSyntaxError as error:
            self.edits.put(Edit(None, f"update not applied: {error.diagnostic.headline()}"))
            return
        except RecursionError:
            self.edits.put(Edit(text))  # the interpreter reports it as it does for any text
            return
        self._linked = bool(program.modules)
        self._modules |= {Path(m.filename).resolve() for m in program.modules}
        self.edits.put(Edit(text, program=program))
