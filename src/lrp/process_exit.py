"""How a process that the command line owns (the ``lrp`` script, ``python -m lrp``) ends
once a backend closed resources that must not be left to the interpreter's exit.

A ROS 2 node's DDS participant is one: a CI run of ``lrp run --ros2`` did not end, and
reproduced under heavy load (once in about 300 runs) it had printed its summary and then
hung in the interpreter's exit, its main thread in the garbage collector destroying what
rclpy had left (ROS 2 objects are C++, with threads of their own). So the ROS 2 transport
tears everything down itself while the process still runs (`watch_teardown` bounds that),
then asks for `exit_directly`: the command line ends the process with its status at once
(`end`), after flushing its output, skipping the interpreter's finalisation and the C++
static destructors, which have nothing left to do.

In-process callers (tests, an embedding program) never own the process: for them nothing
here does anything, and a backend's close is the whole of it.
"""

from __future__ import annotations

import faulthandler
import os
import sys

_owned = False
_direct = False


def own() -> None:
    """The command line owns this process (`lrp.cli.entry`)."""
    global _owned
    _owned = True


def exit_directly() -> None:
    """A backend tore down what the interpreter's exit must not touch: end at once."""
    global _direct
    _direct = True


def watch_teardown(seconds: float) -> None:
    """In a process the command line owns: if the teardown that follows takes longer than
    `seconds`, write every thread's stack to stderr and end the process with status 1 (a
    thread that does not need the interpreter does it, so it works even if the teardown
    holds it). `teardown_done` cancels it."""
    if _owned:
        sys.stderr.flush()
        faulthandler.dump_traceback_later(seconds, exit=True)


def teardown_done() -> None:
    if _owned:
        faulthandler.cancel_dump_traceback_later()


def end(code: object) -> None:
    """The process is ending with `code` (a `SystemExit` code): if a backend asked for it
    and the command line owns the process, end it now, with that status."""
    if not (_owned and _direct):
        return
    if code is None:
        status = 0
    elif isinstance(code, int):
        status = code
    else:  # SystemExit("message"): printed, status 1, as Python does
        status = 1
        try:
            print(code, file=sys.stderr)
        except (OSError, ValueError):
            pass
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):
            pass
    os._exit(status)
