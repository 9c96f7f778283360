"""``lrp run``: the options, the backend they select, and one session from start to summary.

A session subscribes the log, the trace, the backend and the tally before the program
starts, runs the loop of `lrp.cli.runner` until a limit or Ctrl-C, closes the backend
whatever happened, and ends with a summary on stderr.
"""

from __future__ import annotations

import gc
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import click

from ..language import LRPSyntaxError, Program, parse
from ..language.modules import link
from ..runtime import Interpreter
from ..runtime.backend import BackendError, RobotBackend
from ..runtime.interrupts import RunningBlock
from ..runtime.pacing import Pacer
from ..runtime.runner import Runner
from . import backends
from .backends import DEFAULT_DELAY_MS
from .guard import describe_os_error
from .option_types import (
    BLOCK_TIMEOUT_HELP,
    DEFAULT_BLOCK_TIMEOUT_MS,
    MAX_DELAY_MS,
    MAX_DURATION_S,
    FiniteFloat,
    block_timeout,
    parse_speed,
)
from .outputs import Input, Output, check_outputs
from .report import (
    NORMAL,
    QUIET,
    VERBOSE,
    Batched,
    Flusher,
    InOrder,
    Log,
    Tally,
    Trace,
    interactive,
    stamp,
)
from .ros_args import RosArgsCommand, passed_through
from .runner import Limits, SlowBlockWarnings, make_runner
from .signals import StopSignals, stop_reason
from .source import fail, read_or_exit
from .until import shape_problem, until_problem

if TYPE_CHECKING:
    from .watch import FileWatcher



@dataclass(frozen=True, slots=True)
class RunOptions:
    """Everything ``lrp run`` was asked for; `validate` rejects combinations that conflict."""

    file: str
    delay: float | None = None
    ticks: int | None = None
    duration: float | None = None
    until: str | None = None
    trace: str | None = None
    watch: bool = False
    clock: str | None = None
    quiet: bool = False
    verbose: bool = False
    sim_world: str | None = None
    world_file: str | None = None
    speed: float | None = None
    plot: str | None = None
    noise: bool = False
    seed: int | None = None
    breaks: tuple[str, ...] = ()
    update_policy: str = "local"
    block_timeout: float = DEFAULT_BLOCK_TIMEOUT_MS
    ros2: bool = False
    ros1: bool = False
    node_name: str | None = None
    namespace: str | None = None
    use_sim_time: bool = False
    ros_args: tuple[str, ...] = ()
    remaps: tuple[str, ...] = ()
    record: str | None = None

    @property
    def simulated(self) -> bool:
        return self.sim_world is not None or self.world_file is not None

    @property
    def backend(self) -> str:
        """The name of the backend in `lrp.cli.backends` that these options ask for."""
        if self.ros2 or self.ros1:
            return "ros2" if self.ros2 else "ros1"
        return "sim" if self.simulated else "headless"

    @property
    def verbosity(self) -> int:
        return QUIET if self.quiet else VERBOSE if self.verbose else NORMAL

    def validate(self) -> None:
        self._validate_ros()
        if self.ticks is not None and self.duration is not None:
            raise click.UsageError("--ticks and --duration exclude each other: give one")
        if self.sim_world is not None and self.world_file is not None:
            raise click.UsageError("--sim and --world exclude each other: give one")
        if self.simulated:
            if self.delay is not None:
                raise click.UsageError(
                    "--delay does not apply with the simulator: each step is 10 ms of "
                    "simulated time; use --speed to pace it"
                )
            if self.clock is not None:
                raise click.UsageError("--clock does not apply with the simulator: its time "
                                       "is simulated")
            return
        given = {"--speed": self.speed, "--plot": self.plot, "--seed": self.seed,
                 "--noise": self.noise or None}
        used = [name for name, value in given.items() if value is not None]
        if used:
            raise click.UsageError(f"{', '.join(used)} need(s) the simulator: add --sim WORLD "
                                   "or --world PATH.toml")


    def _validate_ros(self) -> None:
        if self.ros2 and self.ros1:
            raise click.UsageError("--ros2 and --ros1 exclude each other: give one")
        if self.ros2 or self.ros1:
            flag = "--ros2" if self.ros2 else "--ros1"
            if self.simulated:
                raise click.UsageError(f"{flag} and --sim/--world exclude each other: to run "
                                       "on the simulator over ROS, start `lrp sim-node`")
            if self.clock is not None:
                raise click.UsageError(f"--clock does not apply with {flag}: time is the ROS "
                                       "clock (add --use-sim-time to follow /clock)")
            if self.ros1 and self.ros_args:
                raise click.UsageError("--ros-args is for ROS 2; ROS 1 takes remappings "
                                       "name:=value")
            if self.ros2 and self.remaps:
                raise click.UsageError(f"'{self.remaps[0]}': with --ros2, pass remappings "
                                       "after --ros-args -r")
            return
        given = {"--node-name": self.node_name, "--namespace": self.namespace,
                 "--use-sim-time": self.use_sim_time or None,
                 "--ros-args": self.ros_args or None,
                 f"'{self.remaps[0] if self.remaps else ''}'": self.remaps or None}
        used = [name for name, value in given.items() if value is not None]
        if used:
            raise click.UsageError(f"{', '.join(used)} need(s) ROS: add --ros2 or --ros1")


@click.command(cls=RosArgsCommand)
@click.argument("file", metavar="FILE")
@click.option("--delay", type=FiniteFloat(min=0, max=MAX_DELAY_MS), metavar="MS",
              help=f"Delay between two steps, ms [default: {DEFAULT_DELAY_MS:g}].")
@click.option("--ticks", type=click.IntRange(min=0), metavar="N", help="Stop after N steps.")
@click.option("--duration", type=FiniteFloat(min=0, min_open=True, max=MAX_DURATION_S),
              metavar="S",
              help="Stop once S seconds of interpreter time have passed.")
@click.option("--until", metavar="STATE",
              help="Stop once this state path becomes active, e.g. follower/end.")
@click.option("--trace", metavar="OUT.jsonl",
              help="Write every record as one JSON object per line ('-' for stdout).")
@click.option("--watch", is_flag=True, help="Apply every save of FILE as a live update.")
@click.option("--update-policy", type=click.Choice(["local", "paper"]), default="local",
              show_default=True,
              help="What a live edit that leaves a running part undefined restarts: local, "
                   "only that state or instance (renames keep running); paper, the whole "
                   "program, as in the LRP paper.")
@click.option("--clock", type=click.Choice(["real", "manual"]),
              help="real: the monotonic clock [default]; manual: each step advances time by "
                   "the delay and nothing waits (for tests and quick experiments).")
@click.option("-q", "--quiet", is_flag=True, help="Log only problems, updates and the summary.")
@click.option("-v", "--verbose", is_flag=True, help="Log state entries and exits too.")
@click.option("--sim", "sim_world", metavar="WORLD",
              help="Run on the built-in simulator in this built-in world (e.g. line).")
@click.option("--world", "world_file", metavar="PATH.toml",
              help="Run on the simulator in the world described by this file.")
@click.option("--speed", metavar="X", callback=parse_speed,
              help="Simulated time per wall time: 1 is real time [default], max does not wait.")
@click.option("--plot", metavar="PNG", help="With the simulator: draw the trajectory to PNG.")
@click.option("--noise", is_flag=True,
              help="With the simulator: Gaussian sensor noise (off by default).")
@click.option("--seed", type=click.IntRange(min=0), metavar="N",
              help="With the simulator: seed of the sensor noise; implies --noise [0].")
@click.option("--break", "breaks", multiple=True, metavar="WHERE",
              help="Pause at a breakpoint and prompt on the terminal (c, s, p NAME, q): a "
                   "state (follower/looking), a transition (t-bumpturn, looking->moving) or "
                   "notification:KIND. Repeatable.")
@click.option("--block-timeout", type=FiniteFloat(min=0, max=MAX_DELAY_MS), metavar="MS",
              default=DEFAULT_BLOCK_TIMEOUT_MS, help=BLOCK_TIMEOUT_HELP)
@click.option("--ros2", is_flag=True,
              help="Run as a ROS 2 node: blocks get `ros` (see docs/ros.md).")
@click.option("--ros1", is_flag=True, help="Run as a ROS 1 node (rospy).")
@click.option("--node-name", metavar="NAME", help="With ROS: the node's name [lrp].")
@click.option("--namespace", metavar="NS", help="With ROS: the node's namespace, e.g. /robot0.")
@click.option("--use-sim-time", is_flag=True,
              help="With ROS: follow the /clock topic (as `lrp sim-node --speed` publishes).")
@click.option("--record", metavar="RUN.mcap",
              help="Record the run (programs, records, variables, sensor reads) to an MCAP "
                   "file for lrp replay and Foxglove.")
def run(**given: Any) -> None:
    """Run FILE on the bare interpreter, logging transitions and notifications to stderr.

    Without --sim or --world there is no robot: host names such as `light` are unknown and
    produce notifications, and the program keeps running. With the simulator every step is
    10 ms of simulated time. Ctrl-C stops the run (exit status 0); a summary ends it.
    """
    ros_args, remaps = passed_through()
    options = RunOptions(**given, ros_args=ros_args, remaps=remaps)
    options.validate()
    text = read_or_exit(options.file)
    program = _parse_or_exit(text, options.file)
    printed: list[str] = []  # lines printed before the trace is open, traced once it is
    if options.until is not None:
        problem = until_problem(program, options.until)
        if problem is not None and (not options.watch or shape_problem(options.until)):
            raise click.BadParameter(problem, param_hint="'--until'")
        if problem is not None:  # the state may be added by a later save
            printed.append(f"warning: --until: {problem}")
    for spec in options.breaks:
        problem = break_problem(program, spec)
        if problem is not None:
            raise click.BadParameter(problem, param_hint="'--break'")
    modules = [Input("the imported module", m.filename) for m in program.modules]
    check_outputs(run_outputs(options), run_inputs(options) + modules)
    plot = Path(options.plot) if options.plot is not None else None
    with StopSignals() as signals:
        try:
            backend, step_ms, pacer = make_backend(options, plot)
        except KeyboardInterrupt as stop:
            fail(f"summary: {stop_reason(stop)} while starting; nothing ran", 0)
        for line in printed:  # only now: a refused option is the one line a command prints
            click.echo(line, err=True)
        trace = _open_trace(options.trace) if options.trace is not None else None
        session = Session(options, program, backend, trace)
        for line in printed:
            session.traced(line)
        status = session.run(text, step_ms, pacer, signals)
    raise SystemExit(status)


class Session:
    """One run: the observers, the interpreter, the watcher, the loop and the summary."""

    def __init__(self, options: RunOptions, program: Program, backend: RobotBackend,
                 trace: TextIO | None) -> None:
        self.options = options
        self.program = program
        self.backend = backend
        self.trace = trace
        self.log = Log(sys.stderr, program.filename, options.verbosity)
        self.tally = Tally(options.until, updates=options.watch)
        self.interpreter: Interpreter | None = None
        self.runner: Runner | None = None
        self.watcher: FileWatcher | None = None
        self.tracer = Trace(trace, options.trace or "-") if trace is not None else None
        self.stopped_in: RunningBlock | None = None  # the block a signal stopped the run in
        self.slow_blocks = SlowBlockWarnings(program.filename, self.announce)
        self.stopped_at = 0.0
        # What prints or traces records; the trace first, so a printed record is traced
        # whatever a signal interrupts.
        self.outputs = InOrder([self.log] if self.tracer is None else [self.tracer, self.log])
        self.flusher: Flusher | None = None  # while the outputs are batched

    def now(self) -> float:
        """Interpreter time (0 before the program starts)."""
        interpreter = self.runner.interpreter if self.runner is not None else self.interpreter
        return interpreter.time() if interpreter is not None else 0.0

    def say(self, line: str) -> None:
        """Print `line` in the log with the interpreter time, and trace it."""
        self.traced(line)
        self.log.write(f"{stamp(self.now())} {line}")

    def announce(self, line: str) -> None:
        """Print and trace a line about starting or ending the run (no time stamp)."""
        self.traced(line)
        self.log.write(line)

    def traced(self, line: str) -> None:
        """Trace a line that was (or is being) printed."""
        if self.tracer is not None:
            self.tracer.message(self.now(), line)

    def run(self, text: str, step_ms: float, pacer: Pacer,
            signals: StopSignals | None = None) -> int:
        """Run to a limit, Ctrl-C or SIGTERM, then shut down (`signals` cannot interrupt
        that); the exit status: 0, or 2 if the backend or an output failed."""
        signals = signals if signals is not None else StopSignals()
        signals.on_stop = self._note_running_block
        batched = self._batched(pacer)
        if batched:
            self.flusher = Flusher(batched).start()
        try:
            try:
                reason = self._loop(text, step_ms, pacer)
            except KeyboardInterrupt as stop:
                reason = stop_reason(stop)
        except BackendError as error:  # setup() failed: say what is missing, no summary
            signals.shutting_down()
            self.announce(str(error))
            self._close()
            return 2
        except BaseException:
            signals.shutting_down()
            self._close()
            raise
        signals.shutting_down()
        status = self._close(reason)
        return 2 if self.log.failed is not None else status

    def _batched(self, pacer: Pacer) -> list[Batched]:
        """The outputs written in chunks rather than line by line (at least every
        `FLUSH_EVERY_S`, and all of it as the run ends): those no terminal shows, in a run
        that never waits (``--speed max``, ``--clock manual``) and takes no input as it
        goes (no ``--watch``, no ``--break``); a line per record would cost more than a step."""
        if self.options.watch or self.options.breaks or not getattr(pacer, "free", False):
            return []
        outputs: list[Batched] = [self.log] if not interactive(self.log.stream) else []
        if self.tracer is not None and not interactive(self.tracer.stream):
            outputs.append(self.tracer)
        return outputs

    def _loop(self, text: str, step_ms: float, pacer: Pacer) -> str:
        self.backend.setup()
        # Only a live update (--watch) needs the outputs held in order; without one they
        # are subscribed themselves, a call less per record.
        outputs = [self.outputs] if self.options.watch else self.outputs.observers
        observers: list[Any] = [self.backend.on_record, self.tally, *outputs]
        prompt = None
        if self.options.breaks:
            from .breakprompt import BreakPrompt

            prompt = BreakPrompt(sys.stdin, self.log.write, self._prompt,
                                 self.tracer.prompt if self.tracer is not None else None)
            observers.append(prompt)
        if self.options.watch:
            from .watch import FileWatcher

            self.watcher = FileWatcher(self.options.file, text,
                                       [module.filename for module in self.program.modules])
            ready = self.watcher.start()
            self.announce(f"watching {self.options.file} for changes (Ctrl-C to stop)" if ready
                          else f"warning: watching {self.options.file} is slow to start")
        options = self.options
        limits = Limits(options.ticks, None if options.duration is None
                        else options.duration * 1000.0)
        self.runner = make_runner(
            self.program, self.backend, observers, step_ms=step_ms, pacer=pacer,
            limits=limits, tally=self.tally,
            edits=self.watcher.edits if self.watcher else None, say=self.say,
            holding=self.outputs.holding, breakpoints=options.breaks,
            update_policy=self.options.update_policy,
            block_timeout_ms=block_timeout(options.block_timeout),
            slow_blocks=self.slow_blocks,
        )
        if prompt is not None:
            prompt.start(self.runner)
        # What start-up built (the program, its compiled steps, the world's maps, the
        # imported modules) lives as long as the run: frozen, the cyclic collector no longer
        # walks it each time a step's garbage sets off a collection of the older
        # generations (about 3 % of a --speed max step). Unfrozen when the run ends, so
        # whatever of it became garbage is collected as ever.
        gc.freeze()
        try:
            return self.runner.run()
        finally:
            gc.unfreeze()
            self.interpreter = self.runner.interpreter
            self.slow_blocks.close()

    def _note_running_block(self) -> None:
        """On Ctrl-C or SIGTERM: the block it interrupts, for the summary."""
        runner = self.runner
        self.stopped_in = runner.running_block() if runner is not None else None
        self.stopped_at = time.perf_counter()

    def _prompt(self) -> None:
        try:
            sys.stderr.write("(lrp) ")
            sys.stderr.flush()
        except OSError:
            pass  # the log says so on its next line

    def _close(self, reason: str | None = None) -> int:
        """Write out what the outputs gathered, stop watching, close the backend (the
        plot), end the trace with the summary, then print the summary (none if `reason` is
        None); the exit status."""
        if self.flusher is not None:
            self.flusher.stop()
            self.flusher = None
        if self.watcher is not None:
            self.watcher.close()
        status = 0
        try:
            self.backend.close()
        except BackendError as error:
            self.announce(str(error))
            status = 2
        items = self._summary() if reason is not None else []
        tracer = self.tracer
        if tracer is not None:
            if reason is not None:
                tracer.summary(self.now(), reason, items)
            tracer.close()
            if tracer.problem is not None:
                self.log.write(tracer.problem)
                status = 2
        if reason is not None:
            self.log.write(f"summary: {reason}")
            width = max(len(key) for key, _ in items)
            for key, value in items:
                self.log.write(f"  {key:<{width}}  {value}")
        return status

    def _summary(self) -> list[tuple[str, str]]:
        interpreter = self.interpreter
        if interpreter is None:
            return [("steps", "0 (stopped while starting)")]
        active = interpreter.active_states()
        items = [
            ("interpreter time", f"{interpreter.time() / 1000.0:.3f} s"),
            ("steps", str(self.runner.steps if self.runner is not None else 0)),
            ("transitions fired", str(self.tally.transitions)),
            ("notifications", str(self.tally.notifications)),
            ("active states", ", ".join(active) if active else "none"),
            *self.backend.summary(),
        ]
        block = self.stopped_in
        if block is not None:
            items.append(("running block", f"{block.where} at line {block.line} [instance "
                          f"{block.path}], for {self.stopped_at - block.started:.3f} s"))
        return items


def break_problem(program: Program, spec: str) -> str | None:
    """Why `spec` is not a breakpoint `program` can hit, or None."""
    from ..runtime.breakpoints import Breakpoint, problem

    try:
        return problem(program, Breakpoint.parse(spec))
    except ValueError as error:
        return str(error)


def make_backend(options: RunOptions, plot: Path | None) -> tuple[RobotBackend, float, Pacer]:
    """The backend, the backend time per step (ms), and how wall time is paced."""
    try:
        choice = backends.choose(options.backend, options, plot)
    except BackendError as error:
        fail(str(error), 2)
    backend: RobotBackend = choice.backend
    if options.record is not None:
        from .record import RecordedBackend

        backend = RecordedBackend(backend, options.record)
    return backend, choice.step_ms, choice.pacer


def _parse_or_exit(text: str, file: str) -> Program:
    try:
        return link(parse(text, file))
    except LRPSyntaxError as error:
        fail(str(error), 1)


def run_inputs(options: RunOptions) -> list[Input]:
    """The files a run reads, which no output may overwrite."""
    inputs = [Input("the program", options.file)]
    if options.world_file is not None:
        inputs.append(Input("the world file", options.world_file))
    return inputs


def run_outputs(options: RunOptions) -> list[Output]:
    """The files a run writes (``--trace -`` is standard output, not a file)."""
    outputs = []
    if options.trace is not None and options.trace != "-":
        outputs.append(Output("--trace", options.trace))
    if options.plot is not None and options.simulated:
        from .simulated import plot_formats

        outputs.append(Output("--plot", options.plot, plot_formats()))
    if options.record is not None:
        outputs.append(Output("--record", options.record, ["mcap"]))
    return outputs


def _open_trace(value: str) -> TextIO:
    if value == "-":
        return sys.stdout
    try:
        return open(value, "w", encoding="utf-8")  # noqa: SIM115 (closed by the session)
    except OSError as error:
        fail(f"error: cannot write trace '{value}': {describe_os_error(error)}", 2)
