"""Moving syntax nodes to other lines lazily: positions are moved when they are first read.

An edit that inserts a line moves every item after it. A re-parse (`incremental`) reuses
those items at their new lines, and copying every span and compiled line table of 2,000
states costs more than an editor's frame. So `shifted` copies only what equality compares
and what a live update reads of every item (names, the shape of the tree), and leaves the
rest to be moved on first read: what equality ignores (spans and a block's compiled code:
the fields declared ``compare=False``) and the blocks that a state, variable, event or
inline transition holds. Moving a state makes one object. A shifted node is an ordinary node
of its class: every field reads, compares, hashes and pickles as in the node a full parse of
the new text gives.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Sequence
from dataclasses import fields
from types import CodeType
from typing import TYPE_CHECKING, Any, TypeVar

from .errors import Span

Node = TypeVar("Node")
Value = TypeVar("Value")


class Positioned:
    """Base of the syntax nodes that can be moved lazily (see the module docstring).

    A moved node keeps its origin, a node built by the parser (`_origin`, None for the
    parser's own nodes), and how many lines it moved (`_lines`). Its moved fields are unset
    until read, then computed from the origin's: the positions, and the nodes held in fields
    that updates seldom read (a state's blocks, a variable's initialiser), so moving a state
    makes one object. `_memo` holds a value derived from the compared fields alone (a
    transition's canonical text), computed once for an origin and its moved copies (`memo`).
    """

    __slots__ = ("_origin", "_lines", "_memo")

    def __post_init__(self) -> None:
        _ORIGIN.__set__(self, None)

    if not TYPE_CHECKING:  # to the type checker, nodes have exactly their fields

        def __getattr__(self, name: str) -> Any:
            return _materialise(self, name)


# The slots' descriptors: reading one skips __getattr__ (an unset slot raises AttributeError).
_ORIGIN = Positioned.__dict__["_origin"]
_LINES = Positioned.__dict__["_lines"]
_MEMO = Positioned.__dict__["_memo"]
_get_origin = _ORIGIN.__get__
_LOCK = threading.Lock()  # two threads reading one moved field get the same object
_make_span = Span._make  # builds the tuple in C; a named tuple's __new__ is Python
# Compared fields whose values hold no node: copied as they are.
_PLAIN = {"str", "str | None", "int", "TransitionKind", "tuple[str, ...]"}
# Compared fields holding nodes that a live update does not read in bulk: moved when read.
_LAZY = {"Block", "Block | None", "tuple[Block | Spawn, ...]", "str | int | Block | None"}


def _origin_of(node: Any) -> Any:
    """The origin of a moved node; None for a node as the parser built it (or unpickled)."""
    try:
        return _get_origin(node)
    except AttributeError:  # unpickled: built without __post_init__
        return None
    except TypeError:  # not a node
        return None


class _Copies(dict[type, Any]):
    """For each node class, the function that moves one of its nodes (built on first use)."""

    def __missing__(self, kind: type) -> Any:
        copy = self[kind] = _copier(kind, batch=False)
        return copy


class _BatchCopies(dict[type, Any]):
    """For each node class, the function that moves a list of its nodes in one loop."""

    def __missing__(self, kind: type) -> Any:
        copy = self[kind] = _copier(kind, batch=True)
        return copy


_COPIES = _Copies()
_BATCH_COPIES = _BatchCopies()
# Per class, the fields set on first read: their slot, and what moves the origin's value.
_MOVED: dict[type, dict[str, tuple[Any, Callable[[Any, int], Any]]]] = {}


def _copier(kind: type, batch: bool) -> Any:
    """The function moving a node of class `kind` (or, `batch`, a sequence of nodes: those
    of another class are moved one by one), generated (as dataclasses generates
    ``__init__``) so that a copy runs no loop over fields: moving 2,000 states is a hot path,
    and the batch runs no call per node. It copies the compared fields that hold no node
    or are read in bulk (names, a machine's states), moving the nodes in them; it leaves the
    others unset (see `_LAZY`) but for an empty value, and sets none of the positions."""
    head = ["def copy(source, lines):"]
    indent = "    "
    done = "return origin"
    if batch:
        head = ["def copy(sources, moved):",
                "    found = []",
                "    append = found.append",
                "    for source in sources:",
                "        lines = moved",
                "        if type(source) is not kind:",
                "            append(shifted(source, lines))",
                "            continue"]
        indent = "        "
        done = "append(origin); continue"
    body = ["try:",
            "    origin = get_origin(source)",
            "except AttributeError:  # unpickled: built without __post_init__",
            "    origin = None",
            "if origin is None:",
            "    origin = source",
            "else:  # moved already: move its origin further, so no chain of moves builds up",
            "    lines += get_lines(source)",
            "    if lines == 0:",
            f"        {done}",
            "node = new(twin)",
            "node._origin = origin",
            "node._lines = lines"]
    namespace: dict[str, Any] = {
        "new": object.__new__, "kind": kind, "twin": _twin(kind), "get_origin": _get_origin,
        "get_lines": _LINES.__get__, "copies": _COPIES, "Positioned": Positioned,
        "Block": _block_class(), "shifted": shifted,
    }
    moved_later: dict[str, tuple[Any, Callable[[Any, int], Any]]] = {}
    for field in fields(kind):
        slot = kind.__dict__[field.name]
        if not field.compare:
            moved_later[field.name] = (slot, _moved)
            continue
        annotation = str(field.type)
        if annotation in _PLAIN:
            body.append(f"node.{field.name} = origin.{field.name}")
            continue
        body.append(f"value = origin.{field.name}")
        if annotation in _LAZY:
            moved_later[field.name] = (slot, _shifted_value)
            if annotation.startswith("tuple["):
                body.append(f"if not value: node.{field.name} = ()")
            elif annotation == "Block":
                body.pop()
            else:  # a value that holds no node is set now
                body.append(f"if type(value) is not Block: node.{field.name} = value")
            continue
        if annotation.startswith("tuple["):  # of nodes
            moved = "tuple([copies[type(item)](item, lines) for item in value]) if value else ()"
        else:
            moved = "copies[type(value)](value, lines) if isinstance(value, Positioned) else value"
        body.append(f"node.{field.name} = {moved}")
    body.append("node.__class__ = kind")
    body.append("append(node)" if batch else "return node")
    code = head + [indent + line for line in body]
    if batch:
        code.append("    return found")
    exec("\n".join(code), namespace)
    _MOVED[kind] = moved_later
    return namespace["copy"]


def _twin(kind: type) -> type:
    """A class with the slots of the node class `kind` (the same layout) and no frozen
    ``__setattr__``: a copy is made as one of these, its fields set as plain attributes
    (setting a frozen dataclass's slot through its descriptor costs several times as
    much), then made a `kind` by assigning ``__class__``, which Python allows between
    classes of one layout. No twin is ever seen outside the copier."""
    assert kind.__bases__ == (Positioned,), kind
    return type(f"_Moving{kind.__name__}", (Positioned,), {"__slots__": kind.__dict__["__slots__"]})


def _block_class() -> type:
    """`syntax.Block` (syntax imports this module, so it is looked up when first needed)."""
    from .syntax import Block
    return Block


def shifted(node: Node, lines: int) -> Node:
    """`node` moved down by `lines` lines (up when negative), with everything in it."""
    if lines == 0 or not isinstance(node, Positioned):
        return node
    return _COPIES[type(node)](node, lines)  # type: ignore[no-any-return]


def shifted_all(nodes: Sequence[Node], lines: int) -> list[Node]:
    """`shifted` of each node, in one loop (an edit mid-machine moves thousands, mostly of
    one class: the loop is generated for the class of the first)."""
    if lines == 0 or not nodes:
        return list(nodes)
    first = nodes[0]
    if not isinstance(first, Positioned):
        return [shifted(node, lines) for node in nodes]
    return _BATCH_COPIES[type(first)](nodes, lines)  # type: ignore[no-any-return]


def _shifted_value(value: Any, lines: int) -> Any:
    """A field's value holding nodes (a node, a tuple of nodes, or neither) moved."""
    if type(value) is tuple:
        return tuple([_COPIES[type(item)](item, lines) for item in value])
    if isinstance(value, Positioned):
        return _COPIES[type(value)](value, lines)
    return value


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
    source = _origin_of(node)
    later = _MOVED.get(type(node), {}).get(name)
    if source is None or later is None:
        raise AttributeError(f"{type(node).__name__!r} object has no attribute {name!r}")
    slot, move = later
    with _LOCK:
        try:
            return slot.__get__(node)  # another thread moved it meanwhile
        except AttributeError:
            value = move(getattr(source, name), _LINES.__get__(node))
            object.__setattr__(node, name, value)
            return value


def origin(node: Any) -> Any:
    """The node the parser built that `node` is a moved copy of (`node` itself if none)."""
    source = _origin_of(node)
    return node if source is None else source


# The functions below read `_origin` and `_memo` as plain attributes, which Python reads
# from their slots several times faster than through the slots' descriptors (they run over
# every transition of a machine); an unset slot raises AttributeError through
# `Positioned.__getattr__`, which `_origin_of` (reading the descriptor) keeps from recursing.


def memo(node: Node, compute: Callable[[Node], Value]) -> Value:
    """`compute(node)`, computed once for `node`'s origin and every moved copy of it:
    `compute` must read only compared fields (equal nodes may still compute it twice)."""
    return memos((node,), compute)[0]


def memos(nodes: Iterable[Node], compute: Callable[[Node], Value]) -> list[Value]:
    """`memo` of each node, in one loop (a machine's 2,000 transitions are compared at once)."""
    found: list[Value] = []
    append = found.append
    for node in nodes:
        item: Any = node
        try:
            source = item._origin
        except AttributeError:  # unpickled: built without __post_init__
            source = None
        if source is None:
            source = item
        try:
            append(source._memo)
        except AttributeError:
            value = compute(source)
            _MEMO.__set__(source, value)
            append(value)
    return found


def same_node(a: Any, b: Any) -> bool:
    """Are `a` and `b` one node, or moved copies of one node? Then they compare equal, as
    positions never count in comparisons; answered without comparing their contents."""
    if a is b:
        return True
    try:
        b_origin = b._origin
    except AttributeError:  # unpickled, or not a node
        b_origin = None
    if b_origin is None:
        b_origin = b
    elif b_origin is a:
        return True
    try:
        a_origin = a._origin
    except AttributeError:
        return False
    return a_origin is not None and a_origin is b_origin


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
