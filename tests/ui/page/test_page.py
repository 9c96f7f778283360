"""The issue's acceptance list, in a real browser on a real `lrp edit --sim line` run."""

from __future__ import annotations

import time
from typing import Any

import pytest

from .conftest import VIEWPORT, Server
from .helpers import (
    TIMEOUT_MS,
    active_state,
    boxes,
    go_to_line_end,
    pose,
    replace_text,
    status,
    step_count,
    toasted,
    wait_until,
    without_state,
)

NEW_LINES = "\n  (state extra)\n  (on intheline end -> extra t-extra)"


def test_tree_and_diagram_show_the_active_state(page: Any) -> None:
    tree = page.locator('[data-lrp-instance="follower"]')
    assert tree.is_visible()
    active = page.locator('[data-lrp-state^="follower/"][data-active="true"]')
    active.first.wait_for(timeout=TIMEOUT_MS)
    assert active.count() == 1
    shown = active.get_attribute("data-lrp-state")
    assert shown in {f"follower/{s}" for s in ("looking", "moving", "bumpturn", "end")}
    states = {
        page.locator("[data-lrp-state]").nth(i).get_attribute("data-lrp-state")
        for i in range(page.locator("[data-lrp-state]").count())
    }
    assert states == {f"follower/{s}" for s in ("moving", "looking", "bumpturn", "end")}
    assert status(page).startswith("running")


def test_typed_state_and_transition_appear_without_restart_and_nothing_moves(
    page: Any, server: Server
) -> None:
    before = boxes(page, "follower/")
    steps = step_count(page)
    go_to_line_end(page, 36)  # (eps bumpturn -> looking t-bumplook)
    page.keyboard.type(NEW_LINES, delay=15)
    page.locator('[data-lrp-state="follower/extra"]').wait_for(timeout=TIMEOUT_MS)
    page.locator('[data-lrp-transition="t-extra"]').wait_for(timeout=TIMEOUT_MS)
    update = page.locator("[data-lrp-update]")
    wait_until(lambda: update.get_attribute("data-lrp-update") == "continued", "a continued update")
    assert step_count(page) >= steps  # not restarted from zero
    after = boxes(page, "follower/")
    for name, box in before.items():
        assert after[name] == box, f"{name} moved: {box} -> {after[name]}"
    extra = after["follower/extra"]
    for name, box in before.items():  # the new node overlaps none of the old ones
        assert (extra[0] >= box[0] + box[2] or box[0] >= extra[0] + extra[2]
                or extra[1] >= box[1] + box[3] or box[1] >= extra[1] + extra[3]), name
    # the program file on disk has the edit (saved shortly after the change)
    # (the texts typed on the way there are saved too: wait for the last one)
    wait_until(lambda: "(on intheline end -> extra t-extra)" in server.file.read_text(),
               "the edit saved to the file")
    assert "(state extra)" in server.file.read_text()


def test_deleting_the_active_state_reports_a_restart(page: Any, server: Server) -> None:
    for _ in range(20):  # pause while follower/moving is active
        wait_until(lambda: active_state(page, "follower") == "moving", "follower/moving active")
        page.locator('[data-lrp-action="pause"]').click()
        wait_until(lambda: status(page).startswith("paused"), "paused")
        time.sleep(0.3)
        if active_state(page, "follower") == "moving":
            break
        page.locator('[data-lrp-action="resume"]').click()
        wait_until(lambda: status(page).startswith("running"), "running")
    assert active_state(page, "follower") == "moving"
    replace_text(page, without_state(server.file.read_text(), "moving"))
    update = page.locator("[data-lrp-update]")
    wait_until(lambda: update.get_attribute("data-lrp-update") == "restarted", "a restart")
    wait_until(lambda: toasted(page, "restarted"), "a restart toast")
    wait_until(lambda: page.locator('[data-lrp-state="follower/moving"]').count() == 0,
               "moving gone from the diagram")
    assert page.locator('[data-lrp-instance="follower"]').is_visible()


def test_syntax_error_is_underlined_while_the_robot_keeps_moving(page: Any) -> None:
    go_to_line_end(page, 39)
    page.keyboard.type("\n(machine broken (state", delay=10)
    error = page.locator(".cm-lintRange-error")
    error.first.wait_for(timeout=TIMEOUT_MS)
    banner = page.locator("#lrp-banner")
    assert "last good program keeps running" in banner.inner_text()
    first_pose, first_steps = pose(page), step_count(page)
    wait_until(lambda: pose(page) != first_pose and step_count(page) > first_steps,
               "the robot moving on")
    assert status(page).startswith("running")
    assert error.first.is_visible()
    # fixing it clears the underline and the banner
    page.keyboard.type(" fixed))", delay=10)
    wait_until(lambda: error.count() == 0, "no syntax error shown")
    assert not banner.is_visible()


def test_pause_stops_the_robot_and_step_takes_one_step(page: Any) -> None:
    page.locator('[data-lrp-action="pause"]').click()
    wait_until(lambda: status(page).startswith("paused"), "paused")
    time.sleep(0.5)  # the step that was running when the pause came has ended
    steps, where = step_count(page), pose(page)
    time.sleep(0.6)
    assert step_count(page) == steps
    assert pose(page) == where
    page.locator('[data-lrp-action="step"]').click()
    wait_until(lambda: step_count(page) == steps + 1, "one step")
    time.sleep(0.3)
    assert step_count(page) == steps + 1
    assert status(page).startswith("paused")
    page.locator('[data-lrp-action="resume"]').click()
    wait_until(lambda: status(page).startswith("running"), "running again")
    wait_until(lambda: step_count(page) > steps + 1, "steps going on")


def test_editing_maxlook_in_the_variables_pane_is_used(page: Any) -> None:
    value = page.locator('[data-lrp-var="maxlook"] [data-lrp-value]')
    assert value.inner_text() == "100"
    value.click()
    field = page.locator('[data-lrp-var="maxlook"] input')
    field.fill("[1, ")
    field.press("Enter")
    error = page.locator('[data-lrp-var="maxlook"] .lrp-var-error')
    wait_until(lambda: error.inner_text() != "", "an error message for a bad literal")
    assert value.inner_text() == "100"
    field.fill("7")
    field.press("Enter")
    wait_until(lambda: value.inner_text() == "7", "maxlook = 7")
    # lookalgo's `time := [maxlook]` takes the new value the next time it is spawned
    page.locator('[data-lrp-instance="follower"]').click()

    def uses_new_value() -> bool:
        instance = page.locator('[data-lrp-instance="follower/looking/lookalgo"]')
        if instance.count() == 0:
            return False
        instance.click()
        shown = page.locator('[data-lrp-var="time"] [data-lrp-value]')
        if shown.count() == 0:
            return False
        try:
            time_value = int(shown.inner_text(timeout=1000))
        except ValueError:
            return False
        return time_value in {7 * 2**k for k in range(12)}

    wait_until(uses_new_value, "lookalgo's time starting from the new maxlook", 40)


def test_a_raising_block_shows_a_toast_that_closes_by_itself(page: Any, server: Server) -> None:
    text = server.file.read_text().replace(
        "(state end))", "(state end (onentry [1/0])))"
    ).replace("(on ending *-> end t-end)", "(on ending *-> end t-end)\n  (eps moving -> end)")
    replace_text(page, text)
    toast = page.locator("[data-lrp-toast]", has_text="ZeroDivisionError")
    toast.first.wait_for(timeout=TIMEOUT_MS)
    wait_until(lambda: toast.count() == 0, "the toast closing by itself", 15)
    log = page.locator(".lrp-log-entry", has_text="ZeroDivisionError").first
    assert ":" in log.locator(".lrp-where").inner_text()  # file:line:col


# the watchdog (--block-timeout) off: here the page's Interrupt button stops the block
@pytest.mark.parametrize("server", [("--block-timeout", "0")], indirect=True)
def test_a_runaway_block_is_interrupted_from_the_page(page: Any, server: Server) -> None:
    text = server.file.read_text().replace(
        "(var step := [1])", "(var step := [1]) (var spins := [[0]])"
    ).replace(
        "(state moving (running [motors.forward(step)]))",
        "(state moving (running [\n    spins[0] += 1\n    while spins[0] == 1: pass\n"
        "    motors.forward(step)]))",
    )
    replace_text(page, text)
    button = page.locator('[data-lrp-action="interrupt"]')
    button.wait_for(state="visible", timeout=40_000)
    assert "stuck" in page.locator(".lrp-stuck").inner_text()
    steps = step_count(page)
    button.click()
    button.wait_for(state="hidden", timeout=TIMEOUT_MS)
    wait_until(lambda: step_count(page) > steps + 5, "the program going on")
    assert status(page).startswith("running")


def test_a_second_page_sees_the_first_pages_edits(page: Any, browser: Any, server: Server) -> None:
    context = browser.new_context(viewport=VIEWPORT)
    other = context.new_page()
    other.goto(server.url)
    other.wait_for_selector('[data-lrp-instance="follower"]')
    go_to_line_end(page, 36)
    page.keyboard.type(NEW_LINES, delay=10)
    other.locator('[data-lrp-state="follower/extra"]').wait_for(timeout=TIMEOUT_MS)
    wait_until(lambda: "(state extra)" in other.locator(".cm-content").inner_text(),
               "the text in the second page")
    context.close()
