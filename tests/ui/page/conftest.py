"""End-to-end fixtures: a real `lrp edit` subprocess and Debian's Chromium through Playwright.

Each test gets its own server on a temporary copy of examples/line_follower.lrp, so tests
never see each other's edits. Chromium is /usr/bin/chromium (`make browser` installs it);
Playwright's own browser download (`playwright install`) is never used.
"""

from __future__ import annotations

import os
import queue
import shlex
import shutil
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from .helpers import ring

ROOT = Path(__file__).resolve().parents[3]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]
VIEWPORT = {"width": 1280, "height": 800}
STARTUP_S = 60.0


@dataclass
class Server:
    """A running `lrp edit FILE --sim line --port 0 --no-browser`."""

    process: subprocess.Popen[str]
    url: str
    file: Path
    output: list[str] = field(default_factory=list)


def _command(file: Path, extra: tuple[str, ...]) -> list[str]:
    # LRP_EDIT_COMMAND lets a developer point the tests at another build of the server.
    base = shlex.split(os.environ.get("LRP_EDIT_COMMAND", "")) or [sys.executable, "-m", "lrp"]
    # relative to the server's working folder, as a user types it (the page shows it)
    return [*base, "edit", file.name, "--sim", "line", "--port", "0", "--no-browser", *extra]


def start_server(file: Path, *extra: str) -> Server:
    process = subprocess.Popen(
        _command(file, extra), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        cwd=file.parent, env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    lines: queue.Queue[str | None] = queue.Queue()
    output: list[str] = []

    def pump() -> None:
        assert process.stdout is not None
        for line in process.stdout:
            output.append(line)
            lines.put(line)
        lines.put(None)

    threading.Thread(target=pump, daemon=True).start()
    while True:
        try:
            line = lines.get(timeout=STARTUP_S)
        except queue.Empty:
            process.kill()
            raise RuntimeError(f"lrp edit printed no URL: {''.join(output)}") from None
        if line is None:
            raise RuntimeError(f"lrp edit exited early ({process.wait()}): {''.join(output)}")
        if line.startswith("http"):
            return Server(process, line.strip(), file, output)


def stop_server(server: Server) -> None:
    if server.process.poll() is None:
        server.process.send_signal(signal.SIGINT)
        try:
            server.process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.process.kill()
            server.process.wait()
    if server.process.stdout is not None:
        server.process.stdout.close()


# Package scope: Playwright's sync API runs an event loop in this thread while it is open, and
# other tests (asyncio.run) must not find it running.
@pytest.fixture(scope="package")
def browser() -> Iterator[object]:
    from playwright.sync_api import sync_playwright

    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: run `make browser` (apt-get install chromium)")
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


@pytest.fixture
def program(tmp_path: Path) -> Path:
    target = tmp_path / "line_follower.lrp"
    shutil.copyfile(ROOT / "examples" / "line_follower.lrp", target)
    return target


@pytest.fixture
def server(program: Path, request: pytest.FixtureRequest) -> Iterator[Server]:
    """Options for `lrp edit` come from indirect parametrization, when a test needs them."""
    running = start_server(program, *getattr(request, "param", ()))
    yield running
    stop_server(running)


# Every toast the page shows, recorded as it is added (`helpers.toasted`): a toast closes by
# itself after a few seconds, which a test on a loaded machine can take to get round to it.
RECORD_TOASTS = """
window.lrpToasts = [];
new MutationObserver((changes) => {
  for (const change of changes)
    for (const node of change.addedNodes)
      if (node instanceof Element && node.hasAttribute("data-lrp-toast"))
        window.lrpToasts.push(node.getAttribute("data-lrp-toast"));
}).observe(document, {childList: true, subtree: true});
"""


def open_page(browser, server: Server, init_script: str) -> Iterator[object]:  # type: ignore[no-untyped-def]
    """A fixture's body: the page of `server` in a fresh context that runs `init_script`
    first, once its follower is drawn; afterwards, no error may have been thrown in it."""
    context = browser.new_context(viewport=VIEWPORT)
    context.add_init_script(init_script)
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(server.url)
    page.wait_for_selector('[data-lrp-instance="follower"]')
    yield page
    context.close()
    assert not errors, f"errors in the page: {errors}"


@pytest.fixture
def page(browser, server: Server) -> Iterator[object]:  # type: ignore[no-untyped-def]
    yield from open_page(browser, server, RECORD_TOASTS)


@pytest.fixture
def big_page(browser: Any, tmp_path: Path) -> Iterator[tuple[Any, Server]]:
    """The page of a server on bench/page_bench.py's 300-state machine (`helpers.ring`),
    once its last state is drawn."""
    file = tmp_path / "big.lrp"
    file.write_text(ring(300))
    server = start_server(file)
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        page.goto(server.url)
        # ELK lays 300 states out twice (one row, then wrapped): allow a loaded machine time
        page.wait_for_selector('[data-lrp-state="big/s299"]', timeout=180_000)
        yield page, server
    finally:
        context.close()
        stop_server(server)
    assert not errors, f"errors in the page: {errors}"
