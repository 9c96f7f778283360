"""One version of the running program: the frozen program with what the runtime derives
from it (its index and its element set), swapped as one value by a live update."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from ..language.diff import Content, Element, elements
from ..language.syntax import Program
from .index import ProgramIndex


@dataclass(frozen=True, eq=False)
class ProgramVersion:
    """A program, its lookup index, and (computed on first use) its elements for diffs."""

    program: Program
    index: ProgramIndex

    @classmethod
    def of(cls, program: Program, previous: ProgramVersion | None = None) -> ProgramVersion:
        """The version of `program`; with `previous`, the version it was edited from, whose
        index tables for the machines the edit left alone are reused."""
        return cls(program, ProgramIndex(program, previous.index if previous else None))

    @cached_property
    def elements(self) -> dict[Element, Content]:
        return elements(self.program)
