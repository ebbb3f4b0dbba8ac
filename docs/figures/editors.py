"""Render the screenshots of docs/editors.md from the real lexer and the real server.

``editor_highlight.png``: a genome file coloured by :class:`eantlang.language.highlight.EantLexer`
(the Pygments lexer of the docs site).  ``editor_server.png``: a genome with mistakes as an
editor shows it while talking to ``eant lsp``: the server is started over stdio (pygls'
client), the file opened, its diagnostics and a hover asked for, and what came back is drawn
over the coloured text (wavy lines under the diagnostics' ranges, the hover as a tooltip)::

    .venv/bin/python docs/figures/editors.py      # needs pygls: pip install -e '.[lsp]'
"""

from __future__ import annotations

import asyncio
import re
import sys
from pathlib import Path

from lsprotocol import types as T
from PIL import Image, ImageDraw, ImageFont
from pygls.lsp.client import LanguageClient
from pygments import lex
from pygments.styles import get_style_by_name

from eantlang.language.highlight import EantLexer

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"
SIZE = 15
STYLE = get_style_by_name("default")

BUGGY = """\
# A crawler controller, typed by hand
genome controller {
  inputs theta1 theta2 touch
  outputs 3
  N0/4:tanh Itheta1=0.5 Itouhc=-1.2 B=0.1
  N1/2:sigmoid Itheta2 JR0=0.3
  N2/2:tnah Itheta1 JF9
}
"""
#: Where the hover is asked for (1-based line and column): on N1/2.
HOVER_AT = (6, 4)


async def ask_server(text: str) -> tuple[list[T.Diagnostic], str]:
    """Open ``text`` in a fresh ``eant lsp``; its diagnostics and the hover at HOVER_AT."""
    client = LanguageClient("screenshots", "0")
    got: list[T.PublishDiagnosticsParams] = []
    came = asyncio.Event()

    @client.feature(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def on_diagnostics(params: T.PublishDiagnosticsParams) -> None:
        got.append(params)
        came.set()

    await client.start_io(sys.executable, "-m", "eantlang.cli", "lsp")
    await client.initialize_async(T.InitializeParams(capabilities=T.ClientCapabilities()))
    client.initialized(T.InitializedParams())
    uri = "file:///controller.eant"
    client.text_document_did_open(
        T.DidOpenTextDocumentParams(
            text_document=T.TextDocumentItem(uri=uri, language_id="eant", version=1, text=text)
        )
    )
    await asyncio.wait_for(came.wait(), 30)
    line, col = HOVER_AT
    hover = await client.text_document_hover_async(
        T.HoverParams(
            text_document=T.TextDocumentIdentifier(uri=uri),
            position=T.Position(line=line - 1, character=col - 1),
        )
    )
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()
    return list(got[0].diagnostics), hover.contents.value if hover else ""


def _colour(token: object) -> str:
    while token not in STYLE.styles or not STYLE.style_for_token(token)["color"]:
        if token.parent is None:  # type: ignore[attr-defined]
            return "000000"
        token = token.parent  # type: ignore[attr-defined]
    return STYLE.style_for_token(token)["color"] or "000000"


class Canvas:
    """Monospaced text drawn with the Pygments style's colours, with a line-number gutter."""

    def __init__(self, text: str, extra_lines: int = 0, width_chars: int = 92) -> None:
        self.font = ImageFont.truetype(FONT, SIZE)
        self.cw = self.font.getbbox("M")[2]
        self.lh = SIZE + 7
        self.gutter = 4 * self.cw
        self.pad = 12
        lines = text.split("\n")
        height = self.pad * 2 + self.lh * (len(lines) + extra_lines)
        width = self.pad * 2 + self.gutter + self.cw * width_chars
        self.image = Image.new("RGB", (width, height), "#ffffff")
        self.draw = ImageDraw.Draw(self.image)
        self.lines = lines
        for k in range(len(lines) - (lines[-1] == "")):
            self.draw.text((self.pad, self.y(k + 1)), f"{k + 1:>3}", fill="#999999", font=self.font)
        line, col = 1, 1
        for token, value in lex(text, EantLexer()):
            for part in re.split(r"(\n)", value):
                if part == "\n":
                    line, col = line + 1, 1
                elif part:
                    self.draw.text(
                        (self.x(col), self.y(line)), part, fill="#" + _colour(token), font=self.font
                    )
                    col += len(part)

    def x(self, col: int) -> int:
        return self.pad + self.gutter + (col - 1) * self.cw

    def y(self, line: int) -> int:
        return self.pad + (line - 1) * self.lh

    def squiggle(self, line: int, col: int, end_col: int, colour: str = "#e51400") -> None:
        y = self.y(line) + SIZE + 3
        x0, x1 = self.x(col), self.x(end_col)
        points = [(x, y + (2 if (x // 3) % 2 else 0)) for x in range(x0, x1 + 1, 3)]
        self.draw.line(points, fill=colour, width=1)

    def tooltip(self, line: int, col: int, text: str, width_chars: int) -> None:
        rows = text.split("\n")
        x, y = self.x(col), self.y(line + 1) + 2
        w = (width_chars + 2) * self.cw
        h = len(rows) * self.lh + 8
        self.draw.rectangle((x, y, x + w, y + h), fill="#f3f3f3", outline="#c8c8c8")
        for k, row in enumerate(rows):
            bold = row.startswith("!")
            self.draw.text(
                (x + self.cw, y + 4 + k * self.lh),
                row.lstrip("!"),
                fill="#a31515" if bold else "#333333",
                font=self.font,
            )


def _plain(markdown: str) -> list[str]:
    out = []
    for para in markdown.split("\n\n"):
        out.append(para.replace("**", "").replace("`", ""))
    return out


def highlight_png(out: Path) -> None:
    text = (ROOT / "examples" / "fig5.eant").read_text(encoding="utf-8")
    canvas = Canvas(text, width_chars=max(map(len, text.split("\n"))) + 1)
    canvas.image.save(out)


def server_png(out: Path) -> None:
    diagnostics, hover = asyncio.run(ask_server(BUGGY))
    notes = []
    for d in diagnostics:
        first, *rest = d.message.split("\n")
        notes.append(f"!{d.range.start.line + 1}:{d.range.start.character + 1} {d.code}: {first}")
        notes += [f"    {r}" for r in rest]
    hover_rows = _plain(hover)
    canvas = Canvas(BUGGY, extra_lines=len(hover_rows) + len(notes) + 3, width_chars=114)
    for d in diagnostics:
        r = d.range
        canvas.squiggle(r.start.line + 1, r.start.character + 1, r.end.character + 1)
    # The hover below the text, with a line up to the gene it is about (so that it hides
    # none of the diagnostics).
    line, col = HOVER_AT
    below = len(BUGGY.split("\n")) - 1
    canvas.tooltip(below, col - 2, "\n".join(hover_rows), max(map(len, hover_rows)))
    x = canvas.x(col - 2) + canvas.cw // 2  # in the indentation, clear of the text
    canvas.draw.line(
        (x + canvas.cw, canvas.y(line) + SIZE // 2, x, canvas.y(line) + SIZE // 2), fill="#c8c8c8"
    )
    canvas.draw.line((x, canvas.y(line) + SIZE // 2, x, canvas.y(below + 1) + 2), fill="#c8c8c8")
    y_line = below + len(hover_rows) + 2
    canvas.draw.text((canvas.pad, canvas.y(y_line)), "PROBLEMS", fill="#555555", font=canvas.font)
    for k, row in enumerate(notes):
        colour = "#e51400" if row.startswith("!") else "#555555"
        canvas.draw.text(
            (canvas.pad, canvas.y(y_line + 1 + k)), row.lstrip("!"), fill=colour, font=canvas.font
        )
    canvas.image.save(out)


def main() -> None:
    highlight_png(HERE / "editor_highlight.png")
    server_png(HERE / "editor_server.png")


if __name__ == "__main__":
    main()
