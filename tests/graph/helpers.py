"""Reading DOT and Mermaid output back, by structure, for the graph tests."""

from __future__ import annotations

import re

MERMAID_NODE = re.compile(
    r'^(?P<id>[A-Za-z]\w*)(?P<shape>\(\(|\(|\[)"(?P<label>[^"]*)"(\)\)|\)|\])$')
MERMAID_EDGE = re.compile(
    r'^(?P<a>[A-Za-z]\w*) (?P<arrow>-->|-\.->)(\|"(?P<label>[^"]*)"\|)? (?P<b>[A-Za-z]\w*)$')
MERMAID_SUBGRAPH = re.compile(r'^subgraph (?P<id>[A-Za-z]\w*) \["(?P<label>[^"]*)"\]$')
MERMAID_CLASSDEF = re.compile(r"^classDef \w+ [\w:#%.,\- ]+$")
MERMAID_CLASS = re.compile(r"^class (?P<ids>[A-Za-z]\w*(,[A-Za-z]\w*)*) (?P<name>\w+)$")
DOT_EDGE = re.compile(r'^\s*"(?P<a>[^"]+)" -> "(?P<b>[^"]+)"(?: \[(?P<attrs>.*)\])?;$')
DOT_LABEL = re.compile(r'label="((?:[^"\\]|\\.)*)"')


def parse_mermaid(text: str) -> dict[str, object]:
    """Check `text` line by line against the flowchart grammar lrp writes; return its nodes
    ({id: label}), edges ([(a, arrow, label, b)]), subgraphs and classes. Raises
    AssertionError naming the first line that does not fit."""
    lines = text.splitlines()
    assert lines[0] == "flowchart LR", lines[0]
    nodes: dict[str, str] = {}
    edges: list[tuple[str, str, str | None, str]] = []
    subgraphs: dict[str, str] = {}
    classes: dict[str, set[str]] = {}
    depth = 0
    for number, raw in enumerate(lines[1:], start=2):
        line = raw.strip()
        if line == "end":
            depth -= 1
            assert depth >= 0, f"line {number}: 'end' without subgraph"
        elif line.startswith("direction "):
            assert line in ("direction LR", "direction TB"), number
        elif match := MERMAID_SUBGRAPH.match(line):
            depth += 1
            subgraphs[match["id"]] = match["label"]
        elif match := MERMAID_NODE.match(line):
            assert match["id"] not in nodes, f"line {number}: node defined twice"
            nodes[match["id"]] = match["label"]
        elif match := MERMAID_EDGE.match(line):
            edges.append((match["a"], match["arrow"], match["label"], match["b"]))
        elif MERMAID_CLASSDEF.match(line):
            pass
        elif match := MERMAID_CLASS.match(line):
            classes.setdefault(match["name"], set()).update(match["ids"].split(","))
        else:
            raise AssertionError(f"line {number} fits no flowchart rule: {raw!r}")
    assert depth == 0, "unclosed subgraph"
    for a, _, _, b in edges:
        assert a in nodes and b in nodes, f"edge {a} -> {b} names an undefined node"
    for members in classes.values():
        assert members <= set(nodes), members - set(nodes)
    return {"nodes": nodes, "edges": edges, "subgraphs": subgraphs, "classes": classes}


def dot_edges(text: str) -> list[tuple[str, str, str | None]]:
    """(tail id, head id, label) of every edge statement of lrp's DOT."""
    found = []
    for line in text.splitlines():
        match = DOT_EDGE.match(line)
        if match:
            label = DOT_LABEL.search(match["attrs"] or "")
            found.append((match["a"], match["b"], label.group(1) if label else None))
    return found
