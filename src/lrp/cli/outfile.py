"""Writing a user's output file atomically: a temporary file in the same folder, fsync,
rename. A reader never sees half a file, and a failure leaves the old file as it was."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name one file (resolved paths, or the same inode)."""
    try:
        if Path(a).resolve() == Path(b).resolve():
            return True
        return os.path.samefile(a, b)
    except (OSError, RuntimeError):  # RuntimeError: a symbolic link loop
        return False


def output_problem(path: str) -> str | None:
    """Why `path` cannot be written, checked before any work; None if it looks writable."""
    if not path:
        return "the output path is empty"
    target = Path(path)
    if target.is_dir():
        return f"'{path}' is a directory"
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        return f"folder '{folder}' does not exist"
    if not os.access(folder, os.W_OK):
        return f"folder '{folder}' is not writable"
    return None


def write_atomically(path: str | Path, data: bytes) -> None:
    """Replace `path` with `data`, never leaving a partial file (raises OSError)."""
    target = Path(path)
    handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent or ".")
    try:
        os.chmod(temporary, _mode_for(target))
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, target)
    except BaseException:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise


def replace_atomically(path: str | Path, write: Callable[[Path], object]) -> None:
    """Like `write_atomically`, for a writer that needs a path (matplotlib's ``savefig``):
    `write(temporary)` next to `path`, keeping its extension, then fsync and rename."""
    target = Path(path)
    handle, name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix,
                                    dir=target.parent or ".")
    os.close(handle)
    temporary = Path(name)
    try:
        os.chmod(temporary, _mode_for(target))
        write(temporary)
        descriptor = os.open(temporary, os.O_RDONLY)
        try:
            os.fsync(descriptor)
        finally:
            os.close(descriptor)
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def _mode_for(target: Path) -> int:
    """The replaced file's permissions, or what a plain ``open`` would give a new one."""
    try:
        return os.stat(target).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask
