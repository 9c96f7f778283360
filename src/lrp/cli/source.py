"""Reading the files the command line is given, with one clear line for every way that fails.

Every command reads its inputs through `read_text`; an `InputError` becomes that line on
stderr and exit status 2 (`read_or_exit`), never a traceback.
"""

from __future__ import annotations

import errno
import os
import stat
import sys
from pathlib import Path
from typing import NoReturn


class InputError(Exception):
    """A file that cannot be used; ``str()`` is the line shown to the user."""

    def __init__(self, path: str | Path, problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"error: cannot read '{self.path}': {problem}")


def read_text(path: str | Path) -> str:
    """The text of a regular UTF-8 file (a leading byte-order mark is dropped).

    Refuses directories and special files (a FIFO would wait for input), so that nothing a
    command is given can make it block.
    """
    try:
        info = os.stat(path)
        if stat.S_ISDIR(info.st_mode):
            raise InputError(path, "it is a directory, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise InputError(path, "not a regular file")
        data = Path(path).read_bytes()
    except OSError as error:
        raise InputError(path, _describe(error)) from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
        byte = data[error.start]
        raise InputError(
            path, f"not UTF-8 text (byte 0x{byte:02x} at line {line}, column {column})"
        ) from None


def _describe(error: OSError) -> str:
    if error.errno == errno.ENOENT:
        return "no such file"
    if error.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if error.errno == errno.EISDIR:
        return "it is a directory, not a file"
    return (error.strerror or type(error).__name__).lower()


def fail(message: str, status: int) -> NoReturn:
    """One message on stderr, then exit with `status` (no traceback)."""
    print(message, file=sys.stderr, flush=True)
    raise SystemExit(status)


def read_or_exit(path: str) -> str:
    """`read_text`, or its one-line problem on stderr and exit status 2."""
    try:
        return read_text(path)
    except InputError as error:
        fail(str(error), 2)
