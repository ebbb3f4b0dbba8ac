"""The language server over a real stdio pipe (``python -m eantlang.cli lsp``), driven by
pygls' own client: open a file, receive its diagnostics, hover, jump, find references,
rename, complete, format, outline, colour; debounced diagnostics after changes."""

from __future__ import annotations

import asyncio
import contextlib
import sys
from pathlib import Path

import pytest

pytest.importorskip("pygls")

from lsprotocol import types as T
from pygls.lsp.client import LanguageClient

from eantlang.language.fmt import format_text
from eantlang.lsp.server import TOKEN_TYPES

ROOT = Path(__file__).resolve().parents[2]
BAD = """\
genome g {
  inputs theta touch
  outputs 1
  N0/2 Itheta N1/2:tnah Itouhc JF7
}
"""
FIG5 = (ROOT / "examples" / "fig5.eant").read_text(encoding="utf-8")


def pos(line: int, col: int) -> T.Position:
    """1-based line and column, as eantlang counts, to the protocol's 0-based position."""
    return T.Position(line=line - 1, character=col - 1)


def doc(uri: str) -> T.TextDocumentIdentifier:
    return T.TextDocumentIdentifier(uri=uri)


async def session(tmp_path: Path) -> dict:
    client = LanguageClient("eant-test", "0")
    published: dict[str, list] = {}
    arrived = asyncio.Event()

    @client.feature(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def on_diagnostics(params: T.PublishDiagnosticsParams) -> None:
        published.setdefault(params.uri, []).append(params)
        arrived.set()

    async def next_diagnostics(uri: str, count: int) -> T.PublishDiagnosticsParams:
        for _ in range(200):
            if len(published.get(uri, [])) >= count:
                return published[uri][count - 1]
            arrived.clear()
            with contextlib.suppress(asyncio.TimeoutError):
                await asyncio.wait_for(arrived.wait(), 0.1)
        raise AssertionError(f"no diagnostics #{count} for {uri}: {published}")

    await client.start_io(sys.executable, "-m", "eantlang.cli", "lsp", "--stdio")
    got: dict = {}
    try:
        init = await client.initialize_async(
            T.InitializeParams(capabilities=T.ClientCapabilities(), root_uri=tmp_path.as_uri())
        )
        got["capabilities"] = init.capabilities
        client.initialized(T.InitializedParams())

        bad_uri = (tmp_path / "bad.eant").as_uri()
        client.text_document_did_open(
            T.DidOpenTextDocumentParams(
                text_document=T.TextDocumentItem(
                    uri=bad_uri, language_id="eant", version=1, text=BAD
                )
            )
        )
        got["bad"] = await next_diagnostics(bad_uri, 1)

        uri = (tmp_path / "fig5.eant").as_uri()
        client.text_document_did_open(
            T.DidOpenTextDocumentParams(
                text_document=T.TextDocumentItem(uri=uri, language_id="eant", version=1, text=FIG5)
            )
        )
        got["fig5"] = await next_diagnostics(uri, 1)
        genes = 7  # the line of fig5's genes
        got["hover"] = await client.text_document_hover_async(
            T.HoverParams(text_document=doc(uri), position=pos(genes, 52))
        )
        got["definition"] = await client.text_document_definition_async(
            T.DefinitionParams(text_document=doc(uri), position=pos(genes, 61))
        )
        got["references"] = await client.text_document_references_async(
            T.ReferenceParams(
                text_document=doc(uri),
                position=pos(genes, 3),
                context=T.ReferenceContext(include_declaration=True),
            )
        )
        got["highlight"] = await client.text_document_document_highlight_async(
            T.DocumentHighlightParams(text_document=doc(uri), position=pos(genes, 82))
        )
        got["rename"] = await client.text_document_rename_async(
            T.RenameParams(text_document=doc(uri), position=pos(genes, 61), new_name="N7")
        )
        got["completion"] = await client.text_document_completion_async(
            T.CompletionParams(text_document=doc(bad_uri), position=pos(4, 26))
        )
        got["actions"] = await client.text_document_code_action_async(
            T.CodeActionParams(
                text_document=doc(bad_uri),
                range=T.Range(start=pos(4, 25), end=pos(4, 25)),
                context=T.CodeActionContext(diagnostics=[]),
            )
        )
        got["symbols"] = await client.text_document_document_symbol_async(
            T.DocumentSymbolParams(text_document=doc(uri))
        )
        got["tokens"] = await client.text_document_semantic_tokens_full_async(
            T.SemanticTokensParams(text_document=doc(uri))
        )

        messy = "N0/2   Ix  # kept\n Iy\n"
        client.text_document_did_change(
            T.DidChangeTextDocumentParams(
                text_document=T.VersionedTextDocumentIdentifier(uri=uri, version=2),
                content_changes=[T.TextDocumentContentChangeWholeDocument(text="N0/2 Ix")],
            )
        )
        client.text_document_did_change(
            T.DidChangeTextDocumentParams(
                text_document=T.VersionedTextDocumentIdentifier(uri=uri, version=3),
                content_changes=[T.TextDocumentContentChangeWholeDocument(text=messy)],
            )
        )
        got["changed"] = await next_diagnostics(uri, 2)
        got["formatting"] = await client.text_document_formatting_async(
            T.DocumentFormattingParams(
                text_document=doc(uri), options=T.FormattingOptions(tab_size=2, insert_spaces=True)
            )
        )
        await asyncio.sleep(0.5)
        got["published_after_changes"] = len(published[uri])
        await client.shutdown_async(None)
        client.exit(None)
    finally:
        await asyncio.wait_for(client.stop(), 10)
    return got


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    return asyncio.run(asyncio.wait_for(session(tmp_path_factory.mktemp("lsp")), 60))


def test_diagnostics_on_open_carry_code_range_and_help(served):
    found = {d.code: d for d in served["bad"].diagnostics}
    assert set(found) == {"unknown-activation", "unknown-input", "unknown-source"}
    d = found["unknown-input"]
    assert (d.range.start.line, d.range.start.character) == (3, 24)
    assert (d.range.end.line, d.range.end.character) == (3, 30)
    assert d.message.startswith("input 'touhc' is not among the declared inputs (theta touch)")
    assert "did you mean `Itouch`?" in d.message and d.source == "eant"
    assert list(served["fig5"].diagnostics) == []


def test_hover_tells_value_sum_depth_and_parent(served):
    text = served["hover"].contents.value
    assert "**neuron** `N2/4=0.2`" in text
    assert "value −3" in text and "running sum −3" in text and "depth 1" in text
    assert "input 2 of 2 of `N0`" in text and "sub-genome of 5 genes" in text


def test_definition_references_and_rename(served):
    d = served["definition"]
    d = d[0] if isinstance(d, list) else d
    assert (d.range.start.line, d.range.start.character, d.range.end.character) == (6, 20, 28)
    refs = sorted(r.range.start.character for r in served["references"])
    assert refs == [2, 81]  # N0 and JR0
    assert sorted(h.range.start.character for h in served["highlight"]) == refs
    (edits,) = served["rename"].changes.values()
    assert sorted((e.range.start.character, e.new_text) for e in edits) == [(21, "7"), (61, "7")]


def test_completion_offers_declared_inputs(served):
    labels = [i.label for i in served["completion"].items]
    assert labels == ["Itheta", "Itouch"]


def test_quick_fix_applies_the_did_you_mean(served):
    (action,) = served["actions"]
    assert action.title == "Write `Itouch`" and action.kind == T.CodeActionKind.QuickFix
    ((edit,),) = action.edit.changes.values()
    assert (edit.range.start.character, edit.range.end.character, edit.new_text) == (
        24,
        30,
        "Itouch",
    )


def test_symbols_and_semantic_tokens(served):
    (top,) = served["symbols"]
    assert top.name == "fig5" and [c.name for c in top.children] == ["N0"]
    assert [c.name for c in top.children[0].children] == ["N1", "N2"]
    data = served["tokens"].data
    assert len(data) % 5 == 0
    kinds = {TOKEN_TYPES[data[k + 3]] for k in range(0, len(data), 5)}
    assert {"class", "parameter", "variable", "number", "keyword", "comment"} <= kinds
    assert list(served["capabilities"].semantic_tokens_provider.legend.token_types) == list(
        TOKEN_TYPES
    )


def test_changes_are_debounced_and_formatting_keeps_comments(served):
    # Two quick changes: one publication, for the last text (valid: no diagnostics).
    assert served["changed"].version == 3 and list(served["changed"].diagnostics) == []
    assert served["published_after_changes"] == 2
    (edit,) = served["formatting"]
    assert edit.new_text == format_text("N0/2   Ix  # kept\n Iy\n") == "N0/2 Ix  # kept\nIy\n"


def test_codec_counts_in_the_clients_code_units():
    from eantlang.lsp.server import Codec

    text = "\ufeffN0/2 Ix 😀x JR0  # 1 − arity\n"
    utf16 = Codec(text)
    # After the BOM (one unit), ten ASCII characters and the emoji (two units): 13.
    assert utf16.position(1, 12) == T.Position(line=0, character=13)
    assert utf16.at(T.Position(line=0, character=13)) == (1, 12)
    assert utf16.at(T.Position(line=0, character=0)) == (1, 1)
    utf8 = Codec(text, "utf-8")
    assert utf8.position(1, 12) == T.Position(line=0, character=3 + 10 + 4)
    assert Codec(text, "utf-32").position(1, 12) == T.Position(line=0, character=12)
    assert utf16.length(1, 9, 2) == 3  # the emoji and x
