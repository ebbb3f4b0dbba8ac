"""The language server: :class:`~eantlang.lsp.analysis.Analysis` spoken over LSP by pygls.

Diagnostics (the problems of ``shared/spec/genome-language.md`` with the messages and help
of ``eant check``, see :mod:`eantlang.diagnostics`) are published on open and save at once
and, while typing, once the text has been still for :data:`DEBOUNCE` seconds.  Hover,
definition, references, rename, completion, quick fixes (the edit a diagnostic's help
suggests), formatting (:func:`eantlang.fmt.format_text`,
comments kept), document symbols and semantic tokens answer from the analysis of the
current text, made once per version.

Needs ``pygls`` (``pip install 'eantlang[lsp]'``); works with pygls 2 and 3.
"""

from __future__ import annotations

import asyncio
import contextlib
from urllib.parse import unquote, urlparse

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer

from .. import __version__
from ..diagnostics import Diagnostic
from ..errors import EantError
from ..fmt import format_text
from .analysis import Analysis, Span, Symbol

__all__ = ["DEBOUNCE", "TOKEN_TYPES", "build_server"]

#: Seconds of stillness after a change before diagnostics are published again.
DEBOUNCE = 0.3

#: The semantic token types, in the legend's order, and the scanner kinds they colour.
TOKEN_TYPES = (
    "class",  # neuron
    "parameter",  # input, declared input name
    "enumMember",  # bias
    "variable",  # jumpers (modifiers: forward / recurrent)
    "number",  # weight, arity, outputs count
    "function",  # activation
    "keyword",
    "namespace",  # genome block name
    "comment",
)
TOKEN_MODIFIERS = ("declaration", "forward", "recurrent", "defaultLibrary")
_KIND_TOKEN = {
    "neuron": ("class", ("declaration",)),
    "input": ("parameter", ()),
    "declared": ("parameter", ("declaration",)),
    "bias": ("enumMember", ()),
    "forward": ("variable", ("forward",)),
    "recurrent": ("variable", ("recurrent",)),
    "weight": ("number", ()),
    "arity": ("number", ()),
    "count": ("number", ()),
    "activation": ("function", ("defaultLibrary",)),
    "activation-name": ("function", ("defaultLibrary",)),
    "keyword": ("keyword", ()),
    "block": ("namespace", ("declaration",)),
    "comment": ("comment", ()),
}
_COMPLETION_KIND = {
    "input": T.CompletionItemKind.Variable,
    "jumper": T.CompletionItemKind.Reference,
    "activation": T.CompletionItemKind.Function,
    "keyword": T.CompletionItemKind.Keyword,
    "bias": T.CompletionItemKind.Constant,
    "neuron": T.CompletionItemKind.Class,
}


def _range(span: Span) -> T.Range:
    return T.Range(
        start=T.Position(line=span.line - 1, character=span.col - 1),
        end=T.Position(line=span.last_line - 1, character=span.end_col - 1),
    )


def _lsp_diagnostic(d: Diagnostic) -> T.Diagnostic:
    message = d.message if not d.help else f"{d.message}\nhelp: {d.help}"
    return T.Diagnostic(
        range=T.Range(
            start=T.Position(line=d.line - 1, character=d.col - 1),
            end=T.Position(line=d.end_line - 1, character=d.end_col - 1),
        ),
        message=message,
        severity=T.DiagnosticSeverity.Error,
        code=d.code,
        source="eant",
        data={"help": d.help} if d.help else None,
    )


def _path_of(uri: str) -> str:
    parsed = urlparse(uri)
    return unquote(parsed.path) if parsed.scheme == "file" else uri


class EantLanguageServer(LanguageServer):
    """pygls' server with one :class:`Analysis` per open document version."""

    def __init__(self) -> None:
        super().__init__("eant", __version__, text_document_sync_kind=T.TextDocumentSyncKind.Full)
        self._analyses: dict[str, tuple[int | None, str, Analysis]] = {}
        self._pending: dict[str, asyncio.TimerHandle] = {}

    def analysis(self, uri: str) -> Analysis:
        """The analysis of the document's current text (made once per text)."""
        doc = self.workspace.get_text_document(uri)
        text = doc.source
        cached = self._analyses.get(uri)
        if cached is not None and cached[1] == text:
            return cached[2]
        result = Analysis(text, _path_of(uri))
        self._analyses[uri] = (doc.version, text, result)
        return result

    def publish(self, uri: str) -> None:
        """Publish the diagnostics of the document's current text."""
        self._pending.pop(uri, None)
        try:
            doc = self.workspace.get_text_document(uri)
        except KeyError:  # pragma: no cover - closed meanwhile
            return
        found = self.analysis(uri).diagnostics
        self.text_document_publish_diagnostics(
            T.PublishDiagnosticsParams(
                uri=uri, version=doc.version, diagnostics=[_lsp_diagnostic(d) for d in found]
            )
        )

    def publish_later(self, uri: str, delay: float = DEBOUNCE) -> None:
        """Publish once no change has come for ``delay`` seconds."""
        handle = self._pending.pop(uri, None)
        if handle is not None:
            handle.cancel()
        loop = asyncio.get_running_loop()
        self._pending[uri] = loop.call_later(delay, self.publish, uri)

    def forget(self, uri: str) -> None:
        """Drop what is known of a closed document; clear its diagnostics."""
        handle = self._pending.pop(uri, None)
        if handle is not None:
            handle.cancel()
        self._analyses.pop(uri, None)
        self.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=[]))


def _symbols(top: list[Symbol]) -> list[T.DocumentSymbol]:
    # Iterative: a chain of thousands of neurons nests as deep as it is long.
    out: list[T.DocumentSymbol] = []
    todo: list[tuple[Symbol, list[T.DocumentSymbol]]] = [(s, out) for s in reversed(top)]
    while todo:
        sym, into = todo.pop()
        made = T.DocumentSymbol(
            name=sym.name,
            detail=sym.detail,
            kind=T.SymbolKind.Module if sym.kind == "genome" else T.SymbolKind.Function,
            range=_range(sym.span),
            selection_range=_range(sym.selection),
            children=[],
        )
        into.append(made)
        todo.extend((c, made.children) for c in reversed(sym.children))  # type: ignore[misc]
    return out


def build_server() -> EantLanguageServer:
    """A new server with every feature registered (start it with ``start_io()``)."""
    ls = EantLanguageServer()

    @ls.feature(T.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: EantLanguageServer, params: T.DidOpenTextDocumentParams) -> None:
        ls.publish(params.text_document.uri)

    @ls.feature(T.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: EantLanguageServer, params: T.DidChangeTextDocumentParams) -> None:
        ls.publish_later(params.text_document.uri)

    @ls.feature(T.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: EantLanguageServer, params: T.DidSaveTextDocumentParams) -> None:
        ls.publish(params.text_document.uri)

    @ls.feature(T.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: EantLanguageServer, params: T.DidCloseTextDocumentParams) -> None:
        ls.forget(params.text_document.uri)

    @ls.feature(T.TEXT_DOCUMENT_HOVER)
    def hover(ls: EantLanguageServer, params: T.HoverParams) -> T.Hover | None:
        p = params.position
        found = ls.analysis(params.text_document.uri).hover(p.line + 1, p.character + 1)
        if found is None:
            return None
        text, span = found
        return T.Hover(
            contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=text), range=_range(span)
        )

    @ls.feature(T.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: EantLanguageServer, params: T.DefinitionParams) -> T.Location | None:
        p, uri = params.position, params.text_document.uri
        span = ls.analysis(uri).definition(p.line + 1, p.character + 1)
        return T.Location(uri=uri, range=_range(span)) if span is not None else None

    @ls.feature(T.TEXT_DOCUMENT_REFERENCES)
    def references(ls: EantLanguageServer, params: T.ReferenceParams) -> list[T.Location]:
        p, uri = params.position, params.text_document.uri
        spans = ls.analysis(uri).references(
            p.line + 1, p.character + 1, declaration=params.context.include_declaration
        )
        return [T.Location(uri=uri, range=_range(s)) for s in spans]

    @ls.feature(T.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    def document_highlight(
        ls: EantLanguageServer, params: T.DocumentHighlightParams
    ) -> list[T.DocumentHighlight]:
        p = params.position
        spans = ls.analysis(params.text_document.uri).references(p.line + 1, p.character + 1)
        return [
            T.DocumentHighlight(range=_range(s), kind=T.DocumentHighlightKind.Text) for s in spans
        ]

    @ls.feature(T.TEXT_DOCUMENT_PREPARE_RENAME)
    def prepare_rename(ls: EantLanguageServer, params: T.PrepareRenameParams) -> T.Range | None:
        p = params.position
        span = ls.analysis(params.text_document.uri).rename_target(p.line + 1, p.character + 1)
        return _range(span) if span is not None else None

    @ls.feature(T.TEXT_DOCUMENT_RENAME)
    def rename(ls: EantLanguageServer, params: T.RenameParams) -> T.WorkspaceEdit | None:
        p, uri = params.position, params.text_document.uri
        try:
            edits = ls.analysis(uri).rename(p.line + 1, p.character + 1, params.new_name)
        except ValueError as exc:
            from pygls.exceptions import JsonRpcInvalidParams

            raise JsonRpcInvalidParams(str(exc)) from None
        return T.WorkspaceEdit(
            changes={uri: [T.TextEdit(range=_range(s), new_text=t) for s, t in edits]}
        )

    @ls.feature(
        T.TEXT_DOCUMENT_COMPLETION,
        T.CompletionOptions(trigger_characters=["I", "J", ":", "F", "R"]),
    )
    def completion(ls: EantLanguageServer, params: T.CompletionParams) -> T.CompletionList:
        p = params.position
        found = ls.analysis(params.text_document.uri).completions(p.line + 1, p.character + 1)
        items = [
            T.CompletionItem(
                label=c.label,
                kind=_COMPLETION_KIND.get(c.kind),
                detail=c.detail,
                text_edit=T.TextEdit(range=_range(c.replace), new_text=c.label)
                if c.replace is not None
                else None,
            )
            for c in found
        ]
        return T.CompletionList(is_incomplete=False, items=items)

    @ls.feature(
        T.TEXT_DOCUMENT_CODE_ACTION,
        T.CodeActionOptions(code_action_kinds=[T.CodeActionKind.QuickFix]),
    )
    def code_action(ls: EantLanguageServer, params: T.CodeActionParams) -> list[T.CodeAction]:
        uri, r = params.text_document.uri, params.range
        want = ((r.start.line + 1, r.start.character + 1), (r.end.line + 1, r.end.character + 1))
        actions = []
        for d in ls.analysis(uri).diagnostics:
            fix = d.fix
            if fix is None or (d.end_line, d.end_col) < want[0] or (d.line, d.col) > want[1]:
                continue
            edit = T.TextEdit(range=_range(Span(fix.line, fix.col, fix.end_col)), new_text=fix.text)
            actions.append(
                T.CodeAction(
                    title=f"Write `{fix.text}`",
                    kind=T.CodeActionKind.QuickFix,
                    diagnostics=[_lsp_diagnostic(d)],
                    edit=T.WorkspaceEdit(changes={uri: [edit]}),
                    is_preferred=True,
                )
            )
        return actions

    @ls.feature(T.TEXT_DOCUMENT_FORMATTING)
    def formatting(
        ls: EantLanguageServer, params: T.DocumentFormattingParams
    ) -> list[T.TextEdit] | None:
        uri = params.text_document.uri
        text = ls.workspace.get_text_document(uri).source
        try:
            canonical = format_text(text, file=_path_of(uri))
        except EantError:
            return None  # the diagnostics say why
        if canonical == text:
            return []
        lines = text.split("\n")
        end = T.Position(line=len(lines) - 1, character=len(lines[-1]))
        whole = T.Range(start=T.Position(line=0, character=0), end=end)
        return [T.TextEdit(range=whole, new_text=canonical)]

    @ls.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def document_symbol(
        ls: EantLanguageServer, params: T.DocumentSymbolParams
    ) -> list[T.DocumentSymbol]:
        return _symbols(ls.analysis(params.text_document.uri).symbols())

    legend = T.SemanticTokensLegend(
        token_types=list(TOKEN_TYPES), token_modifiers=list(TOKEN_MODIFIERS)
    )

    @ls.feature(T.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL, legend)
    def semantic_tokens(ls: EantLanguageServer, params: T.SemanticTokensParams) -> T.SemanticTokens:
        data: list[int] = []
        prev_line, prev_col = 1, 1
        for line, col, length, kind in ls.analysis(params.text_document.uri).semantic_tokens():
            if kind not in _KIND_TOKEN:
                continue
            token_type, modifiers = _KIND_TOKEN[kind]
            bits = 0
            for m in modifiers:
                bits |= 1 << TOKEN_MODIFIERS.index(m)
            delta_line = line - prev_line
            delta_col = col - prev_col if delta_line == 0 else col - 1
            data += [delta_line, delta_col, length, TOKEN_TYPES.index(token_type), bits]
            prev_line, prev_col = line, col
        return T.SemanticTokens(data=data)

    return ls


def main() -> None:
    """Serve over stdin and stdout until the client says exit."""
    server = build_server()
    with contextlib.suppress(KeyboardInterrupt):
        server.start_io()
