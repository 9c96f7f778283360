"""The editor's warnings from the server's checks, in a real browser: a check that changes
nothing leaves CodeMirror alone, and marks an edit swept away come back with the next check."""

from __future__ import annotations

from typing import Any

from .conftest import Server
from .helpers import TIMEOUT_MS, go_to_line_end, replace_text, wait_until

WARNING = ".cm-content .cm-lintRange-warning"
SET = "window.lrpPage.diagnosticsSet()"
CHECKED = "window.lrpLatency.checkAt"


def test_a_check_that_changes_no_warning_leaves_the_marks_and_one_that_does_shows_them(
    page: Any, server: Server
) -> None:
    lonely = server.file.read_text().replace("  (state end))", "  (state end)\n  (state lonely))")
    replace_text(page, lonely)  # an unreachable state: a warning
    page.locator(WARNING).first.wait_for(timeout=TIMEOUT_MS)
    wait_until(lambda: page.evaluate(SET) >= 1, "the warning handed to the editor")
    shown = page.evaluate(SET)
    checked = page.evaluate(CHECKED)
    go_to_line_end(page, 1)  # a comment: the same warning, at the same place
    page.keyboard.type(" x")
    wait_until(lambda: page.evaluate(CHECKED) > checked, "the check of the comment's edit")
    page.wait_for_timeout(400)  # past the 250 ms the check may wait for a diagram
    assert page.evaluate(SET) == shown
    assert page.locator(WARNING).count() == 1
    # the whole text replaced (by itself): its marks are gone, and the same warning back
    # from the server is shown again
    replace_text(page, lonely)
    wait_until(lambda: page.evaluate(SET) > shown, "the warning handed to the editor again")
    page.locator(WARNING).first.wait_for(timeout=TIMEOUT_MS)
    assert page.locator(WARNING).count() == 1
