"""The LRP snippets in the README and docs parse, so the documentation cannot rot."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import lrp

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SNIPPETS = [
    (page.name, number, match.group(1))
    for page in PAGES
    for number, match in enumerate(re.finditer(r"```lisp\n(.*?)```", page.read_text(), re.S))
]


@pytest.mark.parametrize(("page", "number", "text"), SNIPPETS,
                         ids=[f"{page}#{number}" for page, number, _ in SNIPPETS])
def test_lisp_snippets_parse_as_programs_or_machine_items(page, number, text):
    try:
        lrp.parse(text)
    except lrp.LRPSyntaxError:
        lrp.parse(f"(machine snippet\n{text}\n)")


def test_readme_starts_with_the_two_commands():
    first_block = re.search(r"```sh\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert first_block is not None
    commands = [line.split("#")[0].strip() for line in first_block.group(1).splitlines()]
    assert commands == ["make demo", "make demo-headless", "make test"]
