"""Linking a program with the modules it imports: ``(import 'path.lrp')`` and ``(export ...)``.

`load(path)` parses a file and every module it imports (paths relative to the importing
file), and links them into one `Program`: the modules' machines (exported and private) become
top-level machines, their globals become globals, their top-level spawns are dropped; every
span of a module names its file. Errors name the right file and place: a missing module, an
import cycle (listing it), a syntax error inside a module, an export of a missing machine, a
spawn of another module's private machine, a name declared twice (both places).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from typing import Any

from .errors import Codes, LRPSyntaxError, Span
from .lexer import normalize_newlines
from .parser import parse
from .syntax import Code, Machine, Module, Program, Spawn, Var

Reader = Callable[[str], str]


def read_file(path: str) -> str:
    """A module's text (UTF-8, a leading byte-order mark dropped)."""
    with open(path, encoding="utf-8-sig") as stream:
        return stream.read()


def load(path: str, read: Reader = read_file) -> Program:
    """Parse the program in file `path` and link it with its modules (see `link`)."""
    return link(parse(read(path), path), read)


def link(program: Program, read: Reader = read_file) -> Program:
    """`program` with the modules it imports linked in; the program itself when it imports
    nothing. Raises `LRPSyntaxError` naming the file and place of the problem."""
    if not program.imports:
        return program
    linker = _Linker(read)
    linker.visit(program, [program.filename])
    return linker.merged(program)


def _place(span: Span, program: Program) -> str:
    return f"{program.file_of(span)}:{span.line}:{span.column}"


def _error(message: str, span: Span, program: Program, code: str,
           hint: str | None = None) -> LRPSyntaxError:
    width = span.end_column - span.column if span.end_line == span.line else 1
    source = program.source
    return LRPSyntaxError(message, span.line, span.column, filename=program.file_of(span),
                          source=source, width=max(width, 1), hint=hint, code=code)


class _Linker:
    def __init__(self, read: Reader) -> None:
        self.read = read
        self.loaded: dict[str, Program] = {}  # by resolved file name, dependencies first
        self.imported: dict[str, list[str]] = {}  # file -> files it imports directly

    def visit(self, program: Program, stack: list[str]) -> None:
        direct: list[str] = []
        for clause in program.imports:
            base = os.path.dirname(program.filename)
            path = os.path.normpath(os.path.join(base, clause.path))
            direct.append(path)
            if path in stack:
                cycle = " -> ".join([*stack[stack.index(path):], path])
                raise _error(f"import cycle: {cycle}", clause.path_span, program,
                             Codes.IMPORT_CYCLE, "a module cannot import itself, directly or "
                             "through the modules it imports")
            if path in self.loaded:
                continue
            try:
                text = self.read(path)
            except (OSError, UnicodeDecodeError) as problem:
                reason = "no such file" if isinstance(problem, FileNotFoundError) else (
                    getattr(problem, "strerror", None) or str(problem))
                raise _error(f"cannot import '{clause.path}': {reason} ({path})",
                             clause.path_span, program, Codes.MISSING_MODULE) from None
            module = _stamp(parse(normalize_newlines(text), path), path)
            self.visit(module, [*stack, path])
            self._check_exports(module)
            self.loaded[path] = module
        self.imported[program.filename] = direct

    def _check_exports(self, module: Program) -> None:
        names = [m.name for m in module.machines]
        for clause in module.exports:
            for name, span in zip(clause.names, clause.name_spans, strict=True):
                if name not in names:
                    hint = (f"machines of this module: {', '.join(names)}" if names
                            else "this module declares no machines")
                    raise _error(f"export of unknown machine '{name}'", span, module,
                                 Codes.MISSING_EXPORT, hint)

    def merged(self, program: Program) -> Program:
        modules = list(self.loaded.values())
        everything = [*modules, program]
        variables: dict[str, tuple[Var, Program]] = {}
        machines: dict[str, tuple[Machine, Program]] = {}
        for part in everything:
            for var in part.variables:
                self._unique(variables, "global", var.name, var, part)
            for machine in part.machines:
                self._unique(machines, "machine", machine.name, machine, part)
        exports = {m.filename: tuple(n for e in m.exports for n in e.names) for m in modules}
        for part in everything:
            self._check_privacy(part, exports, machines)
        return dataclasses.replace(
            program,
            variables=tuple(v for v, _ in variables.values()),
            machines=tuple(m for m, _ in machines.values()),
            modules=tuple(Module(m.filename, m.source, exports[m.filename]) for m in modules),
        )

    @staticmethod
    def _unique(seen: dict[str, tuple[Any, Program]], kind: str, name: str, node: Any,
                part: Program) -> None:
        first = seen.get(name)
        if first is not None:
            span = node.name_span or node.span
            earlier = first[0].name_span or first[0].span
            raise _error(
                f"{kind} '{name}' is declared twice: at {_place(earlier, first[1])} and at "
                f"{_place(span, part)}", span, part, Codes.DUPLICATE_NAME,
                "a module's machines and globals share one namespace with the program "
                "importing it: rename one of them")
        seen[name] = (node, part)

    def _check_privacy(self, part: Program, exports: dict[str, tuple[str, ...]],
                       machines: dict[str, tuple[Machine, Program]]) -> None:
        """A program may spawn its own top-level machines and those its direct imports
        export; a module's other machines are private to it."""
        visible = {m.name for m in part.machines}
        for path in self.imported.get(part.filename, []):
            visible.update(exports.get(path, ()))

        def check(spawn: Spawn, nested: set[str]) -> None:
            if spawn.machine in nested or spawn.machine in visible:
                return
            owner = machines.get(spawn.machine)
            if owner is None:
                return  # unknown everywhere: the checker reports it
            module = owner[1].filename
            offered = ", ".join(exports.get(module, ())) or "nothing"
            raise _error(
                f"machine '{spawn.machine}' is private to module '{module}'",
                spawn.machine_span, part, Codes.PRIVATE_MACHINE,
                f"'{module}' exports: {offered}; add '{spawn.machine}' to its (export ...) "
                "to spawn it from here")

        def walk(machine: Machine, nested: set[str]) -> None:
            for state in machine.states:
                inner = nested | {m.name for m in state.machines}
                for item in state.onentry:
                    if isinstance(item, Spawn):
                        check(item, inner)
                for child in state.machines:
                    walk(child, inner)

        for spawn in part.spawns:
            check(spawn, set())
        for machine in part.machines:
            walk(machine, set())


def _stamp(node: Any, file: str) -> Any:
    """A copy of a syntax node with every span naming `file`."""
    kind = type(node)
    if kind in (str, int, bool, type(None), Code):
        return node
    if kind is Span:
        return node._replace(file=file)
    if kind is tuple:
        return tuple(_stamp(item, file) for item in node)
    if not dataclasses.is_dataclass(node) or isinstance(node, type):
        return node
    values = {f.name: _stamp(getattr(node, f.name), file) for f in dataclasses.fields(node)}
    return kind(**values)


__all__ = ["Reader", "link", "load", "read_file"]
