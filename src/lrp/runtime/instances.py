"""The mutable part of a run: machine instances, keyed by stable instance paths.

Instance paths alternate machine and state names from the root: ``follower``,
``follower/looking/lookalgo``. An instance belongs to the active state of its owner.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..language.syntax import Machine, State
from .namespaces import InstanceNamespace

if TYPE_CHECKING:
    from .triggers import StatePlan


class Instance:
    """A running instance of a machine: its active state, variables and child instances.

    `lexical` is the instance itself followed by the instances of its lexically enclosing
    machines, innermost first (`enclosing`): where its blocks look up variables and events.
    An instance holds no reference to itself, so one that stops is freed at once, not by
    the cyclic garbage collector.
    """

    __slots__ = (
        "path", "machine", "state", "entered_at", "variables", "children", "owner",
        "enclosing", "scopes", "last_transition", "namespace", "plan",
    )

    def __init__(self, path: str, machine: Machine, owner: Instance | None,
                 lexical_owners: list[Instance]) -> None:
        self.path = path
        self.machine = machine
        self.state: State = machine.states[0] if machine.states else _NO_STATE
        self.entered_at = 0.0
        self.variables: dict[str, Any] = {}
        self.children: list[Instance] = []
        self.owner = owner
        self.enclosing = lexical_owners
        self.scopes: list[dict[str, Any]] = [self.variables,
                                             *(i.variables for i in lexical_owners)]
        self.last_transition: str | None = None
        self.namespace: InstanceNamespace | None = None  # for its simple blocks (namespaces.py)
        # of its active state (triggers.py, compiled.py); None again when it enters one
        self.plan: StatePlan | None = None

    @property
    def lexical(self) -> list[Instance]:
        return [self, *self.enclosing]

    @property
    def state_path(self) -> str:
        return f"{self.path}/{self.state.name}"

    def walk(self) -> list[Instance]:
        """This instance and all below it, parents before children, in spawn order."""
        found = [self]
        for child in self.children:
            found.extend(child.walk())
        return found

    def __repr__(self) -> str:
        return f"<Instance {self.state_path}>"


def lexical_owners(owner: Instance | None, enclosing: list[str]) -> list[Instance]:
    """For each lexically enclosing machine path (innermost first), the nearest instance of
    it among `owner` and its owners."""
    found: list[Instance] = []
    for path in enclosing:
        candidate = owner
        while candidate is not None and candidate.machine.path != path:
            candidate = candidate.owner
        if candidate is not None:
            found.append(candidate)
    return found


def recursion_problem(machine: Machine, start: State, owner: Instance | None,
                      entering: list[tuple[str, str]], max_depth: int) -> str | None:
    """Why spawning `machine` in `start` under `owner` would never end, or None.

    `entering` lists the (machine path, state) pairs whose onentry is running, outermost
    first: a spawn of one of those pairs would spawn itself again, forever. Nesting deeper
    than `max_depth` is refused too, so recursion through transitions stays bounded.
    """
    if (machine.path, start.name) in entering:
        return (
            f"spawn of machine '{machine.name}' in state '{start.name}' ignored: it is "
            "already being started in that state further up, so it would spawn itself forever"
        )
    depth = 0
    while owner is not None:
        depth += 1
        owner = owner.owner
    if depth >= max_depth:
        return f"spawn of machine '{machine.name}' ignored: instances nest at most {max_depth} deep"
    return None


_NO_STATE = State("", (), None, None, (), None)  # type: ignore[arg-type]
