"""The program file on disk: atomic saves keeping its line endings, conflict copies.

The server writes nothing but FILE and its ``FILE.conflict-<time>.lrp`` copies, always by
a temporary file in the same folder, fsync and rename, so a crash in the middle (even
``kill -9``) leaves either the old text or the new one, never a mix.
"""

from __future__ import annotations

import errno
import os
import tempfile
import time
from pathlib import Path

TEMPLATE = """\
; A new LRP program: edit it in the page; every change that parses runs at once.
(var count := [0])
(machine hello
  (state waiting (running [count = count + 1]))
  (state counted)
  (ontime 1000 waiting -> counted t-counted)
  (ontime 1000 counted -> waiting t-again))
(spawn hello waiting)
"""


Stamp = tuple[int, int, int] | None  # a file's inode, modification time (ns) and size


def file_stamp(path: Path) -> Stamp:
    """A file's inode, modification time (ns) and size; None if it cannot be read. A watch
    compares stamps to notice a save that file watching dropped."""
    try:
        status = path.stat()
    except OSError:
        return None
    return (status.st_ino, status.st_mtime_ns, status.st_size)


class SaveError(Exception):
    """A save that failed; ``str()`` is one short reason (``permission denied``)."""


def describe(error: OSError) -> str:
    if error.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if error.errno == errno.ENOSPC:
        return "no space left on the device"
    if error.errno == errno.EROFS:
        return "read-only file system"
    if error.errno == errno.ENOENT:
        return "its folder does not exist"
    return (error.strerror or type(error).__name__).lower()


def newline_of(raw: str) -> str:
    """The line ending a text uses: CRLF when its first line break is one."""
    first = raw.find("\n")
    return "\r\n" if first > 0 and raw[first - 1] == "\r" else "\n"


def to_editor(raw: str) -> str:
    """The text as the editor holds it: LF line breaks, no byte-order mark."""
    return raw.lstrip("\ufeff").replace("\r\n", "\n")


def atomic_write(path: Path, text: str, newline: str = "\n") -> None:
    """Write `text` (LF line breaks, written as `newline`) to `path` atomically."""
    data = (text.replace("\n", newline) if newline != "\n" else text).encode("utf-8")
    folder = path.parent
    try:
        mode = path.stat().st_mode & 0o7777
    except FileNotFoundError:
        mode = 0o644
    except OSError as error:
        raise SaveError(describe(error)) from None
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp",
                                             dir=folder)
    except OSError as error:
        raise SaveError(describe(error)) from None
    try:
        try:
            view = memoryview(data)
            while view:
                written = os.write(handle, view)
                view = view[written:]
            os.fchmod(handle, mode)
            os.fsync(handle)
        finally:
            os.close(handle)
        os.replace(temporary, path)
    except OSError as error:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise SaveError(describe(error)) from None
    try:  # make the rename itself durable
        directory = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(directory)
        finally:
            os.close(directory)
    except OSError:
        pass


def conflict_path(path: Path, now: float | None = None) -> Path:
    """``FILE.conflict-YYYYmmdd-HHMMSS.lrp`` beside FILE (a counter if that exists)."""
    stamp = time.strftime("%Y%m%d-%H%M%S", time.localtime(now))
    candidate = path.with_name(f"{path.name}.conflict-{stamp}.lrp")
    counter = 1
    while candidate.exists():
        counter += 1
        candidate = path.with_name(f"{path.name}.conflict-{stamp}-{counter}.lrp")
    return candidate
