"""The diagram's layout in a real browser: a long machine is wrapped into rows that fit the
pane, the line follower's machines are laid out as they always were, and an edit moves no
state of either."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from .conftest import VIEWPORT, Server, start_server, stop_server
from .helpers import TIMEOUT_MS, diagram_zoom, go_to_line_end, layout_boxes, wait_until

#: ELK's layered layout of the line follower's machines: the states of each layer (left to
#: right) and each state's y. x follows from the widths of the labels (the font's): each
#: layer starts 110 px right of the widest box of the one before, the first at x = 12. These
#: are the positions the page has drawn since the layout came in (checked against the page
#: before long machines were wrapped).
FOLLOWER = [{"*": 19.0}, {"bumpturn": 12.0, "end": 76.0}, {"looking": 12.0}, {"moving": 12.0}]
LOOKALGO = [{"lookright": 52 / 3}, {"returnright": 23.0}, {"lookleft": 23.0},
            {"returnleft": 52 / 3}]
LAYER_GAP = 110.0


def assert_layers(found: dict[str, tuple[float, ...]], layers: list[dict[str, float]]) -> None:
    assert set(found) == {name for layer in layers for name in layer}
    x = 12.0
    for layer in layers:
        for name, y in layer.items():
            assert found[name][0] == pytest.approx(x, abs=0.01), (name, found[name], x)
            assert found[name][1] == pytest.approx(y, abs=0.01), (name, found[name], y)
            assert found[name][3] == (30.0 if name == "*" else 34.0)
        x += max(found[name][2] for name in layer) + LAYER_GAP


def fitted_zoom(found: dict[str, tuple[float, ...]], pane: tuple[float, float]) -> float:
    """The zoom of the fit button's view of these boxes (layout.ts fitView)."""
    x0 = min(b[0] for b in found.values()) - 30
    x1 = max(b[0] + b[2] for b in found.values()) + 30
    y0 = min(b[1] for b in found.values()) - 40
    y1 = max(b[1] + b[3] for b in found.values()) + 40
    return min(1.4, pane[0] / (x1 - x0), pane[1] / (y1 - y0))


def pane_size(page: Any) -> tuple[float, float]:
    size = page.evaluate("(() => { const h = document.getElementById('lrp-diagram');"
                         " return [h.clientWidth, h.clientHeight]; })()")
    return float(size[0]), float(size[1])


def test_the_line_followers_machines_lay_out_as_before(page: Any) -> None:
    page.locator('[data-lrp-state="follower/moving"]').wait_for(timeout=TIMEOUT_MS)
    follower = layout_boxes(page, "follower/")
    assert_layers(follower, FOLLOWER)
    # fitted as one row, as before: the wrapping is for long machines only
    assert diagram_zoom(page) == pytest.approx(fitted_zoom(follower, pane_size(page)), rel=1e-6)
    assert not page.locator("#lrp-diagram.lrp-far").count()

    page.locator('[data-lrp-state="follower/looking"]').click()
    page.locator('[data-lrp-state="follower/looking/lookalgo/lookleft"]').wait_for(timeout=TIMEOUT_MS)
    lookalgo = layout_boxes(page, "follower/looking/lookalgo/")
    assert_layers(lookalgo, LOOKALGO)
    assert diagram_zoom(page) == pytest.approx(fitted_zoom(lookalgo, pane_size(page)), rel=1e-6)


def test_a_300_state_ring_is_wrapped_into_rows_that_fit_the_pane(
    big_page: tuple[Any, Server],
) -> None:
    page, _ = big_page
    found = layout_boxes(page, "big/")
    assert len(found) == 301
    w, h = pane_size(page)
    zoom = diagram_zoom(page)
    # one row of 300 states fits at zoom 0.009 (names 0.1 px high); the rows fit at 0.18
    assert zoom > 0.1, zoom
    assert zoom == pytest.approx(fitted_zoom(found, (w, h)), rel=1e-6)
    # the drawing as shown: inside the pane, of about the pane's aspect
    shown = page.evaluate("""() => {
        const r = [...document.querySelectorAll('#lrp-diagram [data-lrp-state]')]
          .map((g) => g.getBoundingClientRect());
        const pane = document.getElementById('lrp-diagram').getBoundingClientRect();
        return [Math.min(...r.map((b) => b.left)) - pane.left,
                Math.min(...r.map((b) => b.top)) - pane.top,
                Math.max(...r.map((b) => b.right)) - pane.left,
                Math.max(...r.map((b) => b.bottom)) - pane.top];
    }""")
    left, top, right, bottom = shown
    assert left >= 0 and top >= 0 and right <= w and bottom <= h, (shown, w, h)
    aspect = (right - left) / (bottom - top)
    assert (w / h) / 1.5 < aspect < (w / h) * 1.5, (aspect, w / h)
    # rows read in the program's order: each state's successor is right of it in its row, or
    # starts the next row further left
    rows = 1
    for i in range(299):
        a, b = found[f"s{i}"], found[f"s{i + 1}"]
        if abs(b[1] - a[1]) < 34:
            assert b[0] > a[0], (i, a, b)
        else:
            assert b[1] > a[1] and b[0] < a[0], (i, a, b)
            rows += 1
    assert rows >= 10, rows
    # no two boxes overlap
    ordered = sorted(found.values())
    for i, a in enumerate(ordered):
        for b in ordered[i + 1:]:
            if b[0] >= a[0] + a[2]:
                break
            assert b[1] >= a[1] + a[3] or a[1] >= b[1] + b[3], (a, b)


def test_an_edit_in_a_wrapped_machine_moves_no_state(big_page: tuple[Any, Server]) -> None:
    page, server = big_page
    before = layout_boxes(page, "big/")
    zoom = diagram_zoom(page)
    go_to_line_end(page, 3)  # (state k0)
    page.keyboard.press("ArrowLeft")
    page.keyboard.type("1")  # k0 -> k01
    page.locator('[data-lrp-state="big/k01"]').wait_for(timeout=TIMEOUT_MS)
    # a new state with a transition from a state in the middle of the rows, in one change
    page.keyboard.press("End")
    page.keyboard.insert_text("\n  (state extra)\n  (ontime 50 s150 -> extra t-extra)")
    page.locator('[data-lrp-state="big/extra"]').wait_for(timeout=TIMEOUT_MS)
    page.locator('[data-lrp-transition="t-extra"]').wait_for(state="attached", timeout=TIMEOUT_MS)
    after = layout_boxes(page, "big/")
    for name, box in before.items():
        if name != "k0":
            assert after[name] == box, f"{name} moved: {box} -> {after[name]}"
    assert "k0" not in after
    for new in ("k01", "extra"):
        box = after[new]
        for name, other in after.items():
            if name != new:
                assert (box[0] >= other[0] + other[2] or other[0] >= box[0] + box[2]
                        or box[1] >= other[1] + other[3] or other[1] >= box[1] + box[3]), name
    assert diagram_zoom(page) == zoom  # an edit does not re-fit the view
    wait_until(lambda: "(state extra)" in server.file.read_text(), "the edit saved to the file")


def test_a_machine_typed_state_after_state_wraps_into_rows(browser: Any, tmp_path: Path) -> None:
    file = tmp_path / "grow.lrp"
    file.write_text("(machine grow\n  (state g0))\n(spawn grow g0)\n")
    server = start_server(file)
    context = browser.new_context(viewport=VIEWPORT)
    try:
        page = context.new_page()
        page.goto(server.url)
        page.locator('[data-lrp-state="grow/g0"]').wait_for(timeout=TIMEOUT_MS)
        seen: dict[str, tuple[float, ...]] = {}
        for i in range(1, 16):
            # the new state and its transition from the one before, at the end of the machine
            # (the end of line 2i), in one change
            go_to_line_end(page, 2 * i)
            page.keyboard.press("ArrowLeft")  # inside the machine's closing parenthesis
            page.keyboard.insert_text(f"\n  (state g{i})\n  (ontime 100000 g{i - 1} -> g{i})")
            page.locator(f'[data-lrp-state="grow/g{i}"]').wait_for(timeout=TIMEOUT_MS)
            found = layout_boxes(page, "grow/")
            for name, box in seen.items():
                assert found[name] == box, f"{name} moved: {box} -> {found[name]}"
            seen = found
        assert len(seen) == 16
        rows = {box[1] for box in seen.values()}
        assert len(rows) >= 2, seen
        ordered = sorted(seen.values())
        for i, a in enumerate(ordered):
            for b in ordered[i + 1:]:
                assert (b[0] >= a[0] + a[2] or a[0] >= b[0] + b[2]
                        or b[1] >= a[1] + a[3] or a[1] >= b[1] + b[3]), (a, b)
        # fitted, the rows show the states at least as large as the wrapping's threshold
        page.locator("#lrp-fit").click()
        assert diagram_zoom(page) >= 0.35, seen
    finally:
        context.close()
        stop_server(server)
