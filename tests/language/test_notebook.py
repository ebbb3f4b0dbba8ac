"""A genome's rich display in Jupyter: HTML (drawing + table of genes), SVG, text."""

from __future__ import annotations

import re
import shutil

import pytest

from eantlang import Genome, Input, Neuron, loads

FIG5 = loads(
    "genome fig5 {\n  inputs x y\n  N0/2=0.6 N1/2=0.8 N3/2=0.9 Ix=0.1 Iy=0.4 Iy=0.5\n"
    "  N2/4=0.2 JF3=0.3 Ix=0.7 Iy=0.8 JR0=0.2\n}\n"
)[0]


def rows(html: str) -> list[list[str]]:
    body = html.split("<tbody>", 1)[1]
    return [re.findall(r"<td[^>]*>(.*?)</td>", r) for r in re.findall(r"<tr>(.*?)</tr>", body)]


def test_html_table_has_value_sum_and_depth_of_every_gene(monkeypatch):
    monkeypatch.setattr(Genome, "_repr_svg_", lambda self: None)
    html = FIG5._repr_html_()
    assert "<b>genome fig5</b>: 11 genes, 1 output, inputs x, y" in html
    table = rows(html)
    assert len(table) == 11
    assert table[0] == ["0", "<code>N0/2</code>", "0.6", "-1", "-1", "0", "output"]
    assert table[6] == ["6", "<code>N2/4</code>", "0.2", "-3", "-3", "1", "N0"]
    assert table[-1] == ["10", "<code>JR0</code>", "0.2", "1", "1", "2", "N2"]
    assert "<svg" not in html


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz's dot is not installed")
def test_html_shows_the_drawing_above_the_table():
    html = FIG5._repr_html_()
    assert html.index("<svg") < html.index("<table>")


def test_text_fallback_is_the_canonical_text():
    class Printer:
        def __init__(self):
            self.out = ""

        def text(self, s):
            self.out += s

    p = Printer()
    FIG5._repr_pretty_(p, False)
    assert p.out == str(FIG5) and p.out.startswith("genome fig5 {")


def test_html_escapes_and_cuts_long_genomes(monkeypatch):
    monkeypatch.setattr(Genome, "_repr_svg_", lambda self: None)
    odd = Genome((Neuron(0, 1, activation="<b>"), Input("x")), name="g")
    assert "&lt;b&gt;" in odd._repr_html_() and "<b>" not in odd._repr_html_().split("</p>")[1]
    chain = Genome((*(Neuron(k, 1) for k in range(700)), Input("x")))
    table = rows(chain._repr_html_())
    assert len(table) == 501 and table[-1] == ["… 201 more genes"]
