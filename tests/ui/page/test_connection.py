"""The page when its connection to the server drops, in a real browser on a real run."""

from __future__ import annotations

import json
import os
import signal
import time
from collections.abc import Iterator
from typing import Any

import pytest

from .conftest import Server, open_page
from .helpers import go_to_line_end, status, wait_until

#: Keeps every WebSocket the page opens in `window.lrpSockets`, so a test can make one of
#: them look closed to the page.
KEEP_SOCKETS = """(() => {
  const Native = window.WebSocket; window.lrpSockets = [];
  const Kept = function (...args) {
    const socket = new Native(...args);
    window.lrpSockets.push(socket);
    return socket;
  };
  Kept.prototype = Native.prototype;
  for (const k of ["CONNECTING", "OPEN", "CLOSING", "CLOSED"]) Kept[k] = Native[k];
  window.WebSocket = Kept;
})();"""

#: A `state` message of the running program (docs/protocol.md), as the server sends them.
HELD_STATE = {
    "type": "state", "full": False, "step": 987654, "time_ms": 1000.0, "status": "running",
    "steps_per_s": 1000.0, "delay_ms": 0, "speed": 1, "program_version": 1,
    "text_version": 1, "stuck": None,
}

#: In one go: type a character (its edit goes out, and the live views wait for its diagram,
#: up to HOLD_MS = 80 ms), get a `state` while they wait, then lose the connection.
TYPE_GET_STATE_AND_DROP = """async (state) => {
  const sent = window.lrpPage.editSent;
  document.execCommand("insertText", false, " ");
  await new Promise((resolve) => setTimeout(resolve, 0));  // CodeMirror reads the change
  if (window.lrpPage.editSent === sent) return "the keystroke sent no edit";
  const socket = window.lrpSockets[window.lrpSockets.length - 1];
  socket.dispatchEvent(new MessageEvent("message", {data: JSON.stringify(state)}));
  socket.dispatchEvent(new CloseEvent("close"));
  socket.onmessage = null;  // closed: what the server wrote before it stopped never arrives
  return performance.now() - window.lrpPage.editSent < 80 ? "dropped" : "too late";
}"""


#: How often the keystroke and the drop are tried before a page that is always too late fails.
ATTEMPTS = 5


@pytest.fixture
def kept_page(browser: Any, server: Server) -> Iterator[Any]:
    yield from open_page(browser, server, KEEP_SOCKETS)


def test_a_state_held_for_a_keystroke_does_not_hide_that_the_page_is_offline(
    kept_page: Any, server: Server
) -> None:
    page = kept_page
    wait_until(lambda: status(page).startswith("running"), "the run's status")
    go_to_line_end(page, 1)  # a comment: the edit changes nothing that runs
    # The server stops answering (as a dead one): nothing it sends can change the status.
    # On a loaded machine the page may take longer than HOLD_MS from the keystroke to the
    # drop, so the state would not be held any more: then the page reconnects and it is
    # tried again (the outcome is only judged once the drop came within the hold).
    for attempt in range(ATTEMPTS):
        os.kill(server.process.pid, signal.SIGSTOP)
        outcome = page.evaluate(TYPE_GET_STATE_AND_DROP, HELD_STATE)
        if outcome != "too late" or attempt == ATTEMPTS - 1:
            break
        os.kill(server.process.pid, signal.SIGCONT)
        wait_until(lambda: status(page).startswith("running"), "the page to reconnect")
    try:
        assert outcome == "dropped", outcome
        assert status(page).startswith("disconnected")
        time.sleep(0.5)  # past HOLD_MS: the held views are released
        # the retry's new socket waits for the stopped server: the page is still offline
        assert status(page).startswith("disconnected"), status(page)
        assert "987,654" not in status(page)
    finally:
        os.kill(server.process.pid, signal.SIGCONT)
    wait_until(lambda: status(page).startswith("running"), "the page to reconnect")
    assert json.loads(page.evaluate("JSON.stringify(window.lrpSockets.length)")) >= 2
