"""``lrp lsp`` as a subprocess, spoken to in framed JSON-RPC: diagnostics as you type,
definition, references, rename, hover, symbols and completion."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from .lsp_client import LSPClient

ROOT = Path(__file__).resolve().parents[2]
FOLLOWER = (ROOT / "examples" / "line_follower.lrp").read_text()


@pytest.fixture
def client(tmp_path):
    started = LSPClient()
    capabilities = started.initialize(tmp_path)["capabilities"]
    assert capabilities["renameProvider"] and capabilities["definitionProvider"]
    assert not capabilities.get("documentFormattingProvider")
    yield started
    started.close()


def position_of(text: str, needle: str, nth: int = 0, shift: int = 1) -> dict[str, int]:
    """The LSP position `shift` characters into the `nth` occurrence of `needle`."""
    offset = -1
    for _ in range(nth + 1):
        offset = text.index(needle, offset + 1)
    offset += shift
    line = text.count("\n", 0, offset)
    return {"line": line, "character": offset - (text.rfind("\n", 0, offset) + 1)}


def spans_of(text: str, word: str) -> set[tuple[int, int]]:
    """(line, character) of every whole-word occurrence of `word` outside comments."""
    found = set()
    for number, line in enumerate(text.split("\n")):
        code = line.split(";")[0]
        for match in re.finditer(rf"(?<![\w-]){re.escape(word)}(?![\w-])", code):
            found.add((number, match.start()))
    return found


def test_a_syntax_error_is_reported_at_its_range_and_cleared_once_fixed(client, tmp_path):
    broken = "(machine m\n  (stat a))\n(spawn m a)\n"
    uri = client.open(tmp_path / "broken.lrp", broken)
    [diagnostic] = client.diagnostics(uri, 1)
    assert diagnostic["range"] == {"start": {"line": 1, "character": 3},
                                   "end": {"line": 1, "character": 7}}
    assert diagnostic["code"] == "syntax-error" and diagnostic["severity"] == 1
    assert "unknown clause 'stat'" in diagnostic["message"]
    client.change(uri, 2, broken.replace("stat", "state"))
    assert client.diagnostics(uri, 2) == []


def test_checker_findings_come_with_codes_and_exact_ranges(client, tmp_path):
    text = "(machine m\n  (state a) (state b) (state lost)\n  (eps a -> bb))\n(spawn m a)\n"
    uri = client.open(tmp_path / "c.lrp", text)
    found = {d["code"]: d for d in client.diagnostics(uri, 1)}
    assert found["missing-state"]["range"] == {"start": {"line": 2, "character": 12},
                                               "end": {"line": 2, "character": 14}}
    assert "did you mean 'b'?" in found["missing-state"]["message"]
    assert found["unreachable-state"]["severity"] == 2
    assert found["unreachable-state"]["range"]["start"] == {"line": 1, "character": 29}


def test_definition_of_a_state_named_in_a_transition_lands_on_the_state(client, tmp_path):
    uri = client.open(tmp_path / "f.lrp", FOLLOWER)
    client.diagnostics(uri, 1)
    where = client.request("textDocument/definition", {
        "textDocument": {"uri": uri},
        "position": position_of(FOLLOWER, "moving -> looking", 0, 11)})
    declared = position_of(FOLLOWER, "(state looking", 0, 7)
    assert where["uri"] == uri
    assert where["range"]["start"] == declared
    assert where["range"]["end"] == {**declared, "character": declared["character"] + 7}


def test_rename_of_a_state_edits_its_declaration_every_transition_and_every_spawn(
        client, tmp_path):
    uri = client.open(tmp_path / "f.lrp", FOLLOWER)
    client.diagnostics(uri, 1)
    edit = client.request("textDocument/rename", {
        "textDocument": {"uri": uri}, "position": position_of(FOLLOWER, "(state looking", 0, 8),
        "newName": "searching"})
    edits = edit["changes"][uri]
    starts = {(e["range"]["start"]["line"], e["range"]["start"]["character"]) for e in edits}
    assert {e["newText"] for e in edits} == {"searching"}
    assert starts == spans_of(FOLLOWER, "looking")  # declaration, 3 transitions, the spawn
    assert len(starts) == 5
    renamed = FOLLOWER
    for e in sorted(edits, key=lambda e: (e["range"]["start"]["line"],
                                          e["range"]["start"]["character"]), reverse=True):
        lines = renamed.split("\n")
        start, end = e["range"]["start"], e["range"]["end"]
        line = lines[start["line"]]
        lines[start["line"]] = line[:start["character"]] + e["newText"] + line[end["character"]:]
        renamed = "\n".join(lines)
    client.change(uri, 2, renamed)
    assert client.diagnostics(uri, 2) == []


def test_rename_of_a_variable_reaches_into_python_blocks(client, tmp_path):
    uri = client.open(tmp_path / "f.lrp", FOLLOWER)
    client.diagnostics(uri, 1)
    edit = client.request("textDocument/rename", {
        "textDocument": {"uri": uri}, "position": position_of(FOLLOWER, "(var step", 0, 6),
        "newName": "stride"})
    starts = {(e["range"]["start"]["line"], e["range"]["start"]["character"])
              for e in edit["changes"][uri]}
    assert starts == spans_of(FOLLOWER, "step") and len(starts) == 6
    with pytest.raises(RuntimeError):
        client.request("textDocument/rename", {
            "textDocument": {"uri": uri}, "position": position_of(FOLLOWER, "(var step", 0, 6),
            "newName": "not-python"})


def test_references_of_an_event_and_hover_of_a_variable(client, tmp_path):
    uri = client.open(tmp_path / "f.lrp", FOLLOWER)
    client.diagnostics(uri, 1)
    found = client.request("textDocument/references", {
        "textDocument": {"uri": uri}, "position": position_of(FOLLOWER, "on outofline", 0, 4),
        "context": {"includeDeclaration": True}})
    assert {(r["range"]["start"]["line"], r["range"]["start"]["character"]) for r in found} \
        == spans_of(FOLLOWER, "outofline")
    shown = client.request("textDocument/hover", {
        "textDocument": {"uri": uri}, "position": position_of(FOLLOWER, "ontime time", 0, 8)})
    value = shown["contents"]["value"]
    assert "**var** `time`" in value and "follower/looking/lookalgo" in value
    assert "initialiser: `[maxlook]`" in value and "f.lrp:18:12" in value


def test_document_symbols_list_every_machine_and_state(client, tmp_path):
    uri = client.open(tmp_path / "f.lrp", FOLLOWER)
    client.diagnostics(uri, 1)
    outline = client.request("textDocument/documentSymbol", {"textDocument": {"uri": uri}})

    def walk(items, depth=0):
        for item in items:
            yield item["name"], item["kind"], depth
            yield from walk(item.get("children") or [], depth + 1)

    names = {(name, kind): depth for name, kind, depth in walk(outline)}
    assert names[("follower", 5)] == 0 and names[("lightthresh", 13)] == 0
    assert names[("looking", 22)] == 1 and names[("lookalgo", 5)] == 2
    assert names[("lookleft", 22)] == 3 and names[("outofline", 24)] == 1
    states = {n for (n, kind) in names if kind == 22}
    assert states == {"moving", "looking", "lookleft", "returnleft", "lookright", "returnright",
                      "bumpturn", "end"}
    symbols = client.request("workspace/symbol", {"query": "look"})
    assert {s["name"] for s in symbols} >= {"looking", "lookalgo", "lookleft", "lookright"}


def test_completion_offers_states_in_transitions_and_machines_in_spawns(client, tmp_path):
    text = FOLLOWER.replace("(state end))", "(state end)\n  (on ending bumpturn -> ))")
    uri = client.open(tmp_path / "f.lrp", FOLLOWER)
    client.diagnostics(uri, 1)
    client.change(uri, 2, text)
    client.diagnostics(uri, 2)
    offered = client.request("textDocument/completion", {
        "textDocument": {"uri": uri}, "position": position_of(text, "bumpturn -> )", 0, 12)})
    labels = {item["label"] for item in offered["items"]}
    assert labels == {"moving", "looking", "bumpturn", "end"}
    events = client.request("textDocument/completion", {
        "textDocument": {"uri": uri}, "position": position_of(text, "(on ending bumpturn", 0, 4)})
    assert {item["label"] for item in events["items"]} == {
        "outofline", "intheline", "bumping", "ending"}
    spawn = client.request("textDocument/completion", {
        "textDocument": {"uri": uri},
        "position": position_of(text, "(spawn lookalgo lookleft", 0, 16)})
    assert {item["label"] for item in spawn["items"]} == {
        "lookleft", "returnleft", "lookright", "returnright"}


def test_modules_symbols_definitions_and_renames_reach_across_files(client, tmp_path):
    module = tmp_path / "moves.lrp"
    module.write_text("(export walk)\n(var pace := [1])\n(machine walk (state going))\n")
    main_text = "(import 'moves.lrp')\n(machine top (state a (onentry (spawn walk going))))\n" \
                "(spawn top a)\n"
    uri = client.open(tmp_path / "main.lrp", main_text)
    assert client.diagnostics(uri, 1) == []
    where = client.request("textDocument/definition", {
        "textDocument": {"uri": uri}, "position": position_of(main_text, "spawn walk", 0, 7)})
    assert where["uri"] == module.as_uri()
    assert where["range"]["start"] == {"line": 2, "character": 9}
    symbols = client.request("workspace/symbol", {"query": ""})
    assert {(s["name"], s["location"]["uri"]) for s in symbols} >= {
        ("walk", module.as_uri()), ("pace", module.as_uri()), ("top", uri)}
    edit = client.request("textDocument/rename", {
        "textDocument": {"uri": uri}, "position": position_of(main_text, "spawn walk", 0, 7),
        "newName": "stroll"})
    assert set(edit["changes"]) == {uri, module.as_uri()}
    outline = client.request("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    assert [item["name"] for item in outline] == ["top"]  # only this file's
    broken = main_text.replace("'moves.lrp'", "'nope.lrp'")
    client.change(uri, 2, broken)
    [problem] = client.diagnostics(uri, 2)
    assert problem["code"] == "missing-module" and problem["range"]["start"]["line"] == 0
