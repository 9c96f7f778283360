"""Moving syntax nodes to other lines lazily: positions are moved when they are first read.

An edit that inserts a line moves every item after it. A re-parse (`incremental`) reuses
those items at their new lines, and copying every span and compiled line table of 2,000
states costs more than an editor's frame. So `shifted` copies only what equality compares
(names, block texts, the shape of the tree) and leaves what equality ignores (spans and a
block's compiled code: the fields declared ``compare=False``) to be moved on first read.
A shifted node is an ordinary node of its class: every field reads, compares, hashes and
pickles as in the node a full parse of the new text gives.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from dataclasses import fields
from types import CodeType
from typing import TYPE_CHECKING, Any, TypeVar

from .errors import Span

Node = TypeVar("Node")
Value = TypeVar("Value")


class Positioned:
    """Base of the syntax nodes that can be moved lazily (see the module docstring).

    A moved node keeps its origin, a node built by the parser, and how many lines it moved
    (`_shift`, None for the parser's own nodes); its moved fields are unset until read, then
    computed from the origin's. `_memo` holds a value derived from the compared fields alone
    (a transition's canonical text), computed once for an origin and its moved copies (`memo`).
    """

    __slots__ = ("_shift", "_memo")

    def __post_init__(self) -> None:
        _SHIFT.__set__(self, None)

    if not TYPE_CHECKING:  # to the type checker, nodes have exactly their fields

        def __getattr__(self, name: str) -> Any:
            return _materialise(self, name)


_SHIFT = Positioned.__dict__["_shift"]  # the slot's descriptor: reading it skips __getattr__
_MEMO = Positioned.__dict__["_memo"]
_LOCK = threading.Lock()  # two threads reading one moved field get the same object
_make_span = Span._make  # builds the tuple in C; a named tuple's __new__ is Python
# Compared fields whose values hold no node: copied as they are.
_PLAIN = {"str", "str | None", "int", "TransitionKind", "tuple[str, ...]"}
_NODE_OR_NONE = {"Block | None"}  # a node or nothing: no isinstance needed


def _shift_of(node: Any) -> tuple[Any, int] | None:
    """`node`'s origin and lines moved, None for a node as the parser built it."""
    try:
        return _SHIFT.__get__(node)  # type: ignore[no-any-return]
    except AttributeError:  # unpickled: built without __post_init__
        return None
    except TypeError:  # not a node
        return None


class _Copies(dict[type, Any]):
    """For each node class, the function that moves one of its nodes (built on first use)."""

    def __missing__(self, kind: type) -> Any:
        copy = self[kind] = _copier(kind)
        return copy


_COPIES = _Copies()
_MOVED: dict[type, dict[str, Any]] = {}  # per class, the slots of the fields moved later


def _copier(kind: type) -> Any:
    """The function moving a node of class `kind`, generated (as dataclasses generates
    ``__init__``) so that a copy runs no loop over fields: moving 2,000 states is a hot path.
    It copies the compared fields, moving the nodes in them, and sets none of the others."""
    code = ["def copy(source, lines):",
            "    try:",
            "        shift = get_shift(source)",
            "    except AttributeError:  # unpickled: built without __post_init__",
            "        shift = None",
            "    if shift is None:",
            "        origin = source",
            "    else:  # moved already: move its origin further, so no chain of moves builds up",
            "        origin = shift[0]",
            "        lines += shift[1]",
            "        if lines == 0:",
            "            return origin",
            "    node = new(kind)",
            "    set_shift(node, (origin, lines))"]
    namespace: dict[str, Any] = {
        "new": object.__new__, "kind": kind, "get_shift": _SHIFT.__get__,
        "set_shift": _SHIFT.__set__, "copies": _COPIES, "Positioned": Positioned,
    }
    for field in fields(kind):
        if not field.compare:
            continue
        namespace[f"_{field.name}"] = kind.__dict__[field.name].__set__
        annotation = str(field.type)
        if annotation in _PLAIN:
            code.append(f"    _{field.name}(node, origin.{field.name})")
            continue
        code.append(f"    value = origin.{field.name}")
        if annotation.startswith("tuple["):  # of nodes
            moved = "tuple([copies[type(item)](item, lines) for item in value]) if value else ()"
        elif annotation in _NODE_OR_NONE:
            moved = "None if value is None else copies[type(value)](value, lines)"
        else:
            moved = "copies[type(value)](value, lines) if isinstance(value, Positioned) else value"
        code.append(f"    _{field.name}(node, {moved})")
    code.append("    return node")
    exec("\n".join(code), namespace)
    _MOVED[kind] = {f.name: kind.__dict__[f.name] for f in fields(kind) if not f.compare}
    return namespace["copy"]


def shifted(node: Node, lines: int) -> Node:
    """`node` moved down by `lines` lines (up when negative), with everything in it."""
    if lines == 0 or not isinstance(node, Positioned):
        return node
    return _COPIES[type(node)](node, lines)  # type: ignore[no-any-return]


def _moved(value: Any, lines: int) -> Any:
    """A position (a span, spans, or something with a `moved` method) moved by `lines`."""
    if value is None:
        return None
    if type(value) is Span:
        return _make_span((value.line + lines, value.column, value.end_line + lines,
                           value.end_column, value.file))
    if type(value) is tuple:
        return tuple([_moved(item, lines) for item in value])
    return value.moved(lines)


def _materialise(node: Positioned, name: str) -> Any:
    """Read a moved field of `node` for the first time: move its origin's value."""
    shift = _shift_of(node)
    slot = _MOVED.get(type(node), {}).get(name)
    if shift is None or slot is None:
        raise AttributeError(f"{type(node).__name__!r} object has no attribute {name!r}")
    origin, lines = shift
    with _LOCK:
        try:
            return slot.__get__(node)  # another thread moved it meanwhile
        except AttributeError:
            value = _moved(getattr(origin, name), lines)
            object.__setattr__(node, name, value)
            return value


def origin(node: Any) -> Any:
    """The node the parser built that `node` is a moved copy of (`node` itself if none)."""
    shift = _shift_of(node)
    return node if shift is None else shift[0]


def memo(node: Node, compute: Callable[[Node], Value]) -> Value:
    """`compute(node)`, computed once for `node`'s origin and every moved copy of it:
    `compute` must read only compared fields (equal nodes may still compute it twice)."""
    shift = _shift_of(node)
    source = node if shift is None else shift[0]
    try:
        return _MEMO.__get__(source)  # type: ignore[no-any-return]
    except AttributeError:
        value = compute(source)
        _MEMO.__set__(source, value)
        return value


def memos(nodes: Iterable[Node], compute: Callable[[Node], Value]) -> list[Value]:
    """`memo` of each node, in one loop (a machine's 2,000 transitions are compared at once)."""
    found: list[Value] = []
    append, get_shift, get_memo, set_memo = found.append, _SHIFT.__get__, _MEMO.__get__, \
        _MEMO.__set__
    for node in nodes:
        try:
            shift = get_shift(node)
        except AttributeError:  # unpickled: built without __post_init__
            shift = None
        source = node if shift is None else shift[0]
        try:
            append(get_memo(source))
        except AttributeError:
            value = compute(source)
            set_memo(source, value)
            append(value)
    return found


def origins(nodes: Iterable[Node]) -> list[Node]:
    """`origin` of each node, in one loop."""
    found: list[Node] = []
    append, get_shift = found.append, _SHIFT.__get__
    for node in nodes:
        try:
            shift = get_shift(node)
        except AttributeError:  # unpickled: built without __post_init__
            shift = None
        append(node if shift is None else shift[0])
    return found


def same_node(a: Any, b: Any) -> bool:
    """Are `a` and `b` one node, or moved copies of one node? Then they compare equal, as
    positions never count in comparisons; answered without comparing their contents."""
    if a is b:
        return True
    shift = _shift_of(b)
    b_origin = b if shift is None else shift[0]
    if b_origin is a:
        return True
    shift = _shift_of(a)
    return shift is not None and shift[0] is b_origin


def same_nodes(a: tuple[Any, ...], b: tuple[Any, ...]) -> bool:
    """`same_node` item by item."""
    return a is b or (len(a) == len(b) and all(map(same_node, a, b)))


def shift_code_lines(code: CodeType, delta: int) -> CodeType:
    """The code object with every line number, nested code included, moved by `delta`."""
    if delta == 0:
        return code
    consts = tuple(
        shift_code_lines(const, delta) if isinstance(const, CodeType) else const
        for const in code.co_consts
    )
    return code.replace(co_firstlineno=code.co_firstlineno + delta, co_consts=consts)
