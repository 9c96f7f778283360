"""``lrp lsp``: the Language Server Protocol over stdio, on pygls.

Diagnostics as you type (syntax errors and every `lrp check` finding, with their codes and
exact ranges), document and workspace symbols, definition, references, rename, hover and
completion. Positions inside lrp are 1-based code-point columns; they are converted to the
client's units (UTF-16 by default) at this edge only. Formatting is not offered:
`format_program` drops comments.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

from lsprotocol import types as lsp
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from .. import __version__
from ..language import Diagnostic, Span
from .context import context_at
from .documents import Document
from .symbols import Index, Occurrence, Symbol

NAME = re.compile(r"^(?:[^\W]|-(?!>))+$")
KINDS = {"machine": lsp.SymbolKind.Class, "state": lsp.SymbolKind.EnumMember,
         "event": lsp.SymbolKind.Event, "var": lsp.SymbolKind.Variable}
COMPLETION_KINDS = {"machine": lsp.CompletionItemKind.Class,
                    "state": lsp.CompletionItemKind.EnumMember,
                    "event": lsp.CompletionItemKind.Event,
                    "var": lsp.CompletionItemKind.Variable}
CLAUSE_WORDS = {"machine", "state", "var", "event", "on", "eps", "ontime", "spawn", "onentry",
                "running", "onexit", "import", "export"}


class LRPServer(LanguageServer):
    """The server and its open documents, by URI."""

    def __init__(self) -> None:
        super().__init__("lrp", __version__,
                         text_document_sync_kind=lsp.TextDocumentSyncKind.Incremental)
        self.documents: dict[str, Document] = {}

    def lines(self, uri: str) -> Sequence[str]:
        return self.workspace.get_text_document(uri).lines

    def to_range(self, uri: str, span: Span) -> lsp.Range:
        """An lrp span as a client range in document `uri`."""
        document = self.workspace.get_text_document(uri)
        lines = document.lines
        last = max(len(lines) - 1, 0)
        start_line = min(max(span.line - 1, 0), last)
        end_line = min(max(span.end_line - 1, start_line), last)
        start = lsp.Position(start_line, max(span.column - 1, 0))
        end = lsp.Position(end_line, max(span.end_column - 1, 0))
        if (end.line, end.character) < (start.line, start.character):
            end = start
        return document.position_codec.range_to_client_units(lines, lsp.Range(start, end))

    def to_lrp(self, uri: str, position: lsp.Position) -> tuple[int, int]:
        """A client position as lrp's 1-based line and column."""
        document = self.workspace.get_text_document(uri)
        server = document.position_codec.position_from_client_units(document.lines, position)
        return server.line + 1, server.character + 1

    def offset(self, uri: str, position: lsp.Position) -> int:
        document = self.workspace.get_text_document(uri)
        return document.offset_at_position(position)

    def uri_of(self, filename: str, fallback: str) -> str:
        """The URI of a file a symbol sits in (`fallback`, the asking document, for its own)."""
        for uri, document in self.documents.items():
            if document.filename == filename:
                return uri
        return from_fs_path(filename) or fallback


server = LRPServer()


def _document(ls: LRPServer, uri: str) -> Document:
    known = ls.documents.get(uri)
    if known is None:
        known = Document(uri, to_fs_path(uri) or uri)
        ls.documents[uri] = known
    return known


def _publish(ls: LRPServer, uri: str, version: int | None) -> None:
    document = _document(ls, uri)
    found = document.update(ls.workspace.get_text_document(uri).source)
    ls.text_document_publish_diagnostics(lsp.PublishDiagnosticsParams(
        uri=uri, version=version, diagnostics=[_diagnostic(ls, uri, d) for d in found]))


def _diagnostic(ls: LRPServer, uri: str, diagnostic: Diagnostic) -> lsp.Diagnostic:
    severity = (lsp.DiagnosticSeverity.Error if diagnostic.severity == "error"
                else lsp.DiagnosticSeverity.Warning)
    message = diagnostic.message + (f"\n{diagnostic.hint}" if diagnostic.hint else "")
    return lsp.Diagnostic(range=ls.to_range(uri, diagnostic.region), message=message,
                          severity=severity, code=diagnostic.code or None, source="lrp")


@server.feature(lsp.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: LRPServer, params: lsp.DidOpenTextDocumentParams) -> None:
    _publish(ls, params.text_document.uri, params.text_document.version)


@server.feature(lsp.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: LRPServer, params: lsp.DidChangeTextDocumentParams) -> None:
    _publish(ls, params.text_document.uri, params.text_document.version)


@server.feature(lsp.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: LRPServer, params: lsp.DidCloseTextDocumentParams) -> None:
    ls.documents.pop(params.text_document.uri, None)
    ls.text_document_publish_diagnostics(
        lsp.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[]))


def _occurrence(ls: LRPServer, uri: str, position: lsp.Position) -> tuple[Index, Occurrence] | None:
    found = _document(ls, uri).index
    if found is None:
        return None
    line, column = ls.to_lrp(uri, position)
    occurrence = found.at(line, column)
    return (found, occurrence) if occurrence is not None else None


def _location(ls: LRPServer, uri: str, symbol: Symbol, span: Span) -> lsp.Location:
    target = ls.uri_of(symbol.filename, uri)
    return lsp.Location(uri=target, range=ls.to_range(target, span))


@server.feature(lsp.TEXT_DOCUMENT_DEFINITION)
def definition(ls: LRPServer, params: lsp.DefinitionParams) -> lsp.Location | None:
    hit = _occurrence(ls, params.text_document.uri, params.position)
    if hit is None:
        return None
    symbol = hit[0].symbols[hit[1].key]
    return _location(ls, params.text_document.uri, symbol, symbol.span)


@server.feature(lsp.TEXT_DOCUMENT_REFERENCES)
def references(ls: LRPServer, params: lsp.ReferenceParams) -> list[lsp.Location]:
    hit = _occurrence(ls, params.text_document.uri, params.position)
    if hit is None:
        return []
    found, occurrence = hit
    wanted = params.context.include_declaration
    uri = params.text_document.uri
    places = []
    for place in found.references(occurrence.key):
        if wanted or not place.declaration:
            target = ls.uri_of(found.program.file_of(place.span), uri)
            places.append(lsp.Location(uri=target, range=ls.to_range(target, place.span)))
    return places


@server.feature(lsp.TEXT_DOCUMENT_PREPARE_RENAME)
def prepare_rename(ls: LRPServer, params: lsp.PrepareRenameParams) -> lsp.Range | None:
    hit = _occurrence(ls, params.text_document.uri, params.position)
    return None if hit is None else ls.to_range(params.text_document.uri, hit[1].span)


@server.feature(lsp.TEXT_DOCUMENT_RENAME)
def rename(ls: LRPServer, params: lsp.RenameParams) -> lsp.WorkspaceEdit | None:
    uri = params.text_document.uri
    hit = _occurrence(ls, uri, params.position)
    if hit is None:
        return None
    found, occurrence = hit
    symbol = found.symbols[occurrence.key]
    new = params.new_name
    valid = NAME.match(new) and new not in CLAUSE_WORDS and not new[0].isdigit()
    if symbol.kind == "var":
        valid = valid and new.isidentifier()
    if not valid:
        raise ValueError(f"'{new}' is not a valid {symbol.kind} name")
    changes: dict[str, list[lsp.TextEdit]] = {}
    for place in found.references(occurrence.key):
        target = ls.uri_of(found.program.file_of(place.span), uri)
        changes.setdefault(target, []).append(
            lsp.TextEdit(range=ls.to_range(target, place.span), new_text=new))
    return lsp.WorkspaceEdit(changes=changes)


@server.feature(lsp.TEXT_DOCUMENT_HOVER)
def hover(ls: LRPServer, params: lsp.HoverParams) -> lsp.Hover | None:
    uri = params.text_document.uri
    hit = _occurrence(ls, uri, params.position)
    if hit is None:
        return None
    symbol = hit[0].symbols[hit[1].key]
    where = f"{symbol.filename}:{symbol.span.line}:{symbol.span.column}"
    owner = f" of machine `{symbol.container}`" if symbol.container else ""
    if symbol.kind == "var" and not symbol.container:
        owner = " (global)"
    lines = [f"**{symbol.kind}** `{symbol.name}`{owner}", "", f"declared at {where}"]
    if symbol.kind == "var":
        lines += ["", f"initialiser: `{symbol.detail}`"]
    elif symbol.kind == "event":
        lines += ["", f"condition: `{symbol.detail}`"]
    elif symbol.kind == "machine":
        lines += ["", f"path: `{symbol.detail}`"]
    return lsp.Hover(contents=lsp.MarkupContent(kind=lsp.MarkupKind.Markdown,
                                                 value="\n".join(lines)),
                     range=ls.to_range(uri, hit[1].span))


def _outline(ls: LRPServer, uri: str, found: Index, parent: str) -> list[lsp.DocumentSymbol]:
    """The outline under `parent`: "" for the top level (globals and top-level machines), a
    machine path for its states, events and vars, ``path/state`` for the machines nested in a
    state."""
    items = []
    for symbol in found.symbols.values():
        if symbol.filename != found.program.filename:
            continue
        if symbol.kind == "machine":
            holder = symbol.detail.rpartition("/")[0]
            if holder != parent:
                continue
            children = _outline(ls, uri, found, symbol.detail)
        elif symbol.container != parent:
            continue
        elif symbol.kind == "state":
            children = _outline(ls, uri, found, f"{symbol.container}/{symbol.name}")
        else:
            children = []
        span = ls.to_range(uri, symbol.span)
        items.append(lsp.DocumentSymbol(name=symbol.name, kind=KINDS[symbol.kind], range=span,
                                        selection_range=span, children=children or None,
                                        detail=symbol.kind))
    return items


@server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def document_symbols(ls: LRPServer, params: lsp.DocumentSymbolParams) -> list[lsp.DocumentSymbol]:
    found = _document(ls, params.text_document.uri).index
    return [] if found is None else _outline(ls, params.text_document.uri, found, "")


@server.feature(lsp.WORKSPACE_SYMBOL)
def workspace_symbols(
    ls: LRPServer, params: lsp.WorkspaceSymbolParams
) -> list[lsp.SymbolInformation]:
    query = params.query.lower()
    found = []
    for uri, document in ls.documents.items():
        ix = document.index
        if ix is None:
            continue
        for symbol in ix.symbols.values():
            if query in symbol.name.lower():
                found.append(lsp.SymbolInformation(
                    name=symbol.name, kind=KINDS[symbol.kind],
                    location=_location(ls, uri, symbol, symbol.span),
                    container_name=symbol.container or None))
    return found


@server.feature(lsp.TEXT_DOCUMENT_COMPLETION,
                lsp.CompletionOptions(trigger_characters=[" ", "("]))
def completion(ls: LRPServer, params: lsp.CompletionParams) -> lsp.CompletionList:
    uri = params.text_document.uri
    document = _document(ls, uri)
    text = ls.workspace.get_text_document(uri).source
    where = context_at(text, ls.offset(uri, params.position))
    found = document.index
    items: list[Symbol] = []
    if where is not None and found is not None:
        items = _candidates(found, where.keyword, where.words, where.machine_path)
    return lsp.CompletionList(is_incomplete=False, items=[
        lsp.CompletionItem(label=s.name, kind=COMPLETION_KINDS[s.kind],
                           detail=f"{s.kind}" + (f" of {s.container}" if s.container else ""))
        for s in items
    ])


def _candidates(found: Index, keyword: str, words: tuple[str, ...], path: str) -> list[Symbol]:
    """Names that fit the cursor's place in a transition or a spawn."""
    symbols = list(found.symbols.values())
    chain = []
    machine = found.machine(path)
    while machine is not None:
        chain.append(machine.path)
        machine = found.machine(machine.path.rpartition("/")[0].rpartition("/")[0])
    states = [s for s in symbols if s.kind == "state" and s.container == path]
    if keyword in ("on", "eps", "ontime"):
        arrow = next((i for i, w in enumerate(words) if w in ("->", "*->")), None)
        if arrow is not None and arrow < len(words) - 1:
            return []  # past the target: the transition's own name comes next
        if not words and keyword == "on":
            return [s for s in symbols if s.kind == "event" and s.container in chain]
        if not words and keyword == "ontime":
            return [s for s in symbols
                    if s.kind == "var" and (s.container in chain or not s.container)]
        return states
    if keyword == "spawn":
        if not words:
            return [s for s in symbols if s.kind == "machine"]
        if len(words) == 1:
            machines = [s for s in symbols if s.kind == "machine" and s.name == words[0]]
            if machines:
                return [s for s in symbols
                        if s.kind == "state" and s.container == machines[0].detail]
    return []


def main(argv: list[str] | None = None) -> Any:
    """Serve on stdin/stdout until the client exits."""
    server.start_io()
