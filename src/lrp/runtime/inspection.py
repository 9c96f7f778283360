"""Read-only views of a run, plus `set_variable`: what UIs, bridges and tests ask.

A mixin of `Interpreter`, apart because it is a concept of its own: queries take the
interpreter's lock and return copies or paths, never a handle into a running step.
"""

from __future__ import annotations

import threading
from typing import Any

from .instances import Instance


class Inspection:
    """Queries by instance path (``follower/looking/lookalgo``) over the live instances."""

    roots: list[Instance]
    _lock: threading.RLock
    _globals: dict[str, Any]

    def instances(self) -> list[Instance]:
        """Every live instance, parents before children, in spawn order."""
        with self._lock:
            return [instance for root in self.roots for instance in root.walk()]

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
        return [instance.state_path for instance in self.instances()]

    def variables(self, instance: str | None = None) -> dict[str, Any]:
        """The globals, or the variables of one instance (its own, not inherited)."""
        with self._lock:
            if instance is None:
                return dict(self._globals)
            return dict(self.instance(instance).variables)

    def set_variable(self, name: str, value: Any, *, instance: str | None = None) -> None:
        """Set a global (or, with `instance`, a machine variable) between steps."""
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

    def last_transition(self, instance: str) -> str | None:
        """The label of the last transition that fired in an instance, or None."""
        with self._lock:
            return self.instance(instance).last_transition
