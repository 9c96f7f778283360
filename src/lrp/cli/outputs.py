"""Where a command will write, checked before anything runs, so that no output destroys an
input and no run ends in "cannot write" after it is over.

`check_outputs` refuses (a click usage error: one line, status 2) an output path that is
empty, a directory, in a missing or unwritable folder, of an unsupported format, or that is
one of the run's inputs (the program, the world file) or another output of the same run.
"Is" compares resolved paths and inodes, so symbolic and hard links are caught too.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import click

from .guard import describe_os_error
from .outfile import same_file


@dataclass(frozen=True, slots=True)
class Output:
    """An output option and its value; `formats`: the accepted extensions (None: any)."""

    option: str
    value: str
    formats: Sequence[str] | None = None


@dataclass(frozen=True, slots=True)
class Input:
    """A file the run reads, e.g. ``the program 'robot.lrp'``."""

    what: str
    value: str


def check_outputs(outputs: Iterable[Output], inputs: Iterable[Input]) -> None:
    """Raise `click.BadParameter` for the first output that cannot or must not be written."""
    inputs = list(inputs)
    seen: list[Output] = []
    for output in outputs:
        problem = (_shape_problem(output) or _clash(output, inputs, seen)
                   or _folder_problem(output.value))
        if problem is not None:
            raise click.BadParameter(problem, param_hint=f"'{output.option}'")
        seen.append(output)


def output_problem(output: Output) -> str | None:
    """Why `output.value` cannot be written as this output (inputs aside), or None."""
    return _shape_problem(output) or _folder_problem(output.value)


def _shape_problem(output: Output) -> str | None:
    value = output.value
    if not value.strip():
        return "the path is empty: give a file name"
    if value.endswith(os.sep) or Path(value).is_dir():
        return f"'{value}' is a directory: give a file name in it"
    if output.formats is not None:
        return _format_problem(value, output.formats)
    return None


def _folder_problem(value: str) -> str | None:
    path = Path(value)
    folder = path.parent
    if not folder.exists():
        return f"cannot write '{value}': there is no folder '{folder}'"
    if not folder.is_dir():
        return f"cannot write '{value}': '{folder}' is not a folder"
    return _probe(path)


def _format_problem(value: str, formats: Sequence[str]) -> str | None:
    suffix = Path(value).suffix.lower().lstrip(".")
    shown = ", ".join(sorted(formats))
    if not suffix:
        return f"'{value}' has no extension, so its format is unknown: use one of {shown}"
    if suffix not in formats:
        return f"'{value}': unsupported format '.{suffix}': use one of {shown}"
    return None


def _probe(path: Path) -> str | None:
    """Try to write `path` without changing it: open an existing regular file for appending
    (writing nothing), or create a new one and remove it again. Devices and FIFOs are left
    alone (opening a FIFO could block); their write errors are handled when they happen."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        info = None
    except OSError as error:
        return f"cannot write '{path}': {describe_os_error(error)}"
    try:
        if info is None:
            descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            os.close(descriptor)
            os.unlink(path)
        elif stat.S_ISREG(info.st_mode):
            os.close(os.open(path, os.O_WRONLY | os.O_APPEND))
    except OSError as error:
        return f"cannot write '{path}': {describe_os_error(error)}"
    return None


def _clash(output: Output, inputs: Sequence[Input], earlier: Sequence[Output]) -> str | None:
    for source in inputs:
        if same_file(output.value, source.value):
            return (f"'{output.value}' is {source.what} '{source.value}': writing it would "
                    "destroy it; give another file")
    for other in earlier:
        if same_file(output.value, other.value):
            return (f"'{output.value}' is also the file of {other.option} "
                    f"'{other.value}': give each output its own file")
    return None
