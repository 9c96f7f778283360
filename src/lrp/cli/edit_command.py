"""``lrp edit``: the live programming environment, in the browser.

Composes the layers: the robot backend (the bare interpreter, or the simulator through
`lrp.cli.simulated`), the one run loop (`lrp.runtime.runner`), and the server (`lrp.ui`).
Prints the page's URL with its access token as the first stdout line starting with
``http``; Ctrl-C or SIGTERM stop it with the program saved (exit status 0).
"""

from __future__ import annotations

import os
import sys
import threading
import webbrowser
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click

from ..language import LRPSyntaxError, Program, parse
from ..language.modules import link
from ..runtime import Interpreter
from ..runtime.backend import BackendError, HeadlessBackend, RobotBackend
from ..runtime.pacing import Pacing
from ..runtime.runner import Runner
from .option_types import (
    BLOCK_TIMEOUT_HELP,
    DEFAULT_BLOCK_TIMEOUT_MS,
    MAX_DELAY_MS,
    FiniteFloat,
)
from .option_types import block_timeout as block_timeout_ms
from .source import InputError, fail, read_text

DEFAULT_DELAY_MS = 10.0


def _display_available() -> bool:
    if os.environ.get("CI"):
        return False
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def _read_or_create(file: str) -> str:
    """FILE's text; a FILE that does not exist is created from the template."""
    from ..ui.files import TEMPLATE, SaveError, atomic_write

    path = Path(file)
    if not path.exists() and not path.is_symlink():
        if not path.parent.is_dir():
            fail(f"error: cannot create '{file}': its folder does not exist", 2)
        try:
            atomic_write(path, TEMPLATE)
        except SaveError as error:
            fail(f"error: cannot create '{file}': {error}", 2)
        click.echo(f"created {file} from a template", err=True)
        return TEMPLATE
    try:
        return read_text(path)
    except InputError as error:
        fail(str(error), 2)


def _parse_quietly(text: str, file: str) -> Program | None:
    try:
        return link(parse(text, file))  # its modules, if it imports any
    except (LRPSyntaxError, RecursionError):
        return None


def _backend(sim_world: str | None, world_file: str | None, delay: float | None
             ) -> tuple[RobotBackend, float, Pacing, Any]:
    """The backend, its time per step, its pacing, and the page's simulator (or None)."""
    if sim_world is None and world_file is None:
        delay_ms = DEFAULT_DELAY_MS if delay is None else delay
        return HeadlessBackend(), delay_ms, Pacing(delay_ms=delay_ms), None
    from . import simulated
    from .edit_sim import SimFrames

    world = simulated.choose_world(sim_world, world_file)
    backend = simulated.SimBackend(world)
    backend.setup()
    frames = SimFrames(backend.simulation)
    return backend, simulated.STEP_MS, Pacing(delay_ms=delay or 0.0, speed=1.0), frames


@click.command()
@click.argument("file", metavar="FILE")
@click.option("--sim", "sim_world", metavar="WORLD",
              help="Run on the built-in simulator in this built-in world (e.g. line).")
@click.option("--world", "world_file", metavar="W.toml",
              help="Run on the simulator in the world described by this file.")
@click.option("--host", default="127.0.0.1", show_default=True, metavar="H",
              help="Address to listen on; anything but loopback lets others reach a server "
                   "that runs Python (the token is still needed).")
@click.option("--port", default=0, type=click.IntRange(0, 65535), show_default=True,
              metavar="P", help="Port to listen on; 0 picks a free one.")
@click.option("--no-browser", is_flag=True, help="Do not open a browser; just print the URL.")
@click.option("--delay", type=click.FloatRange(min=0, max=10_000), metavar="MS",
              help=f"Wall time between two steps, ms [default: {DEFAULT_DELAY_MS:g}, with "
                   "the simulator 0]; the page's slider changes it.")
@click.option("--block-timeout", type=FiniteFloat(min=0, max=MAX_DELAY_MS), metavar="MS",
              default=DEFAULT_BLOCK_TIMEOUT_MS, help=BLOCK_TIMEOUT_HELP)
@click.option("--update-policy", type=click.Choice(["local", "paper"]), default="local",
              show_default=True,
              help="What an edit that leaves a running part undefined restarts: local, only "
                   "that state or instance (renames keep running); paper, the whole program.")
def edit(file: str, sim_world: str | None, world_file: str | None, host: str, port: int,
         no_browser: bool, delay: float | None, block_timeout: float,
         update_policy: str) -> None:
    """Edit FILE in the browser while it runs: the program, its machines, active states
    and variables, live (the paper's live programming environment).

    Every change that parses is applied to the running program and saved to FILE. A FILE
    that does not exist is created from a small template; one with a syntax error opens
    with the error shown, and runs once it parses. Ctrl-C stops (exit status 0).
    """
    if sim_world is not None and world_file is not None:
        raise click.UsageError("--sim and --world exclude each other: give one")
    from ..ui.security import LOOPBACK, Access
    from ..ui.serve import bind, serve

    raw = _read_or_create(file)
    program = _parse_quietly(raw.replace("\r\n", "\n"), file)
    try:
        sock = bind(host, port)
    except OSError as error:
        fail(f"error: cannot listen on {host}:{port}: "
             f"{(error.strerror or str(error)).lower()}", 2)
    try:
        backend, step_ms, pacing, frames = _backend(sim_world, world_file, delay)
    except BackendError as error:
        sock.close()
        fail(str(error), 2)
    hooks: dict[str, Any] = {}
    if frames is not None:
        hooks["between_steps"] = frames.between_steps
    timeout = block_timeout_ms(block_timeout)

    def make(program: Program, subscribers: Sequence[Any]) -> Interpreter:
        return Interpreter(program, backend.bindings(), backend.clock,
                           subscribers=subscribers, block_timeout_ms=timeout,
                           update_policy=update_policy)

    runner = Runner(backend, program, step_ms=step_ms, pacing=pacing,
                    observers=[backend.on_record], make=make, **hooks)
    access = Access(host=host, port=sock.getsockname()[1])
    if host not in LOOPBACK:
        click.echo(f"warning: listening on {host}: anyone who can reach this address and "
                   "has the token can run Python code on this machine", err=True)
    url = access.url()
    click.echo(url)
    sys.stdout.flush()
    if program is None:
        click.echo(f"{file} has a syntax error: nothing runs until it parses (see the page)",
                   err=True)
    click.echo(f"serving {file} (Ctrl-C to stop)", err=True)

    def open_browser() -> None:
        threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()

    try:
        served = serve(runner, Path(file), file, raw, sock=sock, access=access, sim=frames,
                       on_ready=None if no_browser or not _display_available()
                       else open_browser)
    finally:
        sock.close()
        try:
            backend.close()
        except BackendError as error:
            click.echo(str(error), err=True)
    if not served.saved:
        fail(f"error: could not save {file}: {served.save_error}; the last text was not "
             "written", 1)
    click.echo(f"stopped; {file} saved", err=True)
