"""Compiling the Python inside ``[ ]`` blocks, with positions that point into the `.lrp` file.

Indentation is relative: the text right after ``[`` counts as indented to its column, then
the common indentation is removed. The block's value is its last statement when that is an
expression, so a block compiles to a statement part and an expression part.
"""

from __future__ import annotations

import ast
import dis
import re
import warnings
from functools import lru_cache
from types import CodeType
from typing import NamedTuple

from .errors import LRPSyntaxError
from .positions import origin
from .syntax import Block, Code, Machine, Program, State


def dedent_block(text: str, first_column: int) -> tuple[str, int]:
    """Dedent block text whose first character sits at 0-based `first_column`.

    Returns the dedented text and the number of columns removed from each line.
    """
    if "\n" not in text and "\t" not in text:
        stripped = text.lstrip()
        return stripped, first_column + len(text) - len(stripped)
    lines = text.split("\n")
    lines[0] = " " * first_column + lines[0]
    lines = [line.expandtabs(8) for line in lines]
    indents = [len(line) - len(line.lstrip()) for line in lines if line.strip()]
    common = min(indents) if indents else 0
    dedented = "\n".join(line[common:] if line.strip() else "" for line in lines)
    return dedented, common


def _normalize(dedented: str) -> str:
    """The text Python sees, without trailing blanks: what comparing two versions uses."""
    if "\n" not in dedented:
        return dedented.strip()
    return "\n".join(line.rstrip() for line in dedented.strip("\n").split("\n")).strip()


_TOP_STORES = {"STORE_NAME", "DELETE_NAME"}
_NESTED_STORES = {"STORE_GLOBAL", "DELETE_GLOBAL"}
_OPAQUE = {"globals", "vars", "locals", "exec", "eval", "__import__"}


def assigned_names(*codes: CodeType | None) -> frozenset[str] | None:
    """The names top-level code can bind in the block's namespace, or None when it might
    bind any (it calls ``globals()``, ``exec`` and the like)."""
    found: set[str] = set()
    pending = [(code, True) for code in codes if code is not None]
    while pending:
        code, top = pending.pop()
        if _OPAQUE & set(code.co_names):
            return None
        stores = _TOP_STORES if top else _NESTED_STORES
        for instruction in dis.get_instructions(code):
            if instruction.opname in stores:
                found.add(instruction.argval)
        pending.extend((const, False) for const in code.co_consts if isinstance(const, CodeType))
    return frozenset(found)


# Blocks are compiled under a file name no file can have: for a syntax error CPython re-reads
# the offending line from the file it is told the code came from (and converts the offset with
# that line), which for a real .lrp file is line k of the program, not line k of the block.
# The code objects get the program's file name afterwards (`_relocate`).
_UNOPENABLE = ""


Warnings = tuple[tuple[str, int, int], ...]


class _Compiled(NamedTuple):
    body: CodeType | None
    tail: CodeType | None
    warnings: Warnings
    assigns: frozenset[str] | None
    normalized: str


@lru_cache(maxsize=8192)
def _compile_at_line_one(dedented: str) -> _Compiled:
    """Compile dedented block text as if it started on line 1 (cached: edits recompile little),
    with what depends on the text alone: the names it assigns and its normalised text.

    Python's compile warnings are captured, not printed: each with its line and column in
    the dedented text (see `_locate_warnings`).
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        body, tail = _compile_quietly(dedented)
    found = _locate_warnings(dedented, caught) if caught else ()
    return _Compiled(body, tail, found, assigned_names(body, tail), _normalize(dedented))


def _locate_warnings(dedented: str, caught: list[warnings.WarningMessage]) -> Warnings:
    """Positions for captured warnings. Python gives only a line; compiled again with just
    that warning turned into an error, it raises it as a SyntaxError with its column."""
    found: list[tuple[str, int, int]] = []
    for warning in caught:
        text = str(warning.message)
        line = warning.lineno or 1
        indent = _nth_line(dedented, line)
        column = len(indent) - len(indent.lstrip())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            warnings.filterwarnings("error", message=re.escape(text), category=warning.category)
            try:
                _compile_quietly(dedented)
            except SyntaxError as error:
                line, column = error.lineno or line, _block_column(error, dedented)
            except Exception:  # a warning of another kind, raised as itself: no column
                pass
        found.append((f"{warning.category.__name__}: {text}", line, column))
    return tuple(dict.fromkeys(found))


def _compile_quietly(dedented: str) -> tuple[CodeType | None, CodeType | None]:
    tree = ast.parse(dedented, filename=_UNOPENABLE, mode="exec")
    body_statements = list(tree.body)
    tail: CodeType | None = None
    if body_statements and isinstance(body_statements[-1], ast.Expr):
        last = body_statements.pop()
        assert isinstance(last, ast.Expr)
        expression = ast.Expression(last.value)
        tail = compile(expression, _UNOPENABLE, "eval")
    body: CodeType | None = None
    if body_statements:
        body = compile(ast.Module(body_statements, type_ignores=[]), _UNOPENABLE, "exec")
    return body, tail


def _relocate(code: CodeType, delta: int, filename: str) -> CodeType:
    """The code object, nested code included, moved by `delta` lines into file `filename`."""
    consts = tuple(
        _relocate(const, delta, filename) if isinstance(const, CodeType) else const
        for const in code.co_consts
    )
    return code.replace(co_firstlineno=code.co_firstlineno + delta, co_consts=consts,
                        co_filename=filename)


def _nth_line(text: str, number: int) -> str:
    """Line `number` (1-based) of `text`, or an empty string past its end."""
    lines = text.split("\n")
    return lines[number - 1] if 0 < number <= len(lines) else ""


def _block_column(error: SyntaxError, dedented: str) -> int:
    """The 0-based character column of `error` in its line of the dedented block text."""
    line = _nth_line(dedented, error.lineno or 1)
    if isinstance(error, IndentationError) and line.strip():
        return len(line) - len(line.lstrip())  # the statement that is mis-indented
    offset = max((error.offset or 1) - 1, 0)
    if error.text is None:  # raised by the compiler: the offset counts UTF-8 bytes
        offset = len(line.encode("utf-8")[:offset].decode("utf-8", "ignore"))
    return offset


def source_column(source: str, line: int, expanded: int) -> int:
    """The 1-based character column, in `line` of `source`, of 0-based column `expanded`
    counted with tabs expanded to 8 (as dedenting counts): what editors call the column."""
    text = _nth_line(source, line)
    width = 0
    for index, char in enumerate(text):
        following = (width // 8 + 1) * 8 if char == "\t" else width + 1
        if following > expanded:
            return index + 1
        width = following
    return len(text) + 1 + max(expanded - width, 0)


def compile_block(
    text: str, line: int, first_column: int, *, filename: str, source: str
) -> Code:
    """Compile a block whose text starts at 1-based `line`, 0-based `first_column`.

    Raises `LRPSyntaxError` at the real position in the file for Python syntax errors: the
    character column in the `.lrp` line, computed from the block's own text.
    """
    dedented, removed = dedent_block(text, first_column)
    try:
        compiled = _compile_at_line_one(dedented)
    except SyntaxError as error:
        error_line = (error.lineno or 1) + line - 1
        error_column = source_column(source, error_line, _block_column(error, dedented) + removed)
        kind = type(error).__name__
        message = f"Python {kind} in block: {error.msg}"
        hint = None
        if isinstance(error, IndentationError):
            hint = (
                "a block's lines are indented relative to the text right after '[': align "
                "later lines under the first statement, or start the block on a new line"
            )
        raise LRPSyntaxError(
            message, error_line, error_column, filename=filename, source=source, hint=hint
        ) from None
    except RecursionError:  # Python's compiler gives up on absurdly nested expressions
        raise LRPSyntaxError(
            "Python code in block is nested too deeply to compile", line, first_column + 1,
            filename=filename, source=source,
        ) from None
    except ValueError as error:  # e.g. a NUL byte in the source
        raise LRPSyntaxError(
            f"invalid Python in block: {error}", line, first_column + 1,
            filename=filename, source=source,
        ) from None
    shift = line - 1
    body, tail = compiled.body, compiled.tail
    return Code(
        body=_relocate(body, shift, filename) if body is not None else None,
        tail=_relocate(tail, shift, filename) if tail is not None else None,
        column_offset=removed,
        normalized=compiled.normalized,
        assigns=compiled.assigns,
        warnings=compiled.warnings,
    )


def block_warnings(block: Block, source: str) -> list[tuple[str, int, int]]:
    """Python's compile warnings for a block, as (message, line, column) in the `.lrp` file
    `source` (1-based line and character column)."""
    found = []
    for message, relative_line, column in block.code.warnings:
        line = block.span.line + relative_line - 1
        found.append((message, line,
                      source_column(source, line, column + block.code.column_offset)))
    return found


def program_blocks(program: Program, *, states: bool = True) -> list[Block]:
    """Every block of the program, in no particular order (without the states' blocks when
    `states` is false)."""
    found = [var.init for var in program.variables]
    for machine in program.all_machines():
        found.extend(machine_blocks(machine, nested=False, states=states))
    return found


def machine_blocks(machine: Machine, *, nested: bool = True, states: bool = True
                   ) -> list[Block]:
    """The blocks of a machine (of its nested machines too, with `nested`; without its
    states' blocks when `states` is false)."""
    found = [var.init for var in machine.variables]
    found.extend(event.block for event in machine.events)
    found.extend(t.trigger for t in machine.transitions if isinstance(t.trigger, Block))
    if states or nested:
        for state in machine.states:
            if states:
                found.extend(state_blocks(state))
            if nested:
                for inner in state.machines:
                    found.extend(machine_blocks(inner, states=states))
    return found


def state_blocks(state: State) -> list[Block]:
    """The onentry, running and onexit blocks of a state (not of its nested machines)."""
    found = [item for item in state.onentry if isinstance(item, Block)]
    found.extend(block for block in (state.running, state.onexit) if block is not None)
    return found


def warned(block: Block) -> bool:
    """Has Python compile warnings for `block`? (Read from the block the parser made: a
    function of its text, so the same for its moved copies, which are not moved to ask.)"""
    return bool(origin(block).code.warnings)


def has_warnings(state: State) -> bool:
    """Has one of the state's own blocks Python warnings? (Read from the state the parser
    made: a function of the blocks' texts, so the same for its moved copies.)"""
    return any(type(item) is Block and warned(item)
               for item in (state.running, state.onexit, *state.onentry))
