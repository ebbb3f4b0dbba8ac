"""The language server: :class:`~eantlang.lsp.analysis.Analysis` spoken over LSP by pygls.

Diagnostics (the problems of ``docs/language.md`` with the messages and help
of ``eant check``, see :mod:`eantlang.language.diagnostics`) are published on open and save at once
and, while typing, once the text has been still for :data:`DEBOUNCE` seconds.  Hover,
definition, references, rename, completion, quick fixes (the edit a diagnostic's help
suggests), formatting (:func:`eantlang.language.fmt.format_text`,
comments kept), document symbols and semantic tokens answer from the analysis of the
current text, made once per version.  Positions are converted between eantlang's columns
(characters) and the code units negotiated with the client (:class:`Codec`).

Needs ``pygls`` (``pip install 'eantlang[lsp]'``); works with pygls 2 and 3.
"""

from __future__ import annotations

import asyncio
import contextlib
from urllib.parse import unquote, urlparse

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer

from .._version import __version__
from ..errors import EantError
from ..language.diagnostics import Diagnostic
from ..language.fmt import format_text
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


class Codec:
    """Positions of an analysis (1-based lines, columns counted in characters, as the parser
    counts them: a byte-order mark is no column) to and from the protocol's (0-based, in the
    code units negotiated with the client: UTF-16 unless it asked for UTF-8 or UTF-32)."""

    def __init__(self, text: str, encoding: str = "utf-16") -> None:
        self.lines = text.split("\n")
        self.bom = 1 if text.startswith("\ufeff") else 0
        self.encoding = str(encoding).lower()

    def units(self, chars: str) -> int:
        """Code units of ``chars`` in the negotiated encoding."""
        if chars.isascii() or self.encoding == "utf-32":
            return len(chars)
        # surrogatepass: a lone surrogate (which a client may send) is one code unit.
        if self.encoding == "utf-8":
            return len(chars.encode("utf-8", "surrogatepass"))
        return len(chars.encode("utf-16-le", "surrogatepass")) // 2

    def _raw(self, line: int) -> str:
        return self.lines[line - 1] if 1 <= line <= len(self.lines) else ""

    def position(self, line: int, col: int) -> T.Position:
        """The protocol's position of ``line:col``."""
        shift = self.bom if line == 1 else 0
        return T.Position(line=line - 1, character=self.units(self._raw(line)[: col - 1 + shift]))

    def range(self, span: Span) -> T.Range:
        """The protocol's range of a span."""
        return T.Range(
            start=self.position(span.line, span.col),
            end=self.position(span.last_line, span.end_col),
        )

    def at(self, position: T.Position) -> tuple[int, int]:
        """``(line, col)`` of a protocol position."""
        line = position.line + 1
        raw = self._raw(line)
        k, units = 0, 0
        while k < len(raw) and units < position.character:
            units += self.units(raw[k])
            k += 1
        shift = self.bom if line == 1 else 0
        return line, max(k + 1 - shift, 1)

    def length(self, line: int, col: int, chars: int) -> int:
        """Code units of ``chars`` characters from ``line:col``."""
        shift = self.bom if line == 1 else 0
        return self.units(self._raw(line)[col - 1 + shift : col - 1 + shift + chars])

    def diagnostic(self, d: Diagnostic) -> T.Diagnostic:
        """The protocol's diagnostic: the CLI's message, then its help on a line of its own."""
        message = d.message if not d.help else f"{d.message}\nhelp: {d.help}"
        return T.Diagnostic(
            range=self.range(Span(d.line, d.col, d.end_col, d.end_line)),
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
        self._analyses: dict[str, tuple[str, Analysis, Codec]] = {}
        self._pending: dict[str, asyncio.TimerHandle] = {}
        #: The protocol's end: ``shutdown`` then ``exit`` is status 0, anything else 1.
        self.shut_down = False

    def state(self, uri: str) -> tuple[Analysis, Codec]:
        """The analysis of the document's current text and its position codec."""
        text = self.text_of(uri)
        cached = self._analyses.get(uri)
        if cached is not None and cached[0] == text:
            return cached[1], cached[2]
        try:
            encoding = self.server_capabilities.position_encoding or "utf-16"
        except Exception:  # pragma: no cover - before initialisation
            encoding = "utf-16"
        result = (Analysis(text, _path_of(uri)), Codec(text, encoding))
        self._analyses[uri] = (text, *result)
        return result

    def text_of(self, uri: str) -> str:
        """The text of an open document; ``""`` for one the client has not opened (the
        server never reads a file from disk: it could be missing, a FIFO that blocks every
        request, or a device that never ends)."""
        if unquote(uri) not in self.workspace.text_documents:
            return ""
        return self.workspace.get_text_document(uri).source

    def at(self, uri: str, position: T.Position) -> tuple[Analysis, Codec, int, int]:
        """The analysis, its codec, and the 1-based line and column of a request's position."""
        a, codec = self.state(uri)
        line, col = codec.at(position)
        return a, codec, line, col

    def publish(self, uri: str) -> None:
        """Publish the diagnostics of the document's current text."""
        self._pending.pop(uri, None)
        try:
            doc = self.workspace.get_text_document(uri)
        except KeyError:  # pragma: no cover - closed meanwhile
            return
        a, codec = self.state(uri)
        self.text_document_publish_diagnostics(
            T.PublishDiagnosticsParams(
                uri=uri,
                version=doc.version,
                diagnostics=[codec.diagnostic(d) for d in a.diagnostics],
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


def _symbols(top: list[Symbol], codec: Codec) -> list[T.DocumentSymbol]:
    # Iterative: a chain of thousands of neurons nests as deep as it is long.
    out: list[T.DocumentSymbol] = []
    todo: list[tuple[Symbol, list[T.DocumentSymbol]]] = [(s, out) for s in reversed(top)]
    while todo:
        sym, into = todo.pop()
        made = T.DocumentSymbol(
            name=sym.name,
            detail=sym.detail,
            kind=T.SymbolKind.Module if sym.kind == "genome" else T.SymbolKind.Function,
            range=codec.range(sym.span),
            selection_range=codec.range(sym.selection),
            children=[],
        )
        into.append(made)
        todo.extend((c, made.children) for c in reversed(sym.children))  # type: ignore[misc]
    return out


def build_server() -> EantLanguageServer:
    """A new server with every feature registered (start it with ``start_io()``)."""
    ls = EantLanguageServer()

    @ls.feature(T.SHUTDOWN)
    def shutdown(ls: EantLanguageServer, params: None = None) -> None:
        ls.shut_down = True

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
        a, codec, line, col = ls.at(params.text_document.uri, params.position)
        found = a.hover(line, col)
        if found is None:
            return None
        text, span = found
        return T.Hover(
            contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=text),
            range=codec.range(span),
        )

    @ls.feature(T.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: EantLanguageServer, params: T.DefinitionParams) -> T.Location | None:
        uri = params.text_document.uri
        a, codec, line, col = ls.at(uri, params.position)
        span = a.definition(line, col)
        return T.Location(uri=uri, range=codec.range(span)) if span is not None else None

    @ls.feature(T.TEXT_DOCUMENT_REFERENCES)
    def references(ls: EantLanguageServer, params: T.ReferenceParams) -> list[T.Location]:
        uri = params.text_document.uri
        a, codec, line, col = ls.at(uri, params.position)
        spans = a.references(line, col, declaration=params.context.include_declaration)
        return [T.Location(uri=uri, range=codec.range(s)) for s in spans]

    @ls.feature(T.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    def document_highlight(
        ls: EantLanguageServer, params: T.DocumentHighlightParams
    ) -> list[T.DocumentHighlight]:
        a, codec, line, col = ls.at(params.text_document.uri, params.position)
        return [
            T.DocumentHighlight(range=codec.range(s), kind=T.DocumentHighlightKind.Text)
            for s in a.references(line, col)
        ]

    @ls.feature(T.TEXT_DOCUMENT_PREPARE_RENAME)
    def prepare_rename(ls: EantLanguageServer, params: T.PrepareRenameParams) -> T.Range | None:
        a, codec, line, col = ls.at(params.text_document.uri, params.position)
        span = a.rename_target(line, col)
        return codec.range(span) if span is not None else None

    @ls.feature(T.TEXT_DOCUMENT_RENAME)
    def rename(ls: EantLanguageServer, params: T.RenameParams) -> T.WorkspaceEdit | None:
        uri = params.text_document.uri
        a, codec, line, col = ls.at(uri, params.position)
        try:
            edits = a.rename(line, col, params.new_name)
        except ValueError as exc:
            from pygls.exceptions import JsonRpcInvalidParams

            raise JsonRpcInvalidParams(str(exc)) from None
        return T.WorkspaceEdit(
            changes={uri: [T.TextEdit(range=codec.range(s), new_text=t) for s, t in edits]}
        )

    @ls.feature(
        T.TEXT_DOCUMENT_COMPLETION,
        T.CompletionOptions(trigger_characters=["I", "J", ":", "F", "R"]),
    )
    def completion(ls: EantLanguageServer, params: T.CompletionParams) -> T.CompletionList:
        a, codec, line, col = ls.at(params.text_document.uri, params.position)
        items = [
            T.CompletionItem(
                label=c.label,
                kind=_COMPLETION_KIND.get(c.kind),
                detail=c.detail,
                text_edit=T.TextEdit(range=codec.range(c.replace), new_text=c.label)
                if c.replace is not None
                else None,
            )
            for c in a.completions(line, col)
        ]
        return T.CompletionList(is_incomplete=False, items=items)

    @ls.feature(
        T.TEXT_DOCUMENT_CODE_ACTION,
        T.CodeActionOptions(code_action_kinds=[T.CodeActionKind.QuickFix]),
    )
    def code_action(ls: EantLanguageServer, params: T.CodeActionParams) -> list[T.CodeAction]:
        uri = params.text_document.uri
        a, codec = ls.state(uri)
        want = (codec.at(params.range.start), codec.at(params.range.end))
        actions = []
        for d in a.diagnostics:
            fix = d.fix
            if fix is None or (d.end_line, d.end_col) < want[0] or (d.line, d.col) > want[1]:
                continue
            where = codec.range(Span(fix.line, fix.col, fix.end_col))
            actions.append(
                T.CodeAction(
                    title=f"Write `{fix.text}`",
                    kind=T.CodeActionKind.QuickFix,
                    diagnostics=[codec.diagnostic(d)],
                    edit=T.WorkspaceEdit(
                        changes={uri: [T.TextEdit(range=where, new_text=fix.text)]}
                    ),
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
        # The whole text, in the client's units (its last line may hold a non-ASCII comment).
        codec = Codec(text, ls.state(uri)[1].encoding)
        last = len(codec.lines)
        end = T.Position(line=last - 1, character=codec.units(codec.lines[-1]))
        whole = T.Range(start=T.Position(line=0, character=0), end=end)
        return [T.TextEdit(range=whole, new_text=canonical)]

    @ls.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def document_symbol(
        ls: EantLanguageServer, params: T.DocumentSymbolParams
    ) -> list[T.DocumentSymbol]:
        a, codec = ls.state(params.text_document.uri)
        return _symbols(a.symbols(), codec)

    legend = T.SemanticTokensLegend(
        token_types=list(TOKEN_TYPES), token_modifiers=list(TOKEN_MODIFIERS)
    )

    @ls.feature(T.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL, legend)
    def semantic_tokens(ls: EantLanguageServer, params: T.SemanticTokensParams) -> T.SemanticTokens:
        a, codec = ls.state(params.text_document.uri)
        data: list[int] = []
        prev_line, prev_start = 0, 0
        for line, col, chars, kind in a.semantic_tokens():
            if kind not in _KIND_TOKEN:
                continue
            token_type, modifiers = _KIND_TOKEN[kind]
            bits = 0
            for m in modifiers:
                bits |= 1 << TOKEN_MODIFIERS.index(m)
            start = codec.position(line, col)
            delta_line = start.line - prev_line
            delta_start = start.character - prev_start if delta_line == 0 else start.character
            length = codec.length(line, col, chars)
            data += [delta_line, delta_start, length, TOKEN_TYPES.index(token_type), bits]
            prev_line, prev_start = start.line, start.character
        return T.SemanticTokens(data=data)

    return ls


def main() -> int:
    """Serve over stdin and stdout until the client says exit; the exit status the
    protocol asks for: 0 after ``shutdown`` and ``exit``, 1 otherwise (an ``exit`` without
    ``shutdown``, or the client gone)."""
    server = build_server()
    with contextlib.suppress(KeyboardInterrupt):
        server.start_io()
    return 0 if server.shut_down else 1
