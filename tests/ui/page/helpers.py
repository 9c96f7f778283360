"""Reading and driving the page through its stable hooks (docs/protocol.md)."""

from __future__ import annotations

import re
import time
from typing import Any

TIMEOUT_MS = 20_000


def status(page: Any) -> str:
    return str(page.locator("[data-lrp-status]").inner_text())


def step_count(page: Any) -> int:
    match = re.search(r"step ([\d,]+)", status(page))
    assert match, status(page)
    return int(match.group(1).replace(",", ""))


def pose(page: Any) -> tuple[float, ...]:
    text = page.locator("[data-lrp-pose]").get_attribute("data-lrp-pose")
    assert text, "no robot pose shown"
    return tuple(float(v) for v in text.split(","))


def active_state(page: Any, instance: str) -> str:
    node = page.locator(f'[data-lrp-state^="{instance}/"][data-active="true"]')
    node.first.wait_for(timeout=TIMEOUT_MS)
    value = node.first.get_attribute("data-lrp-state")
    assert value is not None
    return value.rsplit("/", 1)[1]


def toasted(page: Any, kind: str) -> bool:
    """Whether the page has shown a toast of `kind` (still showing or closed since)."""
    return bool(page.evaluate(f"window.lrpToasts.includes({kind!r})"))


def wait_until(predicate: Any, what: str, timeout_s: float = 20.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def replace_text(page: Any, text: str) -> None:
    """Select everything in the editor and insert `text` (one change, as a paste would)."""
    page.locator(".cm-content").click()
    page.keyboard.press("Control+a")
    page.keyboard.insert_text(text)


def go_to_line_end(page: Any, line: int) -> None:
    """Put the cursor at the end of `line` (1-based) by clicking that line of the editor."""
    row = page.locator(".cm-content .cm-line").nth(line - 1)
    row.click()
    page.keyboard.press("End")


def boxes(page: Any, prefix: str) -> dict[str, tuple[float, float, float, float]]:
    found: dict[str, tuple[float, float, float, float]] = {}
    nodes = page.locator(f'[data-lrp-state^="{prefix}"]')
    for i in range(nodes.count()):
        node = nodes.nth(i)
        name = node.get_attribute("data-lrp-state")
        box = node.bounding_box()
        assert name and box
        found[name] = (box["x"], box["y"], box["width"], box["height"])
    return found


def without_state(text: str, state: str) -> str:
    """`text` with the `(state NAME ...)` form and every transition naming NAME removed."""
    start = text.index(f"(state {state}")
    depth, end = 0, start
    for end in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[end], 0)
        if depth == 0:
            break
    text = text[:start] + text[end + 1:]
    pattern = re.compile(
        rf"\((?:on|eps|ontime)\b[^()\[\]]*(?:\[[^\]]*\])?[^()]*(?<![\w-]){state}(?![\w-])[^()]*\)"
    )
    return pattern.sub("", text)


#: The drawn boxes of the states under a prefix, in the diagram's own coordinates (the
#: layout's, before the view's pan and zoom), and the wildcard node's box if there is one.
LAYOUT_BOXES = """(prefix) => {
  const found = {};
  for (const g of document.querySelectorAll('#lrp-diagram [data-lrp-state]')) {
    const name = g.getAttribute('data-lrp-state');
    if (!name.startsWith(prefix)) continue;
    const r = g.querySelector('rect');
    found[name] = ['x', 'y', 'width', 'height'].map((a) => Number(r.getAttribute(a)));
  }
  const w = document.querySelector('#lrp-diagram .lrp-wildcard-node circle');
  if (w) {
    const [cx, cy, r] = ['cx', 'cy', 'r'].map((a) => Number(w.getAttribute(a)));
    found['*'] = [cx - r, cy - r, 2 * r, 2 * r];
  }
  return found;
}"""


def layout_boxes(page: Any, prefix: str) -> dict[str, tuple[float, float, float, float]]:
    """The layout's boxes (x, y, width, height) of the states drawn under `prefix`, by state
    name without the prefix; the wildcard node as `*`."""
    found = page.evaluate(LAYOUT_BOXES, prefix)
    return {name.removeprefix(prefix): tuple(box) for name, box in found.items()}


def diagram_zoom(page: Any) -> float:
    """The diagram view's zoom (the scale of its transform)."""
    transform = page.locator("#lrp-diagram .lrp-diagram-tile > g").first.get_attribute("transform")
    match = re.search(r"scale\(([\d.e-]+)\)", transform or "")
    assert match, transform
    return float(match.group(1))


def ring(n: int) -> str:
    """bench/page_bench.py's 300-state machine: a ring of ontime transitions, and an
    isolated state k0 (on line 3) whose name the test edits."""
    states = "\n".join(f"  (state s{i})" for i in range(n))
    moves = "\n".join(f"  (ontime 50 s{i} -> s{(i + 1) % n})" for i in range(n))
    text = f"(machine big\n{states}\n{moves})\n(spawn big s0)\n"
    return text.replace("  (state s0)", "  (state s0)\n  (state k0)", 1)
