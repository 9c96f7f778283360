"""``lrp graph``: a program's machines as a DOT or Mermaid diagram, or a picture through
Graphviz's ``dot`` (found on PATH, needed only for svg and png)."""

from __future__ import annotations

import shutil
import subprocess
import sys

import click

from ..graph import UnknownMachine, to_dot, to_mermaid
from ..language import LRPSyntaxError, parse
from ..language.modules import link
from .outfile import output_problem, same_file, write_atomically
from .source import fail, read_or_exit

FORMATS = ("dot", "mermaid", "svg", "png")
BY_SUFFIX = {".dot": "dot", ".gv": "dot", ".mmd": "mermaid", ".mermaid": "mermaid",
             ".svg": "svg", ".png": "png"}
NO_DOT = ("error: --format {} needs Graphviz's 'dot' program, which is not on PATH: "
          "install Graphviz (Debian/Ubuntu: apt-get install graphviz; macOS: brew install "
          "graphviz), or use --format dot or mermaid")
DPI = "110"


@click.command(name="graph")
@click.argument("file", metavar="FILE")
@click.option("--machine", "machine", metavar="PATH",
              help="Draw only this machine (a path such as follower/looking/lookalgo) and "
                   "the machines nested in it.")
@click.option("--format", "format_", type=click.Choice(FORMATS), default=None,
              help="Output format (default: from the -o suffix, else dot).")
@click.option("-o", "--output", "output", metavar="OUT",
              help="Write to OUT (atomically) instead of stdout.")
def graph(file: str, machine: str | None, format_: str | None, output: str | None) -> None:
    """Draw FILE's machines: states, nested machines as clusters, transitions labelled with
    their trigger, spawn start states marked, unreachable states and unused events greyed.

    Text formats (dot, mermaid, svg) go to stdout without -o; png needs -o or a pipe.
    Exit status: 0 drawn, 1 syntax error in FILE, 2 unusable input or options.
    """
    chosen = format_ or _from_suffix(output) or "dot"
    if output is not None:
        problem = output_problem(output)
        if problem is None and same_file(output, file):
            problem = f"'{output}' is the program itself"
        if problem:
            fail(f"error: cannot write -o '{output}': {problem}", 2)
    if chosen in ("svg", "png") and shutil.which("dot") is None:
        fail(NO_DOT.format(chosen), 2)
    if chosen == "png" and output is None and sys.stdout.isatty():
        fail("error: --format png writes binary data: give -o OUT or pipe the output", 2)
    text = read_or_exit(file)
    try:
        program = link(parse(text, file))
    except LRPSyntaxError as error:
        fail(str(error), 1)
    try:
        drawn = (to_mermaid if chosen == "mermaid" else to_dot)(program, machine)
    except UnknownMachine as error:
        fail(f"error: {error}", 2)
    data = drawn.encode() if chosen in ("dot", "mermaid") else _render(drawn, chosen)
    if output is None:
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
        return
    try:
        write_atomically(output, data)
    except OSError as error:
        fail(f"error: cannot write '{output}': {error.strerror or error}", 2)


def _from_suffix(output: str | None) -> str | None:
    if output is None:
        return None
    lowered = output.lower()
    return next((f for s, f in BY_SUFFIX.items() if lowered.endswith(s)), None)


def _render(dot_text: str, chosen: str) -> bytes:
    """Graphviz's picture of the DOT text."""
    extra = [f"-Gdpi={DPI}"] if chosen == "png" else []
    try:
        done = subprocess.run(["dot", f"-T{chosen}", *extra], input=dot_text.encode(),
                              capture_output=True, timeout=120, check=False)
    except (OSError, subprocess.TimeoutExpired) as error:
        fail(f"error: Graphviz 'dot' failed: {error}", 2)
    if done.returncode != 0:
        first = done.stderr.decode(errors="replace").strip().splitlines()[:1]
        fail(f"error: Graphviz 'dot' failed: {' '.join(first) or done.returncode}", 2)
    return done.stdout
