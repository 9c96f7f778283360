"""The page asks for `program_delta`s (docs/protocol.md): the machines it builds from them,
edit after edit, are those a page opened afterwards gets whole in its `hello`."""

from __future__ import annotations

import json
from typing import Any

from .conftest import VIEWPORT, Server
from .helpers import TIMEOUT_MS, go_to_line_end, replace_text, wait_until

MACHINES = "JSON.stringify(window.lrpPage.machines())"


def test_the_machines_built_from_deltas_are_the_whole_program(
    page: Any, browser: Any, server: Server
) -> None:
    original = server.file.read_text()
    go_to_line_end(page, 37)  # (state end))
    page.keyboard.press("ArrowLeft")  # inside the last parenthesis of the machine
    page.keyboard.type("\n  (state extra)", delay=15)
    page.locator('[data-lrp-state="follower/extra"]').wait_for(timeout=TIMEOUT_MS)
    # a change of the machine nested in a state, and a new machine
    replace_text(page, original.replace("(state end))", "(state end)\n  (state extra))")
                 .replace("lookleft", "lookfirst") + "\n(machine other (state a))\n")
    wait_until(lambda: "other" in page.evaluate(MACHINES), "the new machine in the page")
    assert page.evaluate("window.lrpPage.programDeltas") >= 2
    built = json.loads(page.evaluate(MACHINES))
    context = browser.new_context(viewport=VIEWPORT)
    try:
        fresh = context.new_page()
        fresh.goto(server.url)
        fresh.wait_for_selector('[data-lrp-instance="follower"]')
        whole = json.loads(fresh.evaluate(MACHINES))
        assert fresh.evaluate("window.lrpPage.programDeltas") == 0
    finally:
        context.close()
    assert built == whole
    assert [m["path"] for m in whole] == ["follower", "follower/looking/lookalgo", "other"]
    assert "lookfirst" in [s["name"] for s in whole[1]["states"]]
