"""Comparing two programs as sets of elements (paper section 4.1).

A program is a set of elements: global vars, machines, states, machine vars, events,
transitions and top-level spawns, each a typed `Element` keyed by a stable path from the
text. A changed element is one whose key stays while its content differs. Layout and
comments outside blocks are not part of any key or content, so they never count as changes.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from itertools import compress, count, repeat
from operator import is_not
from typing import Any, Literal, NamedTuple

from .positions import same_node, same_nodes
from .printer import format_item
from .syntax import Block, Machine, Program, Spawn, State, transition_texts

KINDS = ("var", "machine", "state", "event", "transition", "spawn")


class Element(NamedTuple):
    """One element of a program: its kind, the machine it belongs to, and its name.

    `machine` is the path of the machine holding the element (``""`` for globals and
    top-level spawns); for a machine it is the path of the state it is nested in (``""``
    at top level). A transition's `name` is its canonical text (``#2`` for a repeat).
    ``str(element)`` is the stable key, e.g. ``state follower/moving``. A named tuple:
    an edit that moves a machine lists thousands, hashed and sorted by the planner.
    """

    kind: str  # one of KINDS
    machine: str
    name: str

    @property
    def key(self) -> str:
        """The element's path: ``follower/moving``, ``follower:nobump``, ``g``."""
        kind, machine, name = self.kind, self.machine, self.name
        if not machine:
            return name
        if kind in ("state", "machine"):
            return f"{machine}/{name}"
        if kind == "transition":
            return f"{machine} {name}"
        return f"{machine}:{name}"  # var, event

    def __str__(self) -> str:
        kind, key = _order(self)  # `key`, in one call: updates print thousands
        return f"{kind} {key}"

    def sort_key(self) -> tuple[str, str]:
        return (self.kind, self.key)


def _order(element: Element) -> tuple[str, str]:
    """`Element.sort_key`, in one call: an edit that moves a machine sorts thousands."""
    kind, machine, name = element
    if not machine:
        return (kind, name)
    if kind == "state" or kind == "machine":
        return (kind, f"{machine}/{name}")
    if kind == "transition":
        return (kind, f"{machine} {name}")
    return (kind, f"{machine}:{name}")


@dataclass(frozen=True, slots=True)
class StateContent:
    onentry: tuple[str, ...]
    running: str | None
    onexit: str | None


Content = str | StateContent | None
_LISTINGS = ("added", "removed", "changed")


def _entry_text(item: Block | Spawn) -> str:
    if isinstance(item, Spawn):
        return f"(spawn {item.machine} {item.state})"
    return f"[{item.text}]"


def state_content(state: State) -> StateContent:
    return StateContent(
        tuple(_entry_text(item) for item in state.onentry),
        state.running.text if state.running else None,
        state.onexit.text if state.onexit else None,
    )


def body_text(node: State | Machine) -> str:
    """The canonical text of a state or machine without its own name: what a rename keeps.

    Nested machines are part of it; layout and comments outside blocks are not.
    """
    text = format_item(node)
    keyword = "(state " if isinstance(node, State) else "(machine "
    return keyword + text[len(keyword) + len(node.name):]


def elements(program: Program) -> dict[Element, Content]:
    """Every element of the program with its content (None where the key is everything)."""
    found: dict[Element, Content] = {}
    for var in program.variables:
        found[Element("var", "", var.name)] = var.init.text
    for spawn in program.spawns:
        found.setdefault(Element("spawn", "", spawn.machine), spawn.state)
    for machine in program.machines:
        _machine_elements(machine, "", found)
    return found


def _machine_elements(machine: Machine, parent: str, found: dict[Element, Content]) -> None:
    path = machine.path
    found[Element("machine", parent, machine.name)] = None
    for state in machine.states:
        found[Element("state", path, state.name)] = state_content(state)
        for nested in state.machines:
            _machine_elements(nested, f"{path}/{state.name}", found)
    for var in machine.variables:
        found[Element("var", path, var.name)] = var.init.text
    for event in machine.events:
        found[Element("event", path, event.name)] = event.block.text
    _transition_elements(machine, found)


def _transition_elements(machine: Machine, found: dict[Element, Content]) -> None:
    path = machine.path
    for name in _transition_names(machine):
        found[Element("transition", path, name)] = None


def _transition_names(machine: Machine) -> list[str]:
    """The transitions' element names: their canonical texts, ``#2`` on a repeat."""
    texts = transition_texts(machine.transitions)
    if len(set(texts)) == len(texts):
        return texts  # the usual case: no transition repeats another
    names = []
    counts: dict[str, int] = {}
    for text in texts:
        counts[text] = counts.get(text, 0) + 1
        names.append(f"{text} #{counts[text]}" if counts[text] > 1 else text)
    return names


class Contents(Mapping[Element, Content]):
    """The elements of one program as a read-only mapping to their contents, answered from
    the syntax tree on demand (looking one element up does not compute them all)."""

    def __init__(self, program: Program) -> None:
        self.program = program
        self._machines: dict[str, Machine] | None = None
        self._states: dict[str, dict[str, State]] = {}
        self._all: dict[Element, Content] | None = None

    def _machine(self, path: str) -> Machine | None:
        if self._machines is None:
            self._machines = {machine.path: machine for machine in self.program.all_machines()}
        return self._machines.get(path)

    def _find(self, element: Element) -> tuple[bool, Content]:
        kind, name = element.kind, element.name
        if kind == "var" and not element.machine:
            return _named(self.program.variables, name, lambda var: var.init.text)
        if kind == "spawn":
            return _named(self.program.spawns, name, lambda spawn: spawn.state, "machine")
        if kind == "machine":
            machine = self._machine(element.key)
            return machine is not None, None
        machine = self._machine(element.machine)
        if machine is None:
            return False, None
        if kind == "state":
            states = self._states.get(machine.path)
            if states is None:
                states = self._states[machine.path] = {s.name: s for s in machine.states}
            state = states.get(name)
            return (True, state_content(state)) if state is not None else (False, None)
        if kind == "var":
            return _named(machine.variables, name, lambda var: var.init.text)
        if kind == "event":
            event = machine.event(name)
            return (True, event.block.text) if event is not None else (False, None)
        return element in self._everything(), None

    def _everything(self) -> dict[Element, Content]:
        if self._all is None:
            self._all = elements(self.program)
        return self._all

    def __contains__(self, element: object) -> bool:
        return isinstance(element, Element) and self._find(element)[0]

    def __getitem__(self, element: Element) -> Content:
        found, content = self._find(element)
        if not found:
            raise KeyError(element)
        return content

    def __iter__(self) -> Iterator[Element]:
        return iter(self._everything())

    def __len__(self) -> int:
        return len(self._everything())


def _named(items: Iterable[Any], name: str, content: Callable[[Any], Content],
           attribute: str = "name") -> tuple[bool, Content]:
    for item in items:
        if getattr(item, attribute) == name:
            return True, content(item)
    return False, None


class Listing:
    """One list of a `ProgramDiff` (the elements added, removed or changed), in the order of
    their texts (``state big/s1``), which is the order of kind, then key.

    It is kept as the names the diff listed in each scope: an edit that moves a machine
    lists thousands of elements, and what an update reads of most of them is their texts
    (the update's result lists them). The `Element` tuples are made when first asked for,
    so that listing thousands allocates no object per element for the cyclic garbage
    collector to pass over (its passes over 6,000 elements cost more than the diff)."""

    __slots__ = ("_scopes", "_texts", "_sorted", "_elements")

    def __init__(self) -> None:
        self._scopes: list[tuple[str, str, Sequence[str]]] = []  # kind, machine, names
        self._texts: list[str] = []  # of every name of every scope, in that order
        self._sorted: tuple[str, ...] | None = None
        self._elements: tuple[Element, ...] | None = None

    @classmethod
    def of(cls, elements: Iterable[Element]) -> Listing:
        """The listing of elements already made."""
        listing = cls()
        for element in elements:
            listing.extend(element.kind, element.machine, (element.name,))
        return listing

    def extend(self, kind: str, machine: str, names: Sequence[str]) -> None:
        """List more elements of one kind in one scope; `names` must not change later."""
        if names:
            self._scopes.append((kind, machine, names))
            prefix = _prefix(kind, machine)
            self._texts.extend([prefix + name for name in names])

    @property
    def texts(self) -> tuple[str, ...]:
        """``str()`` of each element, in order."""
        if self._sorted is None:
            self._sorted = tuple(sorted(self._texts))
        return self._sorted

    @property
    def elements(self) -> tuple[Element, ...]:
        if self._elements is None:
            kinds: list[str] = []
            machines: list[str] = []
            names: list[str] = []
            for kind, machine, scope in self._scopes:
                kinds.extend(repeat(kind, len(scope)))
                machines.extend(repeat(machine, len(scope)))
                names.extend(scope)
            order = sorted(range(len(names)), key=self._texts.__getitem__)
            self._elements = tuple([Element(kinds[i], machines[i], names[i]) for i in order])
        return self._elements

    def of_kind(self, kind: str) -> tuple[Element, ...]:
        """The elements of one kind, in order, made from the scopes of that kind alone (a
        machine split in two lists thousands of states and transitions, and few vars)."""
        if self._elements is not None:
            return tuple(element for element in self._elements if element.kind == kind)
        found = [Element(kind, machine, name)
                 for listed, machine, names in self._scopes if listed == kind
                 for name in names]
        if len(found) > 1:
            found.sort(key=_order)
        return tuple(found)

    def scopes(self) -> list[tuple[str, str, Sequence[str]]]:
        """The kind, the machine and the names of each scope listed, in the order listed."""
        return self._scopes

    def __contains__(self, element: object) -> bool:
        if not isinstance(element, Element):
            return False
        texts, text = self.texts, str(element)
        index = bisect_left(texts, text)
        return index < len(texts) and texts[index] == text

    def __len__(self) -> int:
        return len(self._texts)

    def __eq__(self, other: object) -> bool:
        """Equal when they list the same elements (the text names the element: a machine
        path holds no blank or ``:``, and a name no ``/``)."""
        if not isinstance(other, Listing):
            return NotImplemented
        return self.texts == other.texts

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, slots=True)
class ProgramDiff:
    """What changed between two programs; `changed` elements kept their key. `old` and
    `new` map each program's elements to their contents. `renamed` pairs the machines and
    states a diff with a rename rule recognised (old element, new element), outer first:
    each is listed once as removed and once as added, what it holds not at all.
    `listings` holds the added, removed and changed elements (see `Listing`)."""

    listings: tuple[Listing, Listing, Listing]
    old: Mapping[Element, Content]
    new: Mapping[Element, Content]
    renamed: tuple[tuple[Element, Element], ...] = ()

    @property
    def added(self) -> tuple[Element, ...]:
        return self.listings[0].elements

    @property
    def removed(self) -> tuple[Element, ...]:
        return self.listings[1].elements

    @property
    def changed(self) -> tuple[Element, ...]:
        return self.listings[2].elements

    @property
    def empty(self) -> bool:
        return not any(self.listings)

    def of_kind(self, listing: Literal["added", "removed", "changed"], kind: str
                ) -> tuple[Element, ...]:
        """The elements of one kind in one of the lists, in order (found without making the
        elements of the others: a machine split in two lists thousands of states and
        transitions, and the planner reads its few variables)."""
        return self.listings[_LISTINGS.index(listing)].of_kind(kind)

    def listed(self) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
        """The added, removed and changed elements as text (``state big/s1``), in order."""
        added, removed, changed = self.listings
        return added.texts, removed.texts, changed.texts


Container = State | Machine
RenameRule = Callable[[Container, Container], bool]


def diff(old: Program, new: Program, renamed: RenameRule | None = None) -> ProgramDiff:
    """The elements added, removed and changed from `old` to `new`.

    The trees are compared machine by machine: subtrees that an incremental re-parse
    reused (the same objects, or the same moved), or that compare equal, are passed over
    without listing their elements, so an edit costs little more than the parts it touched.

    With `renamed`, when one machine (or state) of a scope is removed and one added and
    `renamed(old, new)` holds, the pair is a rename: both are listed, and their contents
    are compared with each other rather than listed as removed and added.
    """
    found = _Found(renamed)
    _diff_scope(found, "var", "", old.variables, new.variables, lambda v: v.init.text)
    old_spawns: dict[str, str] = {}
    for spawn in old.spawns:
        old_spawns.setdefault(spawn.machine, spawn.state)
    new_spawns: dict[str, str] = {}
    for spawn in new.spawns:
        new_spawns.setdefault(spawn.machine, spawn.state)
    found.compare("spawn", "", old_spawns, new_spawns)
    _diff_machines(found, "", "", old.machines, new.machines)
    found.change_scope()
    return ProgramDiff((found.added, found.removed, found.changed), Contents(old),
                       Contents(new), tuple(found.renamed))


def _prefix(kind: str, machine: str) -> str:
    """What ``str(Element(kind, machine, name))`` puts before the name."""
    if not machine:
        return f"{kind} "
    if kind == "state" or kind == "machine":
        return f"{kind} {machine}/"
    if kind == "transition":
        return f"{kind} {machine} "
    return f"{kind} {machine}:"


class _Found:
    """The elements a diff finds (see `Listing`: their texts are made per scope, in one go,
    and their `Element` tuples only when read)."""

    def __init__(self, rule: RenameRule | None = None) -> None:
        self.added = Listing()
        self.removed = Listing()
        self.changed = Listing()
        self._changing: tuple[str, str, list[str]] | None = None  # the scope of the last change
        self.rule = rule
        self.renamed: list[tuple[Element, Element]] = []

    def add(self, kind: str, machine: str, names: Sequence[str]) -> None:
        self.added.extend(kind, machine, names)

    def remove(self, kind: str, machine: str, names: Sequence[str]) -> None:
        self.removed.extend(kind, machine, names)

    def change(self, kind: str, machine: str, name: str) -> None:
        """One changed element: listed with the others of its scope found in a row."""
        scope = self._changing
        if scope is not None and scope[0] == kind and scope[1] == machine:
            scope[2].append(name)
            return
        self.change_scope()
        self._changing = (kind, machine, [name])

    def change_scope(self) -> None:
        """List the changed elements of the last scope."""
        if self._changing is not None:
            self.changed.extend(*self._changing)
            self._changing = None

    def compare(self, kind: str, machine: str, before: dict[str, Any], after: dict[str, Any],
                old_machine: str | None = None) -> None:
        """Elements of one kind in one scope, by name: `before` and `after` hold contents;
        the scope is `old_machine` in the old program when a rename moved it."""
        added = []
        for name, content in after.items():
            if name not in before:
                added.append(name)
            elif before[name] != content:
                self.change(kind, machine, name)
        self.add(kind, machine, added)
        scope = machine if old_machine is None else old_machine
        self.remove(kind, scope, [name for name in before if name not in after])

    def pair(self, kind: str, gone: list[Container], came: list[Container], old_scope: str,
             new_scope: str) -> tuple[Container, Container] | None:
        """The one removed and the one added container of a scope, if the rule makes them
        a rename (then both are listed, and recorded as renamed)."""
        if self.rule is None or len(gone) != 1 or len(came) != 1:
            return None
        if not self.rule(gone[0], came[0]):
            return None
        before, after = Element(kind, old_scope, gone[0].name), Element(kind, new_scope,
                                                                        came[0].name)
        self.remove(kind, old_scope, [gone[0].name])
        self.add(kind, new_scope, [came[0].name])
        self.renamed.append((before, after))
        return gone[0], came[0]

    def subtree(self, machine: Machine, parent: str, added: bool) -> None:
        """Every element of a machine and of everything in it, added or removed (keys
        only: contents are looked up on demand, in `Contents`)."""
        listed = self.add if added else self.remove
        path = machine.path
        listed("machine", parent, [machine.name])
        listed("state", path, [state.name for state in machine.states])
        for state in machine.states:
            for nested in state.machines:
                self.subtree(nested, f"{path}/{state.name}", added)
        listed("var", path, [var.name for var in machine.variables])
        listed("event", path, [event.name for event in machine.events])
        listed("transition", path, _transition_names(machine))


def _diff_scope(found: _Found, kind: str, machine: str, before: tuple[Any, ...],
                after: tuple[Any, ...], content: Callable[[Any], Content],
                old_machine: str | None = None) -> None:
    if same_nodes(before, after) or before == after:
        return  # equal blocks have equal sources, hence equal texts
    found.compare(kind, machine, {i.name: content(i) for i in before},
                  {i.name: content(i) for i in after}, old_machine)


def _diff_machines(found: _Found, old_parent: str, parent: str, before: tuple[Machine, ...],
                   after: tuple[Machine, ...]) -> None:
    """The machines of one scope (top level, or one state), at `old_parent` in the old
    program and `parent` in the new one (they differ inside a renamed state)."""
    if before is after and old_parent == parent:
        return
    old = {machine.name: machine for machine in before}
    new = {machine.name: machine for machine in after}
    for name, machine in new.items():
        if name in old:
            _diff_machine(found, old[name], machine)
    gone = [machine for name, machine in old.items() if name not in new]
    came = [machine for name, machine in new.items() if name not in old]
    paired = found.pair("machine", gone, came, old_parent, parent)  # type: ignore[arg-type]
    if paired is not None:
        renamed_from, renamed_to = paired
        assert isinstance(renamed_from, Machine) and isinstance(renamed_to, Machine)
        _diff_machine(found, renamed_from, renamed_to)
        return
    for machine in came:
        found.subtree(machine, parent, added=True)
    for machine in gone:
        found.subtree(machine, old_parent, added=False)


def _diff_machine(found: _Found, old: Machine, new: Machine) -> None:
    """Two versions of one machine, its elements keyed by the new one's path (which differs
    from the old one's inside a rename)."""
    if same_node(old, new):
        return
    path = new.path
    _diff_scope(found, "var", path, old.variables, new.variables, lambda v: v.init.text,
                old.path)
    _diff_scope(found, "event", path, old.events, new.events, lambda e: e.block.text,
                old.path)
    if not same_nodes(old.transitions, new.transitions) and old.transitions != new.transitions:
        before, after = _transition_names(old), _transition_names(new)
        kept, dropped = set(before), set(after)
        found.add("transition", path, [t for t in after if t not in kept])
        found.remove("transition", old.path, [t for t in before if t not in dropped])
    before_states, after_states = _edited(old.states, new.states)
    old_states = {state.name: state for state in before_states}
    came: list[State] = []
    for state in after_states:
        previous = old_states.pop(state.name, None)
        if previous is None:
            came.append(state)
        elif not same_node(previous, state) and previous != state:
            if state_content(previous) != state_content(state):
                found.change("state", path, state.name)
            _diff_machines(found, f"{old.path}/{state.name}", f"{path}/{state.name}",
                           previous.machines, state.machines)
    gone = list(old_states.values())
    paired = found.pair("state", gone, came, old.path, path)  # type: ignore[arg-type]
    if paired is not None:
        renamed_from, renamed_to = paired
        assert isinstance(renamed_from, State) and isinstance(renamed_to, State)
        _diff_machines(found, f"{old.path}/{renamed_from.name}", f"{path}/{renamed_to.name}",
                       renamed_from.machines, renamed_to.machines)
        return
    for state in came:
        found.add("state", path, [state.name])
        for nested in state.machines:
            found.subtree(nested, f"{path}/{state.name}", added=True)
    found.remove("state", old.path, [state.name for state in gone])
    for state in gone:
        for nested in state.machines:
            found.subtree(nested, f"{old.path}/{state.name}", added=False)


def _edited(before: tuple[State, ...], after: tuple[State, ...]
            ) -> tuple[tuple[State, ...], tuple[State, ...]]:
    """The states of two versions of a machine less the common start (the same nodes: a
    re-parse reuses those before the edit) and the common end (moved copies of the same
    nodes), which compare equal: a split or an insertion in a machine of 2,000 states
    compares only the states around the edit one by one."""
    start = next(compress(count(), map(is_not, before, after)), min(len(before), len(after)))
    limit = min(len(before), len(after)) - start
    # from the end: the same nodes first (in C: an edit that moved no line left them all
    # as they were), then moved copies of the same nodes
    end = min(next(compress(count(), map(is_not, reversed(before), reversed(after))), limit),
              limit)
    while end < limit and same_node(before[-1 - end], after[-1 - end]):
        end += 1
    return before[start:len(before) - end], after[start:len(after) - end]


def diff_elements(before: Mapping[Element, Content], after: Mapping[Element, Content]
                  ) -> ProgramDiff:
    """`diff` for element sets already computed."""
    order = _order
    added = tuple(sorted((element for element in after if element not in before), key=order))
    removed = tuple(sorted((element for element in before if element not in after), key=order))
    changed = tuple(
        sorted(
            (element for element, content in after.items()
             if element in before and before[element] != content),
            key=order,
        )
    )
    return ProgramDiff((Listing.of(added), Listing.of(removed), Listing.of(changed)), before,
                       after)
