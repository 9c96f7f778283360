"""The command line: ``lrp run`` (the bare interpreter, optionally on the simulator),
``lrp edit`` (the live environment in the browser) and ``lrp check`` (syntax and static
problems).

It composes the layers: `lrp.language` parses and checks, `lrp.runtime` runs, and `lrp.sim` is
reached only through `lrp.cli.simulated`, imported when a simulated run is asked for. Exit
status: 0 success (Ctrl-C included), 1 problems in the program, 2 unusable input or options.
Only ``lrp run --break`` reads stdin, and nothing opens a window (``lrp edit`` opens a
browser only with a display and never under ``CI=true``), so it is safe under ``CI=true``.
"""

from __future__ import annotations

import importlib

import click

from .. import __version__, process_exit
from .guard import LRPGroup
from .signals import ignore_from_now_on, own_process
from .source import read_or_exit

#: The commands defined in modules of their own, imported only when one of them is run (or
#: when ``lrp --help`` lists them): ``lrp check`` and ``lrp --version`` then start without
#: importing the runtime, the server or the simulator (see bench/startup_bench.py).
LAZY_COMMANDS = {
    "run": "run_command:run",
    "replay": "replay_command:replay",
    "graph": "graph_command:graph",
    "edit": "edit_command:edit",
    "sim-node": "sim_node_command:sim_node",
}


class LazyLRPGroup(LRPGroup):
    """`LRPGroup` whose commands in `LAZY_COMMANDS` are imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*super().list_commands(ctx), *LAZY_COMMANDS})

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name in LAZY_COMMANDS and cmd_name not in self.commands:
            module, _, attribute = LAZY_COMMANDS[cmd_name].partition(":")
            command = getattr(importlib.import_module(f"{__name__}.{module}"), attribute)
            self.add_command(command, cmd_name)
        return super().get_command(ctx, cmd_name)


@click.group(cls=LazyLRPGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="lrp")
def main() -> None:
    """Live Robot Programming: run and check LRP programs (nested state machines)."""


@main.command(name="lsp")
def lsp_command() -> None:
    """Run the LRP language server on stdin/stdout (Language Server Protocol), for VS Code,
    Neovim, Emacs and other editors: diagnostics, symbols, definition, references, rename,
    hover, completion. See docs/editors.md."""
    from ..editor.server import main as serve

    serve()


@main.command(name="check")
@click.argument("file", metavar="FILE")
@click.option("--strict", is_flag=True, help="Fail (exit status 1) on warnings too.")
def check_command(file: str, strict: bool) -> None:
    """Report syntax errors and static problems in FILE, as file:line:col: severity: message.

    Errors: a transition to or from a missing state, a missing event, an ontime naming no
    variable in scope, a spawn of a missing machine or start state. Warnings: unreachable
    states, machines never spawned, unused events, ignored duplicate spawns. Exit status 1
    on any error (and on warnings with --strict), 0 otherwise, 2 if FILE cannot be read.
    """
    from ..language import LRPSyntaxError, parse
    from ..language.check import check
    from ..language.modules import link

    text = read_or_exit(file)
    try:
        program = link(parse(text, file))
    except LRPSyntaxError as error:
        click.echo(str(error))
        click.echo(f"{file}: 1 syntax error")
        raise SystemExit(1) from None
    diagnostics = check(program)
    for diagnostic in diagnostics:
        click.echo(str(diagnostic))
    errors = sum(d.severity == "error" for d in diagnostics)
    warnings = len(diagnostics) - errors
    counts = [_plural(errors, "error"), _plural(warnings, "warning")]
    shown = ", ".join(c for c in counts if c) or "no problems found"
    failing = errors > 0 or (strict and warnings > 0)
    if failing and not errors:
        shown += " (--strict: warnings fail)"
    click.echo(f"{file}: {shown}")
    raise SystemExit(1 if failing else 0)


def entry() -> None:
    """The ``lrp`` script and ``python -m lrp``: `main`, owning the process's signals and
    its end (`lrp.process_exit`: after a ROS 2 node, at once)."""
    own_process()
    process_exit.own()
    try:
        main(prog_name="lrp")
    except SystemExit as done:
        ignore_from_now_on()
        process_exit.end(done.code)
        raise
    finally:
        ignore_from_now_on()


def _plural(count: int, noun: str) -> str:
    return "" if count == 0 else f"{count} {noun}{'' if count == 1 else 's'}"


__all__ = ["entry", "main"]
