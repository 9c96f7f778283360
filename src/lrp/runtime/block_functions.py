"""A one-line reading block as the code of a real function, for the compiled steps.

A block compiles to module code (language/blocks.py), which CPython can only call as a new
run of its evaluation loop, with every name looked up as a module does. A compiled step
(compiled.py) calls its reading blocks (`namespaces.is_reader`: they bind no name) every
step, so each gets, when that is certain to behave the same, a function compiled from the
same text: the same statements with the same positions (so a failure is located at the
same line and column, see `evaluator.locate`), in the same file, named ``<module>`` as
before; it reads every name from the reader namespace it is made with, as the module code
does, and returns the block's value. Python calls it without a new run of its loop.
Anything else keeps its module code (`function_code` gives None).
"""

from __future__ import annotations

import ast
import dis
from types import CodeType
from typing import NamedTuple

from ..language.syntax import Block

_RESUME = dis.opmap["RESUME"]
_NAME = "<module>"  # what a traceback showed for the module code: it still does
#: Builtins that see their caller's local names (module code's are the namespace, a
#: function's are its own): a block that names one keeps its module code. (`locals`,
#: `vars`, `eval` and `exec` already make a block one that may bind any name.)
_FRAME_NAMES = frozenset({"dir", "locals", "vars", "eval", "exec"})


def function_code(block: Block) -> CodeType | None:
    """The code of a function of no arguments that runs `block` and returns its value, or
    None unless the block is one line (its text compiled as it stands, without dedenting
    across lines) of expression statements only, and the function's positions are those
    of its module code."""
    made = _function(block)
    return None if made is None else made[0]


def _function(block: Block) -> tuple[CodeType, list[ast.stmt]] | None:
    """`function_code`, with the block's statements as parsed for it (at line 1)."""
    code = block.code
    source = block.source
    if "\n" in source or "\t" in source or code.assigns is None or code.assigns:
        return None
    parts = [part for part in (code.body, code.tail) if part is not None]
    if not parts or any(_FRAME_NAMES & set(part.co_names) for part in parts):
        return None
    try:
        tree = ast.parse(source.lstrip(), mode="exec")
    except (SyntaxError, ValueError):
        return None
    statements = tree.body
    if not statements or not all(isinstance(statement, ast.Expr) for statement in statements):
        return None
    body: list[ast.stmt] = list(statements)
    if code.tail is not None:
        last = body.pop()
        assert isinstance(last, ast.Expr)
        body.append(ast.copy_location(ast.Return(value=last.value), last))
    function = ast.FunctionDef(
        name=_NAME, args=ast.arguments(posonlyargs=[], args=[], vararg=None, kwonlyargs=[],
                                       kw_defaults=[], kwarg=None, defaults=[]),
        body=body, decorator_list=[], returns=None, type_comment=None)
    ast.copy_location(function, statements[0])
    module = ast.Module(body=[function], type_ignores=[])
    try:
        compiled = compile(module, parts[0].co_filename, "exec", dont_inherit=True)
    except (SyntaxError, ValueError):
        return None
    inner = next((const for const in compiled.co_consts if isinstance(const, CodeType)), None)
    if inner is None:
        return None
    # The module code was compiled at line one, then moved to the block's line.
    inner = inner.replace(co_firstlineno=inner.co_firstlineno + parts[0].co_firstlineno - 1)
    if _positions(inner) != set().union(*(_positions(part) for part in parts)):
        return None
    return inner, statements


def _positions(code: CodeType) -> set[tuple[int | None, int | None, int | None, int | None]]:
    """The source positions of `code`'s instructions that come from the block's text (not
    the RESUME a code object opens with)."""
    return {position for operation, position in zip(code.co_code[::2], code.co_positions(),
                                                    strict=True)
            if operation != _RESUME and position[0] is not None}  # a cache unit's is 0


class Inline(NamedTuple):
    """A block `function_code` accepts, as text to write into a compiled step as it stands
    (compiled.py): its text without leading blanks, in UTF-8 (the columns of its statements
    parsed at line 1 are offsets in it; moved by the block's first line less one, they
    stand at its lines and columns, those of its module code)."""

    text: bytes
    names: frozenset[str]  # the names it reads
    reads: tuple[tuple[int, int, str], ...]  # every name read: its start, end, name
    last: int  # where its last statement starts
    #: Every attribute's name: its start, end, name (as `reads`)
    attributes: tuple[tuple[int, int, str], ...] = ()
    #: Does renaming its names and attributes (any spelling of the same length or not)
    #: change nothing but the names its code uses? True when it holds only expressions
    #: that bind no name and read none specially, and each name is spelt as Python reads it.
    renamable: bool = False


def inline_text(block: Block) -> Inline | None:
    """The text of a block `function_code` accepts, with where it reads names, to be
    written into a compiled step; None for any other block. The same for every block of
    the same text (wherever it is)."""
    made = _function(block)
    if made is None:
        return None
    statements = made[1]
    text = block.source.lstrip().encode("utf-8")
    nodes = [node for statement in statements for node in ast.walk(statement)]
    reads = sorted((node.col_offset, node.end_col_offset or node.col_offset, node.id)
                   for node in nodes if isinstance(node, ast.Name))
    attributes = sorted((end - len(node.attr.encode("utf-8")), end, node.attr)
                        for node in nodes if isinstance(node, ast.Attribute)
                        for end in (node.end_col_offset or 0,))
    renamable = (all(isinstance(node, _RENAMABLE) for node in nodes) and all(
        not name.startswith("__") and text[start:end] == name.encode("utf-8")
        for start, end, name in (*reads, *attributes)))
    return Inline(text, frozenset(name for *_, name in reads), tuple(reads),
                  statements[-1].col_offset, tuple(attributes), renamable)


#: The nodes of a text whose names can be renamed (`Inline.renamable`): expressions that
#: bind no name (no lambda, comprehension, `:=`), nor reads one specially (f-strings,
#: whose inner positions Python 3.11 works out apart).
_RENAMABLE = (ast.Expr, ast.Call, ast.Attribute, ast.Name, ast.Constant, ast.BinOp,
              ast.UnaryOp, ast.BoolOp, ast.Compare, ast.Subscript, ast.Slice, ast.Tuple,
              ast.List, ast.Dict, ast.Set, ast.IfExp, ast.Starred, ast.keyword,
              ast.expr_context, ast.operator, ast.boolop, ast.cmpop, ast.unaryop)
