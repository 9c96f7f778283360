"""Running the program's blocks for an interpreter, and reporting what goes wrong (E2, E5).

`BlockRunner` sits between the interpreter (and its triggers) and the `Evaluator`: it picks
the namespace a block runs in (the instance's kept one for a simple block, see
namespaces.py; a fresh one otherwise), and turns a failure, an interrupt or a slow run into
a notification at the block's position (`report`, also for the reading blocks a compiled
step runs itself, see compiled.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..language.blocks import program_blocks
from ..language.syntax import Block, Code, Program
from .evaluator import Evaluator, locate
from .instances import Instance
from .interrupts import BlockInterrupted
from .namespaces import is_reader, is_simple
from .notices import Notices
from .records import NotificationKind as Kind
from .values import describe_exception

Scope = dict[str, Any]


class BlockRunner:
    """Runs blocks on `evaluator`, reporting through `notices`; `program` gives the program
    running now (for the file a block comes from)."""

    def __init__(self, evaluator: Evaluator, notices: Notices,
                 program: Callable[[], Program]) -> None:
        self._evaluator = evaluator
        self._notices = notices
        self._program = program
        self._simple: dict[int, tuple[Code, bool]] = {}  # by id(code): is_simple(code)
        self._fast: bool | None = None  # may reading blocks run fast (`fast`)? None: unknown
        evaluator.report = self.report
        #: `run` for a block known to be `simple` (`Evaluator.run_kept`: one call per block).
        self.run_kept = evaluator.run_kept

    def new_epoch(self) -> None:
        """Variables may have been added or removed (an update, a restart) or the host
        bindings changed: kept namespaces are rebuilt when next used."""
        self._simple = {}
        self._fast = None
        self._evaluator.new_epoch()

    def fast(self) -> bool:
        """May reading blocks run with their variables copied in (compiled.py)?
        Only when no block of the program can leave a function behind (every block is
        simple): then nothing but a block itself assigns a variable while it runs."""
        if self._fast is None:
            self._fast = all(self.simple(block.code) for block in program_blocks(self._program()))
        return self._fast

    def reads(self, code: Code, instance: Instance) -> tuple[tuple[str, int], ...] | None:
        """What a compiled step copies in before `code` runs in an instance laid out as
        `instance` (`Evaluator.reads_of`), or None when `code` cannot run that way (it
        binds a name, or `fast` says no)."""
        if not (is_reader(code) and self.fast()):
            return None
        return self._evaluator.reads_of(code, instance)

    def simple(self, code: Code) -> bool:
        """May `code` run in its instance's kept namespace (`namespaces.is_simple`)?"""
        known = self._simple.get(id(code))
        if known is None or known[0] is not code:
            known = self._simple[id(code)] = (code, is_simple(code))
        return known[1]

    def run(self, block: Block, instance: Instance, where: str) -> tuple[bool, Any]:
        """Run a block in `instance`'s scope; (True, its value), or (False, None) once the
        failure is reported. `where` names it in notifications."""
        if self.simple(block.code):
            return self._evaluator.run_kept(block, instance, where)
        value, failure, spent = self._evaluator.run(block, instance.scopes, where,
                                                    instance.path)
        if failure is None and spent <= self._evaluator.slow_block_ms:
            return True, value
        return self.report(block, instance.path, where, value, failure, spent)

    def act(self, block: Block, instance: Instance, where: str) -> None:
        """An onentry, running or onexit block: run it; a success clears its problems."""
        ok, _ = self.run(block, instance, where)
        if ok and self._notices.reported:
            self._notices.succeeded(block.span, instance.path)

    def run_with(self, block: Block, instance: Instance | None, where: str,
                 scopes: list[Scope] | None = None, globals_: Scope | None = None,
                 ) -> tuple[bool, Any]:
        """`run` in a fresh namespace: for the globals alone (`instance` None), or with
        `scopes` and `globals_` replacing the instance's scopes and the globals (an
        initialiser sees only the variables declared before it, R1)."""
        if scopes is None:
            scopes = instance.scopes if instance is not None else []
        path = instance.path if instance is not None else ""
        value, failure, spent = self._evaluator.run(block, scopes, where, path, globals_)
        if failure is None and spent <= self._evaluator.slow_block_ms:
            return True, value
        return self.report(block, path, where, value, failure, spent)

    def report(self, block: Block, path: str, where: str, value: Any,
                failure: BaseException | None, spent: float) -> tuple[bool, Any]:
        site = block.span
        budget = self._evaluator.slow_block_ms
        if spent > budget:
            self._notices.notify(
                Kind.SLOW_BLOCK, f"slow block: {where} took {spent:.0f} ms "
                f"(budget {budget:.0f} ms)", path, site, site.line, site.column,
                severity="warning",
            )
        if failure is None:
            return True, value
        line, column = locate(failure, block, self._program().file_of(site))
        if isinstance(failure, BlockInterrupted):
            self._notices.notify(
                Kind.INTERRUPTED, f"interrupted: {where} (line {line}) was stopped: "
                f"{self._evaluator.guard.reason}", path, site, line, column, repeat=True,
            )
            return False, None
        kind = Kind.UNKNOWN_NAME if isinstance(failure, NameError) else Kind.EXCEPTION
        self._notices.notify(kind, f"{describe_exception(failure)} (in {where})", path, site,
                             line, column)
        return False, None
