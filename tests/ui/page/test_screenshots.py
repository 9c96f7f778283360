"""Screenshots of the page in use, taken by the tests' browser.

`make screenshots` saves them under docs/ (shown in the README); a plain test run writes them
to a temporary folder, so the page states they show are checked on every run.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

from .helpers import TIMEOUT_MS, active_state, diagram_zoom, status, step_count, wait_until


def _target(tmp_path: Path, name: str) -> Path:
    folder = Path(os.environ.get("LRP_SCREENSHOTS_DIR") or tmp_path)
    folder.mkdir(parents=True, exist_ok=True)
    return folder / name


def _png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, path


def test_screenshots_of_the_page_in_use(page: Any, tmp_path: Path) -> None:
    # 1. the line follower on the simulated world, after a few seconds of following
    trail = page.locator("[data-lrp-pose]")
    trail.wait_for(timeout=TIMEOUT_MS)
    wait_until(lambda: step_count(page) > 400, "a few seconds of following")
    wait_until(lambda: active_state(page, "follower") == "looking", "follower looking")
    shot = _target(tmp_path, "screenshot-line-follower.png")
    page.screenshot(path=str(shot))
    _png(shot)

    # 2. the diagram drilled into lookalgo (click the spawning state `looking`), paused while
    # lookalgo runs so that the picture shows its active state
    wait_until(lambda: active_state(page, "follower") == "looking", "follower looking")
    page.locator('[data-lrp-state="follower/looking"]').click()
    page.locator('[data-lrp-state="follower/looking/lookalgo/lookleft"]').wait_for(timeout=TIMEOUT_MS)
    lookalgo = page.locator('[data-lrp-state^="follower/looking/lookalgo/"][data-active="true"]')
    for _ in range(30):
        wait_until(lambda: lookalgo.count() == 1, "an active lookalgo state")
        page.locator('[data-lrp-action="pause"]').click()
        wait_until(lambda: status(page).startswith("paused"), "paused")
        time.sleep(0.3)
        if lookalgo.count() == 1:
            break
        page.locator('[data-lrp-action="resume"]').click()
    assert lookalgo.count() == 1
    page.locator('[data-lrp-instance="follower/looking/lookalgo"]').wait_for(timeout=TIMEOUT_MS)
    shot = _target(tmp_path, "screenshot-lookalgo.png")
    page.screenshot(path=str(shot))
    _png(shot)
    page.locator('[data-lrp-action="resume"]').click()
    wait_until(lambda: status(page).startswith("running"), "running")

    # 3. a notification: a block that fails shows a toast (and a gutter marker at its line)
    page.locator('[data-lrp-instance="follower"]').click()
    page.locator(".cm-content .cm-line").nth(5).click()  # line 6: (state moving (running [...]))
    page.keyboard.press("End")
    for _ in range(4):
        page.keyboard.press("ArrowLeft")  # before "]))"... inside the block, after "(step)"
    page.keyboard.insert_text(" + undefined_speed")
    page.keyboard.press("Home")
    page.keyboard.press("Home")
    toast = page.locator("[data-lrp-toast]", has_text="undefined_speed")
    toast.first.wait_for(timeout=30_000)
    page.locator(".lrp-notice-marker").first.wait_for(timeout=TIMEOUT_MS)
    time.sleep(0.5)  # the toasts' slide-in is over
    shot = _target(tmp_path, "screenshot-notification.png")
    page.screenshot(path=str(shot))
    _png(shot)


def test_screenshot_of_a_long_machine_wrapped_into_rows(big_page: Any, tmp_path: Path) -> None:
    # 4. the diagram of a 300-state ring, fitted in its pane: wrapped into rows, a grid of boxes
    page, _ = big_page
    assert diagram_zoom(page) > 0.1
    page.wait_for_timeout(300)
    shot = _target(tmp_path, "screenshot-long-machine.png")
    page.locator("#lrp-diagram").screenshot(path=str(shot))
    _png(shot)
