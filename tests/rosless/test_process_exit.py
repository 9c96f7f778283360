"""`lrp.process_exit`: after a backend asked for it, a process the command line owns ends
at once with its status, skipping the interpreter's exit (where a ROS 2 run once hung);
anything else ends as usual."""

from __future__ import annotations

import subprocess
import sys
import textwrap

SCRIPT = """
import atexit, sys
from lrp import process_exit
atexit.register(lambda: print("finalised", flush=True))  # only a normal exit runs it
{setup}
print("done", flush=True)
sys.stdout.write("unflushed")  # end() flushes it
try:
    raise SystemExit({code})
except SystemExit as done:
    process_exit.end(done.code)
    raise
"""


def run(setup: str, code: str = "3") -> subprocess.CompletedProcess[str]:
    script = SCRIPT.format(setup=textwrap.dedent(setup), code=code)
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)


def test_an_owned_process_whose_backend_asked_ends_at_once_with_its_status():
    done = run("process_exit.own(); process_exit.exit_directly()")
    assert (done.returncode, done.stdout) == (3, "done\nunflushed")


def test_a_message_as_the_code_is_printed_and_the_status_is_1():
    done = run("process_exit.own(); process_exit.exit_directly()", code="'bad input'")
    assert (done.returncode, done.stderr) == (1, "bad input\n")


def test_without_the_request_or_without_owning_the_process_the_exit_is_the_usual_one():
    for setup in ("process_exit.own()", "process_exit.exit_directly()"):
        done = run(setup)
        assert (done.returncode, done.stdout) == (3, "done\nunflushedfinalised\n"), setup


def test_a_teardown_that_does_not_end_ends_an_owned_process_with_the_stacks():
    done = run("""
        import time
        process_exit.own()
        process_exit.watch_teardown(0.5)
        time.sleep(600)  # a teardown that hangs
    """)
    assert done.returncode == 1 and "Timeout" in done.stderr and "time.sleep" not in done.stdout
    assert "<string>" in done.stderr  # where it hung


def test_a_teardown_that_ends_is_no_longer_watched():
    done = run("""
        import time
        process_exit.own()
        process_exit.watch_teardown(0.5)
        process_exit.teardown_done()
        time.sleep(1.0)
        process_exit.exit_directly()
    """)
    assert (done.returncode, done.stdout) == (3, "done\nunflushed")
