"""``lrp run --break``: the terminal prompt shown when a breakpoint pauses the run.

The interpreter pauses itself at the end of the step that hit a breakpoint and emits a
``breakpoint`` record (the log prints it). `BreakPrompt` hears that record on the run's
thread and wakes its own thread, which reads commands from standard input and sends them to
the runner like any other client: ``c`` continue, ``s`` one step, ``p NAME`` print a
variable, ``q`` quit. The end of the input counts as ``q``. With a `trace`, every answer
is traced as a ``prompt`` object before it is acted on (`Trace.prompt`), so a trace reads:
the ``breakpoint`` record, what the user typed, then what that did.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from typing import Any, Protocol, TextIO

from ..runtime import Record
from ..runtime.runner import PAUSED, Runner

HELP = "commands: c continue, s step, p NAME print a variable, q quit"
COMMANDS = {"c": "continue", "continue": "continue", "s": "step", "step": "step",
            "p": "print", "print": "print", "q": "quit", "quit": "quit"}


class PromptTrace(Protocol):
    """Where the prompt's answers go (`lrp.cli.report.Trace.prompt`)."""

    def __call__(self, time_ms: float, *, input: str | None, command: str, step: int,
                 name: str | None = None, reply: str | None = None) -> None: ...


def describe_variable(runner: Runner, name: str) -> str:
    """`name` as a global, or in every live instance that has it (on the run's thread)."""
    interpreter = runner.interpreter
    if interpreter is None:
        return "no program runs yet"
    found = []
    globals_ = interpreter.variables()
    if name in globals_:
        found.append(f"{name} = {globals_[name]!r}")
    for instance in interpreter.instances():
        variables = interpreter.variables(instance.path)
        if name in variables:
            found.append(f"{instance.path}: {name} = {variables[name]!r}")
    if not found:
        return f"no variable '{name}' (globals: {', '.join(sorted(globals_)) or 'none'})"
    return "\n".join(found)


class BreakPrompt:
    """Subscribe it to the run (it is an observer), then `start(runner)`."""

    def __init__(self, stdin: TextIO, say: Callable[[str], None], prompt: Callable[[], None],
                 trace: PromptTrace | None = None):
        self._stdin = stdin
        self._say = say
        self._prompt = prompt
        self._trace = trace
        self._hits: queue.SimpleQueue[Record] = queue.SimpleQueue()
        self._runner: Runner | None = None

    def __call__(self, record: Any) -> None:
        if isinstance(record, Record) and record.kind == "breakpoint":
            self._hits.put(record)

    def start(self, runner: Runner) -> threading.Thread:
        self._runner = runner
        thread = threading.Thread(target=self._serve, name="lrp-break-prompt", daemon=True)
        thread.start()
        return thread

    def _serve(self) -> None:
        runner = self._runner
        assert runner is not None
        while True:
            self._hits.get()  # the log has printed where it stopped
            if not self._converse(runner):
                return

    def _paused(self, runner: Runner) -> bool:
        """Wait until the runner shows the pause (it follows the interpreter's)."""
        while runner.view().status != PAUSED:
            if runner.join(0.01):
                return False
        return True

    def _converse(self, runner: Runner) -> bool:
        """Read commands until the run goes on; False when it is to end."""
        if not self._paused(runner):
            return False
        self._say(HELP)
        while True:
            self._prompt()
            line = self._stdin.readline()
            if not line:
                self._traced(runner, None, "quit", reply="end of input at a breakpoint")
                runner.stop("end of input at a breakpoint")
                return False
            typed = line.strip()
            command, _, argument = typed.partition(" ")
            name = argument.strip()
            known = COMMANDS.get(command)
            try:
                if known == "continue":
                    self._traced(runner, typed, known)
                    runner.resume().result()
                    return True
                if known == "step":
                    self._traced(runner, typed, known)
                    record = runner.step().result()
                    self._drain()
                    active = ", ".join(runner.view().run.active_states()  # type: ignore[union-attr]
                                       ) or "none"
                    self._say(f"step {record.index} at {record.time / 1000.0:.3f} s; "
                              f"active: {active}")
                elif known == "print" and name:
                    reply = self._print(runner, name)
                    self._traced(runner, typed, known, name=name, reply=reply)
                    self._say(reply)
                elif known == "quit":
                    self._traced(runner, typed, known)
                    runner.stop("quit at a breakpoint")
                    return False
                elif command:
                    reply = f"unknown command '{typed}'; {HELP}"
                    self._traced(runner, typed, "unknown", reply=reply)
                    self._say(reply)
            except RuntimeError as error:  # the run ended meanwhile
                self._say(str(error))
                return False

    def _traced(self, runner: Runner, typed: str | None, command: str,
                name: str | None = None, reply: str | None = None) -> None:
        """Trace one answer at the time and step the run is paused at."""
        if self._trace is None:
            return
        view = runner.view().run
        self._trace(view.time_ms if view is not None else 0.0, input=typed, command=command,
                    step=view.step if view is not None else 0, name=name, reply=reply)

    @staticmethod
    def _print(runner: Runner, name: str) -> str:
        return runner.submit(lambda: describe_variable(runner, name)).result()

    def _drain(self) -> None:
        """Hits of a step taken from the prompt were printed already: stay at the prompt."""
        while True:
            try:
                self._hits.get_nowait()
            except queue.Empty:
                return
