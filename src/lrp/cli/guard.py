"""The outer layer of every ``lrp`` command: how a command ends when something goes wrong.

A usage error is one line on stderr (``error: ... (see 'lrp run --help')``) and status 2;
standard output or standard error that cannot be written (a full disk, ``> /dev/full``, a
closed pipe as in ``lrp check FILE | head``) is one line on stderr (when stderr still works)
and status 2; never a traceback. The group class `LRPGroup` applies this to every command.
"""

from __future__ import annotations

import errno
import os
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

import click

#: Status of a run whose output could not be written, and of usage errors.
OUTPUT_FAILED = 2


def describe_os_error(error: OSError) -> str:
    """``no space left on device``: an OSError as the end of a one-line message."""
    if error.errno == errno.EPIPE:
        return "broken pipe (the reader closed it)"
    return (error.strerror or type(error).__name__).lower()


def say(line: str) -> None:
    """Write one line on stderr, or nothing if stderr itself cannot be written."""
    try:
        print(line, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        silence("stderr")


def silence(name: str) -> None:
    """Point the standard stream `name` at /dev/null, so that the flush at exit neither
    fails nor prints ``Exception ignored ... BrokenPipeError``."""
    stream = getattr(sys, name)
    try:
        descriptor = stream.fileno()
    except (OSError, ValueError, AttributeError):
        return  # not a real file (a test's capture): nothing flushes it at exit
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, descriptor)
    finally:
        os.close(null)


#: The errors a write to a full disk, a closed pipe or a failing device ends in.
WRITE_ERRORS = frozenset({errno.EPIPE, errno.ENOSPC, errno.EIO, errno.EDQUOT, errno.EFBIG})


def output_failed(error: OSError) -> NoReturn:
    """End the command after a write failed with `error` (status 2).

    A stream that cannot be written is pointed at /dev/null first, so that the flush at
    exit neither fails again nor prints ``Exception ignored ... BrokenPipeError``; the one
    line then goes to stderr, if stderr still works.
    """
    if error.errno not in WRITE_ERRORS:
        say(f"error: {describe_os_error(error)}")
        raise SystemExit(OUTPUT_FAILED)
    try:
        if error.errno == errno.EPIPE:
            raise error  # the reader is gone: nothing more can reach it
        sys.stdout.flush()
    except (OSError, ValueError):
        silence("stdout")
    say(f"error: cannot write the output: {describe_os_error(error)}")
    raise SystemExit(OUTPUT_FAILED)


def usage_line(error: click.ClickException) -> str:
    """A click error as one line: the message, and where to find help for usage errors."""
    message = " ".join(error.format_message().split())
    if isinstance(error, click.UsageError) and error.ctx is not None:
        return f"error: {message} (see '{error.ctx.command_path} --help')"
    return f"error: {message}"


class LRPGroup(click.Group):
    """A click group whose commands end as this module says, whatever happens."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except OSError as error:  # before click's own handler, which hides a broken pipe
            output_failed(error)

    def main(
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        status: Any = 0
        try:
            status = super().main(args, prog_name, complete_var, False, **extra)
            sys.stdout.flush()
        except click.exceptions.NoArgsIsHelpError as error:  # bare `lrp`: the help
            error.show()
            status = error.exit_code
        except click.ClickException as error:
            say(usage_line(error))
            status = error.exit_code
        except click.Abort:  # Ctrl-C outside a run (a run handles its own)
            say("Aborted!")
            status = 1
        except OSError as error:
            output_failed(error)
        except SystemExit as exit_:
            status = exit_.code
            try:
                sys.stdout.flush()
            except OSError as error:
                output_failed(error)
        sys.exit(status if status is not None else 0)
