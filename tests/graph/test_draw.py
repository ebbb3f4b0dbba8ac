"""Tests of eantlang.pictures.draw: DOT content of the three views and real rendering with
graphviz."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import graphviz
import pytest
from hypothesis import given, settings

import eantlang
from eantlang import GenomeValidationError
from eantlang.model import Genome, Input, Neuron, RecurrentJumper
from eantlang.pictures import draw
from eantlang.testing.strategies import genomes

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _edges(source: str) -> list[str]:
    return [line.strip() for line in source.splitlines() if " -> " in line]


def _visible_edges(source: str) -> list[str]:
    return [e for e in _edges(source) if "style=invis" not in e]


# -- topology -------------------------------------------------------------------------------


def test_topology_layout(fig5: Genome) -> None:
    src = draw.topology(fig5).source
    assert "rankdir=BT" in src
    # Inputs share the bottom rank, outputs the top one.
    inputs = re.search(r"subgraph inputs \{(.*?)\}", src, re.S).group(1)  # type: ignore[union-attr]
    assert (
        "rank=source" in inputs and "input0 [label=<x>" in inputs and "input1 [label=<y>" in inputs
    )
    outputs = re.search(r"subgraph outputs \{(.*?)\}", src, re.S).group(1)  # type: ignore[union-attr]
    assert "rank=sink" in outputs and "output0" in outputs
    # Neurons show their id and activation.
    for n in ("N0", "N1", "N2", "N3"):
        assert f"<B>{n}</B>" in src
    assert src.count(">linear</FONT>") == 4


def test_topology_edges(fig5: Genome) -> None:
    src = draw.topology(fig5).source
    edges = _visible_edges(src)
    # One edge per non-output gene, one per output.
    assert len(edges) == len(fig5) - 1 + 1
    recurrent = [e for e in edges if "style=dashed" in e]
    assert len(recurrent) == 1
    assert recurrent[0].startswith("neuron0 -> neuron6")  # JR0 feeds N2 (gene 6)
    assert "constraint=false" in recurrent[0] and draw.RECURRENT_COLOR in recurrent[0]
    forward = [e for e in edges if draw.FORWARD_COLOR in e]
    assert len(forward) == 1 and forward[0].startswith("neuron2 -> neuron6")  # JF3 feeds N2
    assert "style=dashed" not in forward[0] and "constraint=false" not in forward[0]
    assert not any("label=" in e for e in edges)


def test_topology_weights(fig5: Genome) -> None:
    edges = _visible_edges(draw.topology(fig5, weights=True).source)
    assert all("label=" in e for e in edges)
    labels = sorted(re.search(r"label=([^ \]]+)", e).group(1) for e in edges)  # type: ignore[union-attr]
    assert labels == sorted(f"{g.weight:g}" for g in fig5)
    assert "neuron0 -> output0 [label=0.6]" in edges


def test_self_recurrent_connection_of_figure_6() -> None:
    after = eantlang.load("examples/fig6_after.eant")[0]
    src = draw.topology(after).source
    loops = [e for e in _edges(src) if e.startswith("neuron1 -> neuron1")]
    assert len(loops) == 1 and "style=dashed" in loops[0]
    before = draw.topology(eantlang.load("examples/fig6_before.eant")[0]).source
    # Before the mutation y feeds N1 (neuron at gene 1); after, it does not.
    assert "input1 -> neuron1" in before and "input1 -> neuron1" not in src


def test_parallel_edges_are_drawn() -> None:
    genome = eantlang.loads("N0/3 Ix=0.5 Ix=-2 B")[0]
    edges = _visible_edges(draw.topology(genome, weights=True).source)
    assert sum(e.startswith("input0 -> neuron0") for e in edges) == 2
    assert any(e.startswith("bias3 -> neuron0") for e in edges)


def test_several_outputs_keep_their_order() -> None:
    genome = eantlang.load("examples/crawler_initial.eant")[0]
    src = draw.topology(genome).source
    assert "output0 -> output1 [style=invis]" in src
    assert "input0 -> input1 [style=invis]" in src and "input1 -> input2 [style=invis]" in src


# -- tree -----------------------------------------------------------------------------------


def test_tree_view(fig5: Genome) -> None:
    src = draw.tree(fig5).source
    assert "ordering=out" in src and "rankdir=TB" in src
    edges = _edges(src)
    assert len(edges) == len(fig5) - 1
    assert edges[:2] == ["g0 -> g1", "g0 -> g6"]
    jr = re.search(r"g10 \[(.*)\]", src).group(1)  # type: ignore[union-attr]
    assert "JR0" in jr and "dashed" in jr
    jf = re.search(r"g7 \[(.*)\]", src).group(1)  # type: ignore[union-attr]
    assert "JF3" in jf and draw.FORWARD_COLOR in jf
    assert "g3 [label=<x>" in src
    with_weights = _edges(draw.tree(fig5, weights=True).source)
    assert "g6 -> g10 [label=0.2]" in with_weights
    assert "output0 -> g0 [label=0.6 dir=back]" in with_weights


# -- linear ---------------------------------------------------------------------------------


def test_linear_view_of_figure_5(fig5: Genome) -> None:
    src = draw.linear(fig5).source
    cells = re.findall(
        r"<TD BGCOLOR=\"[^\"]+\" BORDER=\"1\"><B>([^<]+)</B><BR/>W=([^<]+)<BR/>\[(-?\d+)\]", src
    )
    assert [c[0] for c in cells] == [
        "N0",
        "N1",
        "N3",
        "Ix",
        "Iy",
        "Iy",
        "N2",
        "JF3",
        "Ix",
        "Iy",
        "JR0",
    ]
    assert [c[1] for c in cells] == [
        "0.6",
        "0.8",
        "0.9",
        "0.1",
        "0.4",
        "0.5",
        "0.2",
        "0.3",
        "0.7",
        "0.8",
        "0.2",
    ]
    assert [int(c[2]) for c in cells] == list(fig5.values)
    # One shaded bracket per sub-network, spanning its genes: N3 3 genes, N1 5, N2 5, N0 11.
    spans = dict(
        (n, int(c))
        for c, n in re.findall(
            r'COLSPAN="(\d+)" BGCOLOR="[^"]+" BORDER="1"><FONT POINT-SIZE="9">N(\d+): Σ = 1', src
        )
    )
    assert spans == {"3": 3, "1": 5, "2": 5, "0": 11}
    assert "sum of the values: 1 = 1 output" in src


def test_linear_shades_neighbours_apart(fig5: Genome) -> None:
    src = draw.linear(fig5).source
    colours = re.findall(r'<TD BGCOLOR="([^"]+)" BORDER="1"><B>', src)
    # N1's and N2's sub-networks lie side by side at depth 1: different tints.
    assert colours[1] != colours[6]
    assert colours[1] == colours[5]  # Iy=0.5 belongs to N1
    assert colours[6:] == [colours[6]] * 5  # N2 JF3 Ix Iy JR0
    assert colours[2] == colours[3] == colours[4] != colours[1]  # N3's sub-network


def test_linear_needs_a_complete_structure() -> None:
    with pytest.raises(GenomeValidationError, match="incomplete"):
        draw.linear(Genome((Neuron(0, 2), Input("x"))))


# -- escaping ---------------------------------------------------------------------------------


def _hostile() -> Genome:
    name = "a<b>&\"\\n'x"
    genes = (Neuron(0, 2, activation=None), Input(name, 0.5), RecurrentJumper(0))
    return Genome(genes, name='g<&>"\\', activation="linear")


def test_labels_are_escaped() -> None:
    genome = _hostile()
    assert eantlang.problems(genome) == []
    for view in draw.VIEWS:
        src = draw.drawing(genome, view).source
        assert "a&lt;b&gt;&amp;&quot;\\n&#x27;x" in src
        assert "a<b>" not in src
        out = draw.render(draw.drawing(genome, view), "svg").decode()
        assert "a&lt;b&gt;&amp;" in out  # graphviz parsed the label as text, not markup


# -- rendering --------------------------------------------------------------------------------


@pytest.mark.parametrize("view", list(draw.VIEWS))
def test_render_svg_png_pdf(fig5: Genome, view: str) -> None:
    dot = draw.drawing(fig5, view, weights=True)
    svg = draw.render(dot, "svg")
    assert svg.lstrip().startswith((b"<?xml", b"<svg")) and b"<svg" in svg
    assert draw.render(dot, "png").startswith(PNG_MAGIC)
    assert draw.render(dot, "pdf").startswith(b"%PDF")


def test_save_follows_the_extension(fig5: Genome, tmp_path) -> None:
    dot = draw.topology(fig5)
    assert draw.save(dot, tmp_path / "a.SVG") == "svg"
    assert (tmp_path / "a.SVG").read_bytes().lstrip().startswith((b"<?xml", b"<svg"))
    assert draw.save(dot, str(tmp_path / "b.png")) == "png"
    assert (tmp_path / "b.png").read_bytes().startswith(PNG_MAGIC)
    mode = os.stat(tmp_path / "b.png").st_mode & 0o777
    assert mode & 0o044  # not left private like a temporary file
    with pytest.raises(draw.DrawError, match=r"extension '\.gif'"):
        draw.save(dot, tmp_path / "c.gif")
    with pytest.raises(draw.DrawError, match="no extension"):
        draw.save(dot, tmp_path / "c")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.SVG", "b.png"]


def test_unknown_view_and_format(fig5: Genome) -> None:
    with pytest.raises(draw.DrawError, match="unknown view 'side'"):
        draw.drawing(fig5, "side")
    with pytest.raises(draw.DrawError, match="format 'gif'"):
        draw.render(draw.topology(fig5), "gif")


def test_missing_binary(fig5: Genome, monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(draw.GraphvizNotFoundError, match="apt-get install graphviz") as info:
        draw.render(draw.topology(fig5), "svg")
    assert isinstance(info.value, eantlang.EantError) and isinstance(info.value, OSError)
    assert draw.repr_svg(fig5) is None
    assert fig5._repr_svg_() is None
    # Building a drawing and its DOT source needs no binary.
    assert "digraph" in draw.topology(fig5).source


def test_repr_svg(fig5: Genome) -> None:
    svg = fig5._repr_svg_()
    assert svg is not None and "<svg" in svg and "N2" in svg
    assert draw.repr_svg(Genome((Neuron(0, 2), Input("x")))) is None
    huge = Genome((Neuron(0, draw.REPR_MAX_GENES), *[Input("x")] * draw.REPR_MAX_GENES))
    assert huge.is_valid and draw.repr_svg(huge) is None


def test_importing_eantlang_does_not_import_graphviz() -> None:
    code = (
        "import sys, eantlang; "
        "print('graphviz' in sys.modules, 'eantlang.pictures.draw' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


# -- properties -------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(genomes())
def test_every_valid_genome_has_all_three_drawings(genome: Genome) -> None:
    n_edges = len(genome) - genome.n_outputs
    topo = _visible_edges(draw.topology(genome, weights=True).source)
    assert len(topo) == n_edges + genome.n_outputs
    assert sum("style=dashed" in e for e in topo) == sum(g.kind == "recurrent" for g in genome)
    assert len(_edges(draw.tree(genome).source)) == n_edges
    src = draw.linear(genome).source
    assert src.count(": Σ = 1</FONT>") == sum(g.kind == "neuron" for g in genome)


@settings(max_examples=8, deadline=None)
@given(genomes(max_neurons=5))
def test_dot_accepts_every_drawing(genome: Genome) -> None:
    for view in draw.VIEWS:
        assert b"<svg" in draw.render(draw.drawing(genome, view, weights=True), "svg")


def test_large_genome_draws_without_recursion() -> None:
    n = 20_000
    genome = Genome((*(Neuron(i, 1) for i in range(n)), Input("x")))
    assert len(_edges(draw.topology(genome).source)) == n + 1
    assert len(_edges(draw.tree(genome).source)) == n
    assert draw.linear(genome).source.count("Σ = 1") == n


def test_drawings_are_graphviz_digraphs(fig5: Genome) -> None:
    for view in draw.VIEWS:
        assert isinstance(draw.drawing(fig5, view), graphviz.Digraph)


# -- the committed figures ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "texts"),
    [
        ("fig2a", ["N0", "N3", ">x<", ">y<", "out 0", draw.RECURRENT_COLOR]),
        ("fig2b", ["JF3", "JR0", "N2"]),
        ("fig5", ["W=0.6", "[&#45;3]", "N3: Σ = 1", "N2: Σ = 1"]),
        ("fig6_before", [">0.5<"]),
        ("fig6_after", [">0<", draw.RECURRENT_COLOR]),
        ("fig6_after_genome", ["JR1", "W=0"]),
    ],
)
def test_committed_figures(name: str, texts: list[str]) -> None:
    # docs/figures/make.py writes these; they must show what docs/drawing.md says.
    svg = (Path(__file__).resolve().parents[2] / "docs" / "figures" / f"{name}.svg").read_text()
    assert "<svg" in svg
    for text in texts:
        assert text in svg, text
