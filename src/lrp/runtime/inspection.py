"""Read-only views of a run, plus `set_variable`: what UIs, bridges and tests ask.

A mixin of `Interpreter`, apart because it is a concept of its own. Queries never wait for a
step: between steps (or from inside one, on the interpreter's own thread) they read the live
run; from another thread while a step runs (a block in ``lrp.sleep(2)``) they read the view
published at the end of the last step. They return copies or paths, never a handle into a
running step (except `instances`, which hands out the live objects).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from .evaluator import Evaluator
from .instances import Instance
from .steplock import StepLock
from .view import RunView


class Inspection:
    """Queries by instance path (``follower/looking/lookalgo``) over the live instances."""

    roots: list[Instance]
    _lock: StepLock
    _globals: dict[str, Any]
    _busy: bool
    _evaluator: Evaluator

    def _publish(self) -> None:
        raise NotImplementedError  # the Interpreter's

    def view(self) -> RunView:
        raise NotImplementedError  # the Interpreter's

    @contextmanager
    def _reading(self) -> Iterator[bool]:
        """True (the lock held) when the live run may be read now without waiting, False
        when a step holds it on another thread: read the published view instead."""
        free = self._lock.acquire(blocking=False)
        try:
            yield free
        finally:
            if free:
                self._lock.release()

    def _current_view(self) -> RunView:
        """The run now if no step is running on another thread, else the last view."""
        return self.view()

    def instances(self) -> list[Instance]:
        """Every live instance, parents before children, in spawn order (the live objects;
        during a step on another thread, as far as that step has got)."""
        return [instance for root in tuple(self.roots) for instance in root.walk()]

    def instance(self, path: str) -> Instance:
        """The live instance at `path` (KeyError naming the live ones if there is none)."""
        live = self.instances()
        for candidate in live:
            if candidate.path == path:
                return candidate
        known = ", ".join(i.path for i in live) or "none"
        raise KeyError(f"no live instance '{path}' (live instances: {known})")

    def active_states(self) -> list[str]:
        """Paths of the active states, outer before inner: ``["follower/looking", ...]``."""
        with self._reading() as free:
            if free:
                return [instance.state_path for instance in self.instances()]
            return self.view().active_states()

    def variables(self, instance: str | None = None) -> dict[str, Any]:
        """The globals, or the variables of one instance (its own, not inherited)."""
        with self._reading() as free:
            if not free:
                return self.view().variables(instance)
            if instance is None:
                return dict(self._globals)
            return dict(self.instance(instance).variables)

    def set_variable(self, name: str, value: Any, *, instance: str | None = None) -> None:
        """Set a global (or, with `instance`, a machine variable) between steps (from
        another thread, this waits for the running step to end)."""
        with self._lock:
            if instance is None:
                scope = self._globals
            else:
                scope = self.instance(instance).variables
            if name not in scope:
                where = "global" if instance is None else f"variable of instance '{instance}'"
                known = ", ".join(scope) or "none"
                raise KeyError(f"no {where} '{name}' (known: {known})")
            scope[name] = value
            running = self._evaluator.guard.window if self._busy else None
            if running is not None:  # from a host callback: the block running now sees it
                for each in self.instances():  # at once (`Evaluator.refresh`)
                    if each.path == running[1]:
                        self._evaluator.refresh(each, name)
            self._publish()

    def last_transition(self, instance: str) -> str | None:
        """The label of the last transition that fired in an instance, or None."""
        with self._reading() as free:
            if free:
                return self.instance(instance).last_transition
            return self.view().instance(instance).last_transition
