"""Breakpoints from the page (issue 9), in a real browser on a real `lrp edit --sim line`:
click a state's breakpoint dot or an edge, see the run pause there with the status line
saying so, resume, clear it; a second page sees the same breakpoints."""

from __future__ import annotations

from typing import Any

from .conftest import VIEWPORT, Server
from .helpers import TIMEOUT_MS, active_state, status, step_count, toasted, wait_until

PAUSE_S = 90.0  # the follower loses the line every few seconds of real time


def fired(page: Any, instance: str, label: str) -> int:
    """How many times the page was told that `label` fired in `instance`."""
    return int(page.evaluate(f"window.lrpPage.fired[{f'{instance} {label}'!r}] ?? 0"))


def resume(page: Any) -> None:
    """Resume and see steps taken (the run may stop again at the next hit: it is still set).

    Only ever click Resume on a pause no click has resumed yet: the status line still shows
    the pause until the server's next state message, and a second click then waits for a
    button that the running state has disabled."""
    steps = step_count(page)
    page.locator('[data-lrp-action="resume"]').click()
    wait_until(lambda: step_count(page) > steps, "steps after resuming")


def runs_past(page: Any, label: str) -> None:
    """With the breakpoint cleared, `label` fires again and again and the run goes on: a
    pause that a hit from before the clearing made is resumed."""
    seen = fired(page, "follower", label)

    def past() -> bool:
        if status(page).startswith("paused at breakpoint"):
            resume(page)  # once, and waits until the page shows the run going on
            return False
        return fired(page, "follower", label) > seen + 1

    wait_until(past, f"{label} firing again", PAUSE_S)
    steps = step_count(page)
    wait_until(lambda: step_count(page) > steps + 20, "the run going on")  # never paused
    assert status(page).startswith("running"), status(page)


def test_clicking_a_state_sets_a_breakpoint_the_run_pauses_on_entering_it(
    page: Any, browser: Any, server: Server
) -> None:
    node = page.locator('[data-lrp-state="follower/looking"]')
    node.locator("[data-lrp-breakpoint-toggle]").click()
    wait_until(lambda: node.get_attribute("data-breakpoint") == "true", "the breakpoint marker")
    other = browser.new_context(viewport=VIEWPORT).new_page()
    other.goto(server.url)
    shared = other.locator('[data-lrp-state="follower/looking"][data-breakpoint="true"]')
    shared.wait_for(timeout=TIMEOUT_MS)  # a second page sees it

    wait_until(lambda: status(page).startswith("paused at breakpoint follower/looking · step"),
               "paused at the breakpoint", PAUSE_S)
    assert "entered follower/looking" in page.locator("[data-lrp-hit]").inner_text()
    assert active_state(page, "follower") == "looking"
    wait_until(lambda: node.get_attribute("data-breakpoint-hit") == "true", "the hit shown")
    wait_until(lambda: status(other).startswith("paused at breakpoint follower/looking"),
               "the second page paused too")
    steps = step_count(page)
    page.wait_for_timeout(500)
    assert step_count(page) == steps  # paused: no step is taken

    resume(page)
    node.locator("[data-lrp-breakpoint-toggle]").click()  # clear it
    wait_until(lambda: node.get_attribute("data-breakpoint") is None, "the marker gone")
    shared.wait_for(state="detached", timeout=TIMEOUT_MS)
    runs_past(page, "t-looking")  # looking entered again, no pause
    assert node.get_attribute("data-breakpoint-hit") is None
    assert not page.locator("[data-lrp-hit]").is_visible()
    other.context.close()


def test_clicking_an_edge_sets_a_breakpoint_the_run_pauses_when_it_fires(page: Any) -> None:
    edge = page.locator('[data-lrp-transition="t-moving"]')
    edge.locator(".lrp-edge-label").click()
    wait_until(lambda: edge.get_attribute("data-breakpoint") == "true", "the edge's marker")
    assert edge.locator(".lrp-bp-mark").count() == 1
    wait_until(lambda: status(page).startswith("paused at breakpoint t-moving in follower"),
               "paused at the transition", PAUSE_S)
    detail = page.locator("[data-lrp-hit]").inner_text()
    assert "transition t-moving (looking->moving) in follower" in detail
    assert active_state(page, "follower") == "moving"
    wait_until(lambda: edge.get_attribute("data-breakpoint-hit") == "true", "the hit edge")
    wait_until(lambda: toasted(page, "breakpoint"), "a breakpoint toast")

    resume(page)
    edge.locator(".lrp-edge-label").click()  # clear it
    wait_until(lambda: edge.get_attribute("data-breakpoint") is None, "the marker gone")
    assert edge.locator(".lrp-bp-mark").count() == 0
    runs_past(page, "t-moving")
    assert edge.get_attribute("data-breakpoint-hit") is None


def test_a_hit_in_a_nested_machine_shows_that_machine(page: Any) -> None:
    page.locator('[data-lrp-state="follower/looking"]').click()  # drill into lookalgo
    node = page.locator('[data-lrp-state="follower/looking/lookalgo/lookright"]')
    node.locator("[data-lrp-breakpoint-toggle]").click()
    wait_until(lambda: node.get_attribute("data-breakpoint") == "true", "the marker")
    page.locator(".lrp-crumb", has_text="follower").click()  # back to the follower
    page.locator('[data-lrp-state="follower/moving"]').wait_for(timeout=TIMEOUT_MS)
    wait_until(lambda: status(page).startswith(
        "paused at breakpoint follower/looking/lookalgo/lookright"), "paused in lookalgo",
        PAUSE_S)
    # the diagram went to the instance that hit, the state outlined
    wait_until(lambda: node.get_attribute("data-breakpoint-hit") == "true", "the hit shown")
    assert active_state(page, "follower/looking/lookalgo") == "lookright"
    node.locator("[data-lrp-breakpoint-toggle]").click()
    wait_until(lambda: node.get_attribute("data-breakpoint") is None, "the marker gone")
    resume(page)
    wait_until(lambda: status(page).startswith("running"), "running")
