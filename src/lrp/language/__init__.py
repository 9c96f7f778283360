"""The LRP language: text to a frozen `Program` value, program diffs and static checks.

This layer uses only the standard library and knows nothing of running programs.
"""

from .errors import Diagnostic, LRPSyntaxError, Span
from .parser import parse
from .printer import format_program
from .syntax import Block, Code, Event, Machine, Program, Spawn, State, Transition, Var

__all__ = [
    "Block", "Code", "Diagnostic", "Event", "LRPSyntaxError", "Machine", "Program", "Span",
    "Spawn", "State", "Transition", "Var", "format_program", "parse",
]
