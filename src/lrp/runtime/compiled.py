"""Each state's share of a step as one generated Python function, made once per state plan.

Processing an instance (R8, stated in interpreter.py) means checking its active state's
candidate transitions in order, then running the state's `running` block and processing its
children. `triggers.py` works out what a state needs once per program version (its
`StatePlan`); here that plan is written out as the source of one Python function, compiled
once per plan (and once per distinct source: most edits leave a state's source unchanged)
and shared by the instances of the machine. A plan is compiled only once it proved hot:
its first `COLD_STEPS` steps are interpreted (`interpret`), which does the same work.
A reading block (`namespaces.is_reader`) runs inline: the variables it reads are copied
into its machine's exact-dict namespace (`Evaluator.reader_namespace`), the interrupt
window is opened and closed as `Evaluator.run_kept` does it, and its code is called as a
function of that namespace (a call costs a third of an `eval`). An `ontime` whose limit
is a literal or a variable holding a number is compared inline. Every other check and block
goes through the general code (`Triggers.first`, `BlockRunner.run`), so the rules and
reports are those stated there; `interpret` is the same work without generated code. So is
what follows a reading block that failed or was interrupted (`resume`): that path is cold,
and not written out it leaves less code to compile.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from itertools import islice
from types import CodeType, FunctionType
from typing import Any, TypeVar

from ..language.positions import shift_code_lines
from ..language.syntax import Block, Code, State, Transition
from .block_functions import Inline, function_code, inline_text
from .evaluator import Evaluator
from .execution import BlockRunner
from .instances import Instance
from .interrupts import BlockInterrupted, Run
from .notices import Notices
from .time_control import TimeControl
from .triggers import EPS, INLINE, ONTIME, ONTIME_VARIABLE, OWN_EVENT, Check, StatePlan, Triggers

_MISSING = object()
#: How many times a state plan's step is interpreted (`StepCompiler.interpret`) before it
#: is compiled (`_tiered`). A compile costs as much as a few hundred interpreted steps (the
#: line follower, callgrind: about 9 million instructions a state; an interpreted step about
#: 25,000 more than a compiled one), so a state that runs only a few times in a program
#: version (a state left at once by an `eps`, one that waits a step or two) is not worth
#: it, while a state that runs for seconds at 100 steps a second pays for it at once. 8
#: keeps what a hot state pays for waiting at about 2 % of its compile, and spares the
#: whole compile of any state run 8 times or fewer.
COLD_STEPS = 8
MAX_SOURCES = 512  # compiled sources kept for reuse; beyond that the cache starts afresh
#: What a name of the generated code becomes in a step that runs block code inline: no name
#: a block can spell (the block's own names are left as they are).
MANGLE = "@"
_GENERATED = "<lrp compiled state>"  # the file of a step that runs no block code inline
#: What `_Writer` writes before each name of the generated code (not a character of a name,
#: a key or Python code: its `source` is without it).
SIGIL = "$"
#: The shared names a step reads on its usual path, several times a run: bound as
#: parameters' defaults (`_Writer._text`).
_HOT = ("guard", "timer", "reported", "times")


Key = TypeVar("Key")
Value = TypeVar("Value")


class _Kept(dict[Key, Value]):
    """What a compiler keeps for reuse, by key: at most `MAX_SOURCES` entries (one more
    makes it start afresh)."""

    def keep(self, key: Key, value: Value) -> Value:
        if len(self) >= MAX_SOURCES:
            self.clear()
        self[key] = value
        return value


class StepCompiler:
    """Compiles and binds the states of one interpreter: `fire(instance, transition)` makes
    a transition, `process(instance)` processes a child; `times` gives interpreter time
    (its clock is never replaced)."""

    def __init__(self, evaluator: Evaluator, blocks: BlockRunner, triggers: Triggers,
                 notices: Notices, times: TimeControl,
                 fire: Callable[[Instance, Transition], None],
                 transit: Callable[[Instance, State, str], None],
                 process: Callable[[Instance], None]) -> None:
        self._evaluator = evaluator
        self._blocks = blocks
        self._triggers = triggers
        self._notices = notices
        self._fire = fire
        self._transit = transit
        self._process = process
        #: A reading block that took less timer time than this was not slow (the margin
        #: leaves the rounding at the budget's edge to `slow`'s exact sum).
        self._budget_s = evaluator.slow_block_ms / 1000.0 * (1.0 - 1e-9)
        self._shared: dict[str, Any] = {
            "guard": evaluator.guard, "timer": evaluator.timer,
            "BlockInterrupted": BlockInterrupted, "MISSING": _MISSING,
            "fire": fire, "transit": transit,
            "times": times, "clock_now": times.clock.now,  # `times.now()`, written out
            "first": triggers.first,
            "run_kept": blocks.run_kept, "run": blocks.run, "triggers": triggers,
            "prepare": self.prepare, "resume": self.resume, "judged": self.judged,
            "succeeded": notices.succeeded,
            "slow": self.slow,
            # the dict itself (never replaced): are there problems a success could clear?
            "reported": notices.reported,
            "BUDGET_S": self._budget_s,
            # the builtins the generated code names (its names may be mangled, see `_tree`)
            "type": type, "int": int, "float": float, "KeyError": KeyError,
            "BaseException": BaseException, "locals": locals,
        }
        self._mangled = {MANGLE + name: value for name, value in self._shared.items()}
        self._codes: _Kept[object, CodeType] = _Kept()  # by source: a state's generated code
        self._functions: _Kept[int, tuple[Code, CodeType | None]] = _Kept()  # by id(block.code)
        self._inlines: _Kept[str, Inline | None] = _Kept()  # by block text
        #: By source and prefix: the generated code's lines, its names prefixed (`_scaffold`)
        self._scaffolds: _Kept[tuple[str, str], Scaffold] = _Kept()
        #: By shape, prefix, file and blocks' lines as compiled (`_tree`): the code compiled,
        #: with what `_moved` read of each of its code objects (by id: it keeps them)
        self._templates: _Kept[tuple[object, ...], tuple[CodeType, Known]] = _Kept()

    def prepare(self, instance: Instance) -> StatePlan:
        """The plan of `instance`'s active state in the running version, with its compiled
        step (`plan.step`); kept on the instance while it is valid (called when it is not)."""
        plan = instance.plan = self._triggers.plan(instance.machine.path, instance.state,
                                                   instance)
        if plan.step is None:
            plan.step = self._tiered(plan) if COLD_STEPS else self._compile(plan, instance)
        return plan

    def _tiered(self, plan: StatePlan) -> Callable[[Instance], None]:
        """`plan`'s step while it is cold: its first `COLD_STEPS` runs (by any instance of
        its machine) `interpret` it; the next compiles it (`_compile`), and from then on
        the compiled step is the plan's step."""
        interpret, compile_step = self.interpret, self._compile
        left = COLD_STEPS

        def cold(instance: Instance) -> None:
            nonlocal left
            if left:
                left -= 1
                interpret(instance)
                return
            hot = plan.step = compile_step(plan, instance)
            hot(instance)

        return cold

    def interpret(self, instance: Instance) -> None:
        """Process `instance` as its compiled step does, through the general code only."""
        plan = instance.plan
        assert plan is not None
        self._rest(instance, plan, plan.checks)

    def _rest(self, instance: Instance, plan: StatePlan,
              checks: tuple[Check, ...] | None) -> None:
        """Through the general code, `instance`'s step from `checks` on (`plan`'s checks,
        or those after a block that failed; None after its running block): the checks,
        then the running block, then the children."""
        if checks is not None:
            if checks:
                transition = self._triggers.first(instance, checks)
                if transition is not None:
                    self._fire(instance, transition)
                    return
            running = plan.running
            if running is not None:
                self._blocks.act(running, instance, plan.running_where)
        for child in tuple(instance.children):
            self._process(child)

    def failed(self, block: Block, error: BaseException, run: Run, since: float = 0.0,
               blocks: tuple[tuple[Block, str], ...] = (), runs: tuple[Run, ...] = ()
               ) -> None:
        """A reading block run by a compiled step raised, or was interrupted (`run` is its
        window, closed and settled by the step): first, as `slow` does, warn of the blocks
        before it not checked yet (`blocks`, run in `runs`, one after the other up to its
        start) that were slow; then report the failure."""
        evaluator = self._evaluator  # the step closed and settled the window
        (where, _, _), path, started = run
        if blocks and started - since > self._budget_s:
            self.slow(path, since, blocks, runs, started)
        spent = (evaluator.timer() - started) * 1000.0 - evaluator.slept_in(run)
        self._blocks.report(block, path, where, None, error, spent)

    def resume(self, instance: Instance, error: BaseException, run: Run | None,
               resumes: tuple[str, tuple[tuple[object, str, Resume], ...]],
               names: dict[str, Any]) -> None:
        """`error` was raised in `instance`'s compiled step (`_Writer._handler`) while the
        window `run` was open, or an interrupt struck as a window closed (`run` None), or
        a reading block's window closed on an interrupt (`run` is its window); the step
        closed and settled the window. Anything not raised in a reading block, and
        KeyboardInterrupt and SystemExit, go on: raised again. A block's failure or
        interrupt is reported (`failed`; the blocks before it not checked yet first, as
        `slow` does) and the rest of the step is done as `interpret` does it. `resumes`
        are the step's names' prefix and, per reading block in order, its run's first
        item, its run's name and what to do (`Resume`); `names` are the step's locals."""
        prefix, blocks = resumes
        if run is None:  # an interrupt strikes only at a window's edge: the last one's
            opened = [name for _, name, _ in blocks if prefix + name in names]
            if not isinstance(error, BlockInterrupted) or not opened:
                raise error
            run = names[prefix + opened[-1]]
        if not isinstance(error, (Exception, BlockInterrupted)):
            raise error
        marker = run[0]
        block, checks, plan, unchecked, windows = next(
            rest for first, _, rest in blocks if first is marker)
        if unchecked:
            self.failed(block, error, run, names[prefix + "p"], unchecked,
                        tuple(names[prefix + window] for window in windows))
        else:
            self.failed(block, error, run)
        self._rest(instance, plan, checks)

    def judged(self, event: Judged, instance: Instance, value: object, since: float,
               ended: float, runs: tuple[Run, ...]) -> float | None:
        """An event run by a compiled step (`event`: its block, the transition's target
        and label, and the blocks not checked yet, itself the last, run in `runs` one after
        the other up to `ended`) gave `value`, not False: True is a success, then the
        blocks are checked (`slow`) and the transition to `target` (`label`) fires;
        anything else is checked first, then judged (`Triggers.judge`), and it fires if
        that says the event occurs. None when it fired, else a fresh timer read (a value
        that is not a boolean was reported)."""
        block, target, label, blocks = event
        path = instance.path
        if value is True:
            if self._notices.reported:
                self._notices.succeeded(block.span, path)
            if ended - since > self._budget_s:
                self.slow(path, since, blocks, runs, ended)
            self._transit(instance, target, label)
            return None
        if ended - since > self._budget_s:
            self.slow(path, since, blocks, runs, ended)
        if self._triggers.judge(block, instance, runs[-1][0][0], value):
            self._transit(instance, target, label)
            return None
        return self._evaluator.timer()

    def slow(self, path: str, since: float, blocks: tuple[tuple[Block, str], ...],
             runs: tuple[Run, ...], ended: float) -> float:
        """Some of `blocks` (reading blocks that succeeded, each with its name, in the
        order they ran, one after the other: their windows `runs`, each starting where the
        one before ended, the last ending at `ended`) may have taken more timer time than
        the budget: warn of each that started at `since` or later and did so outside
        lrp.sleep (E5). Returns a fresh timer read (observers may have run)."""
        evaluator, budget_s = self._evaluator, self._budget_s
        ends = [run[2] for run in runs[1:]]
        ends.append(ended)
        for (block, where), run, ended in zip(blocks, runs, ends, strict=True):
            started = run[2]
            if started >= since and ended - started > budget_s:
                spent = (ended - started) * 1000.0 - evaluator.slept_in(run)
                if spent > evaluator.slow_block_ms:
                    self._blocks.report(block, path, where, None, None, spent)
        return evaluator.timer()

    def source(self, plan: StatePlan, instance: Instance) -> str:
        """The Python source of `plan`'s step for instances laid out as `instance`."""
        return self._writer(plan, instance).source

    def _writer(self, plan: StatePlan, instance: Instance) -> _Writer:
        return _Writer(plan, (*instance.scopes, self._evaluator.globals),
                       self._triggers.index.states[instance.machine.path], self._function_of,
                       self._inline_of)

    def _inline_of(self, block: Block) -> Inline | None:
        """`block_functions.inline_text(block)`, worked out once per block text (a block
        that moved has the same)."""
        text = block.source
        if text in self._inlines:
            return self._inlines[text]
        return self._inlines.keep(text, inline_text(block))

    def _tree(self, writer: _Writer, base: int) -> CodeType:
        """The code of `writer`'s step with its blocks written out (`writer.inlined`): the
        generated code without a position, its names mangled (`MANGLE`), each block's
        statements at their own lines (less `base`, plus one: the caller moves them) and
        columns, in their file, reading their variables from the scopes.

        It is compiled from text, as it stands: the generated code's names carry a prefix
        that no block's text holds (`_prefix`), each block's text stands on its own line,
        its variables read as `S<depth>[name]`; then every position is moved to where it
        is in the block (`_moved`), or to none, and the prefix becomes `MANGLE`.

        The text compiled is that of the step's shape (`_Writer.shape`, without comments),
        with the blocks' other names and attributes spelt `<prefix>_<n>` when they can be
        (`Inline.renamable`): states whose blocks differ only in the names they use (the
        line follower's `lookleft`, `returnleft`, `lookright`) compile one text, kept
        (`_templates`, with its positions) and given each one's names and positions."""
        prefix = _prefix(writer.inlined)
        key = (writer.shape, prefix)
        scaffold = self._scaffolds.get(key)
        if scaffold is None:
            scaffold = self._scaffolds.keep(key, _scaffold(writer.shape, prefix))
        lines, holes = scaffold
        moves: dict[int, tuple[int, list[Segment]]] = {}
        spelt: dict[str, str] = {}  # a name or attribute of the blocks: its spelling here
        filled = []
        for (index, indent, assign), (line, inline, scopes) in zip(holes, writer.inlined,
                                                                   strict=True):
            text, segments = _hole(inline, scopes, indent, assign, prefix, spelt)
            filled.append(text)
            moves[index + 1] = (line - base + 1, segments)
        template_key = (key, writer.filename, *filled)
        template = self._templates.get(template_key)
        if template is None:
            lines = list(lines)
            for (index, _, _), text in zip(holes, filled, strict=True):
                lines[index] = text
            code = compile("\n".join(lines), writer.filename, "exec", dont_inherit=True)
            template = self._templates.keep(template_key, (code, {}))
        code, known = template
        return _moved(code, moves, prefix, {made: name for name, made in spelt.items()}, known)

    def _function_of(self, block: Block) -> CodeType | None:
        """`block_functions.function_code(block)`, worked out once per block code."""
        known = self._functions.get(id(block.code))
        if known is None or known[0] is not block.code:
            known = self._functions.keep(id(block.code), (block.code, function_code(block)))
        return known[1]

    def _compile(self, plan: StatePlan, instance: Instance) -> Callable[[Instance], None]:
        """`plan`'s step, for the instances of its machine (all laid out as `instance`),
        with the machine's reading blocks bound to its namespace (`reader_namespace`)."""
        writer = self._writer(plan, instance)
        source = writer.source
        # With blocks written out, the code is kept for their lines relative to the first
        # one's, and moved to where they are: an edit that moves them costs no compile.
        base = writer.inlined[0][0] if writer.inlined else 1
        key: object = source if not writer.inlined else (source, writer.filename, *(
            (inline.text, line - base, tuple(scopes.items()))
            for line, inline, scopes in writer.inlined))
        code = self._codes.get(key)
        if code is None:
            code = self._codes.keep(key, self._tree(writer, base) if writer.inlined else
                                    compile(source, _GENERATED, "exec"))
        code = shift_code_lines(code, base - 1)
        if writer.inlined:  # its names mangled, beside the names blocks read
            namespace = {**self._evaluator.initial, **self._mangled,
                         **{MANGLE + name: value for name, value in writer.constants.items()}}
        else:
            namespace = {**self._shared, **writer.constants}
        prefix = MANGLE if writer.inlined else ""
        if writer.parts or writer.depths:
            readers = self._evaluator.reader_namespace(instance.machine.path)
            namespace[prefix + "N"] = readers
            namespace[prefix + "S"] = self._evaluator.globals
            for number, part in enumerate(writer.parts):
                namespace[f"{prefix}F{number}"] = FunctionType(part, readers)
        exec(code, namespace)
        step: Callable[[Instance], None] = namespace[prefix + "step"]
        return step


class _Writer:
    """Writes one plan out as Python (`source`), with the `constants` it names; `depths`
    are the scopes it reads variables from (by index in the chain of scopes: the instance's,
    innermost first, then the globals), `parts` the block code it calls as F<number>.

    Consecutive reading blocks share their timer reads: the one that ends a block starts
    the next (`t<n>`, the start of the next block to run, is `_fresh` while only generated
    code ran since it was read; anything that can run other code, a general check or a
    report whose observers run, is followed by a fresh read before the next block).

    Whether a block that succeeded was slow is not asked after each block but once, before
    anything else can run (a transition, a report, a general check, the children): if the
    time since `p` (the first of these blocks' starts, moved on by every fresh read) is
    within the budget, none was (`_flush`); else `slow` looks at each, in order, so the
    warnings come where they came before, ahead of whatever follows."""

    def __init__(self, plan: StatePlan, chain: tuple[dict[str, Any], ...],
                 states: dict[str, State],
                 functions: Callable[[Block], CodeType | None],
                 inlines: Callable[[Block], Inline | None]) -> None:
        self._plan = plan
        self._functions = functions  # a block's code as one function, when it can be
        self._inlines = inlines  # a block's text, to write out, when it can be
        #: The blocks written out (placeholder `INLINE<n>` is the n-th): their line, what
        #: `inline_text` made of them (their text) and the scope (`S<depth>`) of each
        #: variable read
        self.inlined: list[tuple[int, Inline, dict[str, int]]] = []
        self.filename = _GENERATED  # of the blocks written out: their file
        self._states = states  # of the plan's machine, by name: the targets
        self._chain = chain
        self.constants: dict[str, Any] = {}
        self.depths: list[int] = []  # as S<depth>
        self.parts: list[CodeType] = []
        self._lines: list[str] = []
        self._marked = False  # does a comment hold `SIGIL` (a name in it)?
        self._clock = 0  # the number of the timer read `t<n>` the next block starts at
        self._fresh = False  # has it been read since anything but generated code ran?
        self._blocks = 0  # reading blocks written
        #: The blocks written since the last fresh read (key, start, end): not checked yet.
        self._unchecked: list[tuple[str, str, str]] = []
        #: Per reading block: its run's first item, what `resume` needs after it failed
        self._resumes: list[tuple[object, str, Resume]] = []
        self._tried = 0  # the lines of `_lines` in the `try` of the blocks (`_text`)
        self._write()
        #: The source, each name of the generated code marked with `SIGIL` (`_scaffold`)
        self.code = self._text()
        #: `code` without its comments: the same for states that differ only in them
        self.shape = "\n".join(line for line in self.code.split("\n")
                               if not line.lstrip().startswith("#"))
        self.source = (self.code.replace(SIGIL, "") if not self._marked else "\n".join(
            line if line.lstrip().startswith("#") else line.replace(SIGIL, "")
            for line in self.code.split("\n")))

    def _write(self) -> None:
        ended = not self._checks_and_running()
        self._tried = len(self._lines)  # the lines so far: in the `try` (`_text`)
        if ended:
            return  # an eps: nothing after it runs
        self._line(1, "$children = $instance.children")
        self._line(1, "if $children:")
        self._line(2, "$generation = $triggers.generation")
        # `process`, written out; a child's step never changes its owner's children
        self._line(2, "for $child in $children:")
        self._line(3, "$plan = $child.plan  # None since it entered another state")
        self._line(3, "if $plan is None or $plan.generation != $generation:")
        self._line(4, "$plan = $prepare($child)")
        # `step` is a slot holding a function: read, then called (`plan.step(child)` would
        # load it as a method would be, the generic way)
        self._line(3, "$child_step = $plan.step")
        self._line(3, "$child_step($child)")

    def _checks_and_running(self) -> bool:
        """Write the checks and the running block out; False after an eps."""
        pending: list[Check] = []  # consecutive checks left to the general code
        for number, check in enumerate(self._plan.checks):
            if not self._inline(check):
                pending.append(check)
                continue
            self._general(pending, number - len(pending))
            pending = []
            if not self._check(number, check):
                return False
        self._general(pending, len(self._plan.checks) - len(pending))
        self._running()
        self._flush(1)
        return True

    def _text(self) -> str:
        globals_depth = len(self._chain) - 1
        body = "\n".join(self._lines)  # (what `_handler` adds names no name of `_HOT`)
        # What the step reads more than once a run, and the globals' scope, as parameters
        # with their values as defaults: bound once, read as locals (a global read costs
        # more), never passed (a step is called with its instance alone).
        bound = [f"${name}=${name}" for name in _HOT if f"${name}" in body]
        if globals_depth in self.depths:
            bound.append(f"$S{globals_depth}=$S")
        # No block runs when a step starts: a root's is called by `Interpreter.step`, which
        # no block can call, a child's after its owner's blocks closed their windows.
        head = [f"def $step({', '.join(['$instance', *bound])}):",
                "    $path = $instance.path"]
        inner = sorted(depth for depth in self.depths if depth < globals_depth)
        if len(inner) > 1:
            head.append("    $scopes = $instance.scopes")
        for depth in inner:
            head.append(f"    $S{depth} = " + (f"$scopes[{depth}]" if len(inner) > 1 else
                                              f"$instance.scopes[{depth}]"))
        lines = self._lines
        if self._blocks:
            lines = ["    try:", *("    " + line for line in lines[:self._tried]),
                     *self._handler(), *lines[self._tried:]]
        return "\n".join([*head, *lines, ""])

    def _handler(self) -> list[str]:
        """The one handler of a step's reading blocks (`_block`), around its checks and
        running block (`resume` tells a block's failure from anything else)."""
        self._constant("RESUME", (MANGLE if self.inlined else "", tuple(self._resumes)))
        return [
            "    except $BaseException as $error:  # KeyboardInterrupt, SystemExit too",
            "        $window = $guard.window  # the run of the block that raised, if one did",
            # Closed before any call: an interrupt delivered in the window (the block
            # failed before it struck) may strike at the first call, which must be in a `try`.
            "        $guard.window = None",
            "        while $guard.pending:  # settled here (as `BlockGuard.close` does)",
            "            try:",
            "                $guard.settle()",
            "            except $BlockInterrupted:  # it struck just now: settle it again",
            "                pass",
            "        return $resume($instance, $error, $window, $RESUME, $locals())",
        ]

    def _line(self, indent: int, text: str) -> None:
        self._lines.append("    " * indent + text)

    def _comment(self, text: str) -> None:
        """A comment line (at indent 1) naming a block or a transition: its text as it is."""
        self._marked = self._marked or SIGIL in text
        self._line(1, "# " + text)

    def _constant(self, name: str, value: object) -> str:
        self.constants[name] = value
        return SIGIL + name

    def _span(self, key: object, item: Block | Transition) -> str:
        """The name of `item`'s span (what a success clears the problems of)."""
        return self._constant(f"C{key}", item.span)

    def _scope(self, name: str) -> str | None:
        """`S<depth>`, the scope that holds variable `name` in this layout, or None."""
        for depth, scope in enumerate(self._chain):
            if name in scope:
                self._scope_at(depth)
                return f"$S{depth}"
        return None

    def _scope_at(self, depth: int) -> None:
        if depth not in self.depths:
            self.depths.append(depth)

    def _function(self, part: CodeType) -> str:
        self.parts.append(part)
        return f"$F{len(self.parts) - 1}"

    def _reread(self, indent: int) -> None:
        """Other code may have run here (after a `_flush`): the next block starts at a
        fresh timer read."""
        if self._fresh:
            self._line(indent, f"$t{self._clock} = $p = $timer()")

    def _flush(self, indent: int) -> None:
        """Before other code can run: warn of the blocks not checked yet that were slow
        (the last timer read, `t<n>`, is the start of the next block)."""
        unchecked = self._unchecked_blocks()
        if unchecked is None:
            return
        read = f"$t{self._clock}"
        self._line(indent, f"if {read} - $p > $BUDGET_S:  # one of them may have been slow")
        self._line(indent + 1, f"{read} = $p = $slow($path, $p, {unchecked}, {read})")

    def _unchecked_blocks(self) -> str | None:
        """The blocks not checked yet, as `slow`'s `blocks` and `runs`; None for none."""
        parts = self._unchecked_parts()
        if parts is None:
            return None
        blocks = self._constant("U" + "_".join(key for key, _, _ in self._unchecked), parts[0])
        return f"{blocks}, {parts[1]}"

    def _unchecked_parts(self) -> tuple[tuple[tuple[Block, str], ...], str] | None:
        """The blocks not checked yet (each with its name) and the code of their runs."""
        if not self._unchecked:
            return None
        assert self._fresh  # anything else ran after a flush that emptied the list
        unchecked = self._unchecked
        # one after the other: each ends at the read the next starts at (`_block`)
        assert all(end == after[1] for (_, _, end), after in zip(unchecked[:-1], unchecked[1:],
                                                                   strict=True))
        keys = [key for key, _, _ in unchecked]
        blocks = tuple((self.constants[f"B{key}"], self.constants[f"W{key}"]) for key in keys)
        return blocks, "(" + "".join(f"$w{key}," for key in keys) + ")"

    def _fire(self, indent: int, fire: str) -> None:
        self._flush(indent)
        self._line(indent, fire)

    # -- checks ----------------------------------------------------------------------------

    def _inline(self, check: Check) -> bool:
        """Is `check` written out here (else `Triggers.first` makes it)?"""
        _, what, data, _, _, reads = check
        if what in (OWN_EVENT, INLINE):
            return reads is not None
        if what == ONTIME_VARIABLE:
            return self._scope(data) is not None
        if what == ONTIME:
            return data is not None
        return what == EPS

    def _general(self, checks: list[Check], number: int) -> None:
        """Leave `checks` (the first is check `number`) to `Triggers.first`."""
        if not checks:
            return
        name = self._constant(f"G{number}", tuple(checks))
        self._flush(1)
        self._unchecked = []
        self._line(1, f"$transition = $first($instance, {name})")
        self._line(1, "if $transition is not None:")
        self._line(2, "return $fire($instance, $transition)")
        self._fresh = False

    def _check(self, number: int, check: Check) -> bool:
        """Write one check out; False after an eps (it always fires)."""
        transition, what, data, where, _, reads = check
        self._constant(f"T{number}", transition)
        target = self._constant(f"D{number}", self._states[transition.target])
        label = self._constant(f"A{number}", transition.label(self._plan.state.name))
        fire = f"return $transit($instance, {target}, {label})"
        if what == EPS:
            self._fire(1, fire)
            return False
        if what in (ONTIME, ONTIME_VARIABLE):
            self._ontime(number, check, fire)
            return True
        block = data.block if what == OWN_EVENT else data
        self._comment(f"{where}, for {transition.label()!r}")
        self._block(f"{number}", block, where, reads, "$value = ",
                    self._plan.checks[number + 1:])
        # `Triggers.judge`, written out for a boolean; False, the usual value, tested first
        self._line(1, "if $value is False:")
        self._line(2, "if $reported:")
        self._line(3, f"$succeeded({self._span(number, block)}, $path)")
        # True (a success, `_flush`, the transition) or anything else (`_flush`,
        # `Triggers.judge`, the transition if it says so, else a fresh read): one call
        end = f"$t{self._clock}"
        unchecked = self._unchecked_parts()
        assert unchecked is not None  # this block's, at least
        blocks, runs = unchecked
        event = self._constant(f"J{number}", (block, self.constants[f"D{number}"],
                                              self.constants[f"A{number}"], blocks))
        self._line(1, "else:")
        self._line(2, f"{end} = $p = $judged({event}, $instance, $value, $p, {end}, {runs})")
        self._line(2, f"if {end} is None:")
        self._line(3, "return")
        return True

    def _ontime(self, number: int, check: Check, fire: str) -> None:
        transition, what, data, _, _, _ = check
        self._comment(f"ontime of {transition.label()!r}")
        indent = 1
        if what == ONTIME:
            limit = self._constant(f"M{number}", data)
        else:  # a variable: a plain number is compared here, anything else in `first`
            limit = "$limit"
            self._line(1, "try:  # not `.get`: no call when it is there, as it almost always is")
            self._line(2, f"$limit = {self._scope(data)}[{data!r}]")
            self._line(1, "except $KeyError:")
            self._line(2, "$limit = $MISSING")
            self._line(1, "if not (($type($limit) is $int or $type($limit) is $float)"
                          " and 0 <= $limit <= 1e300):")
            self._flush(2)
            self._line(2, f"if $first($instance, {self._constant(f'P{number}', (check,))}):")
            self._line(3, fire)
            self._reread(2)
            self._line(1, "else:")
            indent = 2
        self._line(indent, "if $reported:")
        self._line(indent + 1, f"$succeeded({self._span(number, transition)}, $path)")
        self._line(indent, "$frozen = $times.frozen_at  # `now()`, written out")
        self._line(indent, "if ($clock_now() if $frozen is None else $frozen) - $times.offset - "
                           f"$instance.entered_at >= {limit}:")
        self._fire(indent + 1, fire)

    # -- blocks ----------------------------------------------------------------------------

    def _block(self, key: str, block: Block, where: str,
               reads: tuple[tuple[str, int], ...], result: str,
               after: tuple[Check, ...] | None) -> str:
        """Write out running a reading block as `Evaluator.run_kept` does, the window opened
        and closed as `BlockGuard` says. A failure or an interrupt (one that struck as the
        window closed too) is left to the step's one handler (`_handler`): `resume` reports
        it and does the rest of the step as `interpret` does (the checks `after` it, then
        the state's running block and children; None after the running block: its
        children). An overrun is reported by `slow` at the next `_flush`. What follows at
        indent 1 runs after a success, with the block's value in `value` (when `result`
        names it). Returns the block's name."""
        name = self._constant(f"B{key}", block)
        self._constant(f"W{key}", where)
        marker = (where, block.span.line, block.span.column)
        self._constant(f"I{key}", marker)
        if not self._fresh:
            self._line(1, f"$t{self._clock} = $p = $timer()")
            self._unchecked = []
        start = f"$t{self._clock}"
        self._clock += 1
        end = f"$t{self._clock}"
        self._blocks += 1
        # what `resume` needs, found by the run's first item (this block's `I`, by identity)
        keys = [key for key, _, _ in self._unchecked]
        self._resumes.append((marker, f"w{key}", (block, after, self._plan, tuple(
            (self.constants[f"B{key}"], self.constants[f"W{key}"]) for key in keys),
            tuple(f"w{key}" for key in keys))))
        self._line(1, f"$w{key} = $guard.window = ($I{key}, $path, {start})")
        if not self._inline_block(block, result):
            for variable, depth in reads:
                self._scope_at(depth)
                self._line(1, f"$N[{variable!r}] = $S{depth}[{variable!r}]")
            self._call(block, result)
        self._line(1, "$guard.window = None")
        self._line(1, "if $guard.pending and $guard.settle():")
        self._line(2, "raise $BlockInterrupted  # it struck as the window closed")
        self._line(1, f"{end} = $timer()")
        self._unchecked.append((key, start, end))
        self._fresh = True
        return name

    def _inline_block(self, block: Block, result: str) -> bool:
        """Write the block's statements out here, when they can be (`inline_text`;
        those of one file per step, the step's), each variable read from its scope."""
        inline = self._inlines(block)
        if inline is None:
            return False
        part = block.code.tail if block.code.tail is not None else block.code.body
        assert part is not None
        if self.inlined and part.co_filename != self.filename:
            return False
        self.filename = part.co_filename
        scopes: dict[str, int] = {}
        for name in sorted(inline.names):
            for depth, scope in enumerate(self._chain):
                if name in scope:
                    self._scope_at(depth)
                    scopes[name] = depth
                    break
        self._line(1, f"{result}$INLINE{len(self.inlined)}")
        self.inlined.append((part.co_firstlineno, inline, scopes))
        return True

    def _call(self, block: Block, result: str) -> None:
        """Call the block's code, its value (None without a final expression) into `result`
        when that names a variable."""
        whole = self._functions(block)
        if whole is not None:  # one call that returns the value (block_functions.py)
            self._line(1, f"{result}{self._function(whole)}()")
            return
        code = block.code
        if code.body is not None:
            self._line(1, f"{self._function(code.body)}()")
        if code.tail is not None:
            self._line(1, f"{result}{self._function(code.tail)}()")
        elif result:
            self._line(1, f"{result}None")

    def _running(self) -> None:
        plan = self._plan
        running = plan.running
        if running is None:
            return
        where = plan.running_where
        self._comment(where)
        if plan.running_reads is not None:
            self._block("R", running, where, plan.running_reads, "", None)
            self._line(1, "if $reported:")
            self._line(2, f"$succeeded({self._span('R', running)}, $path)")
            return
        name = self._constant("BR", running)
        self._constant("WR", where)
        self._flush(1)
        self._unchecked = []
        run = "$run_kept" if plan.running_simple else "$run"
        self._line(1, f"$ok, $value = {run}({name}, $instance, $WR)")
        self._line(1, "if $ok and $reported:")
        self._line(2, f"$succeeded({self._span('R', running)}, $path)")


#: Where a block's text stands in a line of a compiled step: (start, end) in the step's
#: line, (start, end) in the block's text, and whether the text is the block's as it stands
#: (else it is a variable read as `S<depth>[name]`, at the name's position).
Segment = tuple[int, int, int, int, bool]
#: A code unit's position: (line, end line, column, end column), columns None or both set.
Position = tuple[int, int, int | None, int | None]
#: The generated code's lines, names prefixed, and its blocks' placeholders (`INLINE<n>`,
#: in order): the line's index, its indent, does it assign the block's value?
Scaffold = tuple[list[str], list[tuple[int, str, bool]]]
#: What `_moved` read of a code object, by its id: its runs of code units on blocks'
#: lines (as `co_lines` gives them) and its units' positions up to the last of them.
Known = dict[int, tuple[list[tuple[int, int, int | None]],
                        list[tuple[int | None, int | None, int | None, int | None]]]]
#: An event a compiled step runs: its block, its transition's target and label, the
#: blocks not checked yet when it ends (itself the last), each with its name.
Judged = tuple[Block, State, str, tuple[tuple[Block, str], ...]]
#: What `StepCompiler.resume` does after a reading block failed: the block, the checks
#: after it (None after the running block: only the children are left), the plan, and the
#: blocks before it not checked yet (each with its name) with the names of their runs.
Resume = tuple[Block, "tuple[Check, ...] | None", StatePlan, tuple[tuple[Block, str], ...],
               tuple[str, ...]]
_HOLE_LINE = re.compile(r"( *)(\$value = )?\$INLINE(\d+)")


def _prefix(inlined: list[tuple[int, Inline, dict[str, int]]]) -> str:
    """A prefix for the generated code's names that no text of the blocks written out
    holds: a name of theirs never meets one of the generated code."""
    prefix, number = "_lrp_", 0
    while any(prefix.encode() in inline.text for _, inline, _ in inlined):
        number += 1
        prefix = f"_lrp{number}_"
    return prefix


def _scaffold(code: str, prefix: str) -> Scaffold:
    """The generated code of a step (`_Writer.code`) as lines, every name it binds or reads
    prefixed (and the names its comments hold: they stay comments, which the compiler
    skips), and where each block's placeholder is (its line left empty)."""
    lines = code.replace(SIGIL, prefix).split("\n")
    holes: dict[int, tuple[int, str, bool]] = {}
    at = code.find("$INLINE")
    while at >= 0:  # found as text (a regular expression tries every position)
        start = code.rfind("\n", 0, at) + 1
        end = code.find("\n", at)
        end = len(code) if end < 0 else end
        hole = _HOLE_LINE.fullmatch(code, start, end)  # no comment is one (it has a `#`)
        if hole is not None:
            index = code.count("\n", 0, start)
            holes[int(hole[3])] = (index, hole[1], hole[2] is not None)
            lines[index] = ""
        at = code.find("$INLINE", end)
    return lines, [holes[number] for number in range(len(holes))]


def _hole(inline: Inline, scopes: dict[str, int], indent: str, assign: bool,
          prefix: str, spelt: dict[str, str]) -> tuple[str, list[Segment]]:
    """The line that takes the place of a block's placeholder: the block's text, its last
    statement's value assigned to `value` when `assign`, its variables read as
    `S<depth>[name]`, and when it can be (`Inline.renamable`) its other names and its
    attributes spelt `<prefix>_<n>` (by `spelt`, which gets the names it lacks); with
    where the block's text stands in it."""
    text = inline.text
    pieces = [indent.encode()]
    segments: list[Segment] = []
    at, column = 0, len(indent)  # in the block's text, in the line

    def copy(upto: int) -> None:
        nonlocal at, column
        if upto > at:
            pieces.append(text[at:upto])
            segments.append((column, column + upto - at, at, upto, True))
            column += upto - at
            at = upto

    def insert(made: str, start: int, end: int) -> None:
        nonlocal column
        data = made.encode()
        pieces.append(data)
        if start >= 0:
            segments.append((column, column + len(data), start, end, False))
        column += len(data)

    assigned = not assign
    renamed = inline.renamable
    names: Iterator[tuple[int, int, str, bool]] = (
        (start, end, name, True) for start, end, name in inline.reads)
    if renamed:
        names = iter(sorted((*names, *((start, end, name, False)
                                      for start, end, name in inline.attributes))))
    for start, end, name, read in names:
        if not assigned and start >= inline.last:
            copy(inline.last)
            insert(f"{prefix}value = ", -1, -1)
            assigned = True
        depth = scopes.get(name) if read else None
        if depth is not None:
            made = f"{prefix}S{depth}[{name!r}]"
        elif renamed:
            made = spelt.get(name) or spelt.setdefault(name, f"{prefix}_{len(spelt)}")
        else:
            continue
        copy(start)
        insert(made, start, end)
        at = end
    if not assigned:
        copy(inline.last)
        insert(f"{prefix}value = ", -1, -1)
    copy(len(text))
    return b"".join(pieces).decode("utf-8"), segments


def _column(segments: list[Segment], column: int, end: bool) -> int | None:
    """Where a start (or `end`) `column` of a step's line stands in the block's text."""
    for start, stop, first, last, plain in segments:
        if (start < column <= stop) if end else (start <= column < stop):
            return column - start + first if plain else (last if end else first)
    return None


def _moved(code: CodeType, moves: dict[int, tuple[int, list[Segment]]],
           prefix: str, spelt: dict[str, str], known: Known) -> CodeType:
    """`code` (nested code included) with each position on a block's line (`moves`: by
    line, the block's line and segments) moved to where it is in the block, every other
    position removed, its names spelt as `spelt` says (their spelling in the blocks, by the
    one compiled), and its names' prefix made `MANGLE`. `known` keeps what is read of
    `code` here (the same for every call with the same `code` and lines in `moves`)."""
    first = moves[code.co_firstlineno][0] if code.co_firstlineno in moves else 1
    runs: list[tuple[Position | None, int]] = []  # each code unit's position, as runs
    done = 0  # code units given a position so far
    read = known.get(id(code))
    if read is None:
        # Only the runs of code units on a block's line are looked at: the generated
        # code's between them (most of it) get no position, as one run.
        lines = [line for line in code.co_lines() if line[2] in moves]
        # up to the last block's (each costs a tuple made)
        read = known[id(code)] = (lines, list(islice(code.co_positions(), lines[-1][1] // 2))
                                  if lines else [])
    lines, positions = read
    for start, end, number in lines:
        start, end = start // 2, end // 2
        if start > done:
            runs.append((None, start - done))
        done = end
        assert number is not None  # a line in `moves`
        moved, segments = moves[number]
        seen: tuple[int | None, int | None, int | None, int | None] | None = None
        position: Position | None = None
        count = 0  # code units at `position` since `seen` changed
        for unit in positions[start:end] + [None]:  # None: the end
            if unit == seen:  # an instruction's caches share its position
                count += 1
                continue
            if count:
                if runs and runs[-1][0] == position:
                    runs[-1] = (position, runs[-1][1] + count)
                else:
                    runs.append((position, count))
            if unit is None:
                break
            seen, count = unit, 1
            _, end_line, column, end_column = unit
            if end_line != number:
                position = None
            elif column is None or end_column is None:
                position = (moved, moved, None, None)
            else:
                begin = _column(segments, column, False)
                stop = _column(segments, end_column, True)
                position = (None if begin is None or stop is None else
                            (moved, moved, begin, stop))
    units = len(code.co_code) // 2
    if units > done:
        runs.append((None, units - done))
    table = bytearray()
    _encode(table, runs, first)
    size = len(prefix)

    def names(found: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(spelt.get(name) or (MANGLE + name[size:]) if name.startswith(prefix)
                     else name for name in found)

    consts = tuple(_moved(const, moves, prefix, spelt, known) if isinstance(const, CodeType)
                   else const for const in code.co_consts)
    return code.replace(
        co_firstlineno=first, co_linetable=bytes(table), co_consts=consts,
        co_names=names(code.co_names), co_varnames=names(code.co_varnames),
        co_cellvars=names(code.co_cellvars), co_freevars=names(code.co_freevars),
        co_name=names((code.co_name,))[0], co_qualname=code.co_qualname.replace(prefix, MANGLE))


_NOWHERE = bytes([0xFF])  # a location table entry: 8 code units without a position


def _encode(table: bytearray, runs: list[tuple[Position | None, int]], line: int) -> None:
    """Append to `table` (CPython 3.11's `co_linetable`, Objects/locations.md) the entries
    giving each code unit its position (`runs`: a position, or None for no location, and
    how many consecutive code units have it), from `line`, the line of the entry before."""
    for position, count in runs:
        if position is None:  # 15: no location, 8 code units at most an entry
            table += _NOWHERE * (count // 8)
            if count % 8:
                table.append(0xF8 | (count % 8 - 1))
            continue
        start, end, column, end_column = position
        while count > 0:
            size = min(count, 8) - 1
            count -= size + 1
            if column is None or end_column is None:
                table.append(0xE8 | size)  # 13: a line, no columns
                _signed(table, start - line)
            else:
                table.append(0xF0 | size)  # 14: the long form
                _signed(table, start - line)
                _varint(table, end - start)
                _varint(table, column + 1)
                _varint(table, end_column + 1)
            line = start


def _varint(table: bytearray, value: int) -> None:
    while value >= 64:
        table.append(64 | (value & 63))
        value >>= 6
    table.append(value)


def _signed(table: bytearray, value: int) -> None:
    _varint(table, (-value << 1) | 1 if value < 0 else value << 1)
