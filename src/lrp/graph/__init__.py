"""Diagrams of programs: DOT and Mermaid text written here, pictures through Graphviz.

A pure function of a parsed `Program` and its check (`lrp.language`), used by ``lrp graph``.
"""

from __future__ import annotations

from .dot import to_dot
from .facts import UnknownMachine
from .mermaid import to_mermaid

__all__ = ["UnknownMachine", "to_dot", "to_mermaid"]
