"""Graphviz drawings of genomes: the network, the tree program and the linear genome.

The three views of the seed paper (Kassahun & Sommer, section 2):

- :func:`topology`, figure 2(a): the neural network, inputs at the bottom and outputs at
  the top, forward jumpers in blue, recurrent jumpers dashed red (they may point anywhere,
  so they do not constrain the layout); each neuron shows its activation; weights
  optionally on the edges.
- :func:`tree`, figure 2(b): the genome read as a tree program whose terminals are the
  inputs, bias genes and jumpers.
- :func:`linear`, figure 5: the genes in one row with their weights (``W=0.6``) and integer
  values (``[-1]``) beneath, and every sub-network shaded: a bracket row per depth shows
  each neuron's sub-genome, whose values sum to 1.

Each returns a :class:`graphviz.Digraph`; :func:`render` and :func:`save` turn one into
SVG, PNG or PDF with the ``dot`` program, and :func:`repr_svg` serves
``Genome._repr_svg_`` in Jupyter.  The library, ``eant draw`` and ``docs/figures/make.py``
all go through these functions.  Building a drawing needs only the ``graphviz`` Python
package; rendering needs the ``dot`` binary (``apt-get install graphviz``).  Every text
from a genome (names, activations) is escaped, and node names in the DOT source are
generated, never taken from user text.
"""

from __future__ import annotations

import html
import os
from collections.abc import Callable

import graphviz

from ..errors import EantError
from ..fileio import atomic_write
from ..language.validate import problems
from ..model import Genome, Neuron
from .graph import to_networkx, to_tree

__all__ = [
    "FORMATS",
    "REPR_MAX_GENES",
    "VIEWS",
    "DrawError",
    "GraphvizNotFoundError",
    "drawing",
    "format_of",
    "linear",
    "render",
    "repr_svg",
    "save",
    "topology",
    "tree",
]

#: Output formats that :func:`render` and :func:`save` produce.
FORMATS: tuple[str, ...] = ("svg", "png", "pdf")

#: Drawing colours: forward jumpers, recurrent jumpers, plain links.
FORWARD_COLOR = "#1f5fa8"
RECURRENT_COLOR = "#c0392b"
LINK_COLOR = "#333333"

#: Shades of sub-networks by depth (output sub-networks first); neighbouring sub-networks
#: of one depth alternate between the two tints, so that they stay apart.
SHADES: tuple[tuple[str, str], ...] = (
    ("#f7f7f7", "#e3e3e3"),
    ("#cfe2f3", "#9fc5e8"),
    ("#d9ead3", "#b6d7a8"),
    ("#fff2cc", "#ffe599"),
    ("#f4cccc", "#ea9999"),
    ("#d9d2e9", "#b4a7d6"),
)

_FONT = "Helvetica"


class DrawError(EantError, ValueError):
    """A drawing cannot be made as asked (an unknown view or output format)."""


class GraphvizNotFoundError(EantError, OSError):
    """The graphviz ``dot`` program, which renders drawings, is not installed."""

    def __init__(self) -> None:
        super().__init__(
            "the graphviz 'dot' program was not found; install the graphviz package "
            "(apt-get install graphviz) to render drawings"
        )


def _num(weight: float) -> str:
    # Four significant digits keep labels short; the exact weights are in the genome text.
    return format(weight, ".4g")


def _esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def _html(text: str) -> str:
    # The graphviz package passes a string wrapped in <...> through as an HTML-like label.
    return f"<{text}>"


def _valid(genome: Genome, where: str) -> Genome:
    if not isinstance(genome, Genome):
        raise TypeError(f"{where}: expected a Genome but got genome={genome!r:.60}")
    return genome


def _digraph(genome: Genome, view: str) -> graphviz.Digraph:
    name = genome.name or "genome"
    # The comment is one "//" line: a name made in code with line breaks must not end it.
    one_line = " ".join(str(name).split())
    dot = graphviz.Digraph(name=f"{name}_{view}", comment=f"eantlang {view} view of {one_line}")
    dot.attr("graph", fontname=_FONT, bgcolor="white")
    dot.attr("node", fontname=_FONT, fontsize="12")
    dot.attr("edge", fontname=_FONT, fontsize="9", color=LINK_COLOR)
    return dot


def _neuron_label(name: str, activation: str | None) -> str:
    if activation is None:
        return _html(f"<B>{_esc(name)}</B>")
    return _html(f'<B>{_esc(name)}</B><BR/><FONT POINT-SIZE="9">{_esc(activation)}</FONT>')


def topology(genome: Genome, *, weights: bool = False) -> graphviz.Digraph:
    """The network drawing of figure 2(a).

    Inputs sit at the bottom (one rank, in the order of the ``inputs`` header), outputs at
    the top; each neuron shows its id and activation.  Links are black, forward jumpers
    blue, recurrent jumpers dashed red and free of the layout (``constraint=false``).  With
    ``weights=True`` every edge is labelled with its weight, and the edge from an output
    neuron to its output with the neuron's own weight.  Raises
    :class:`~eantlang.GenomeValidationError` for an invalid genome.
    """
    _valid(genome, "topology")
    g = to_networkx(genome)
    dot = _digraph(genome, "topology")
    # ordering=in keeps the inputs of each neuron left to right in gene order, as in the
    # tree view and the genome.
    dot.attr("graph", rankdir="BT", ordering="in", nodesep="0.35", ranksep="0.45")
    ids: dict[object, str] = {}
    for key, data in g.nodes(data=True):
        kind = data["kind"]
        if kind == "input":
            ids[key] = f"input{data['index']}"
        elif kind == "bias":
            ids[key] = f"bias{data['position']}"
            dot.node(
                ids[key],
                label=_html("<I>1</I>"),
                shape="box",
                style="rounded,filled",
                fillcolor="#eeeeee",
                width="0.3",
                height="0.3",
                tooltip="bias",
            )
        else:
            ids[key] = f"neuron{data['position']}"
            dot.node(
                ids[key],
                label=_neuron_label(f"N{data['id']}", data["activation"]),
                shape="circle",
                style="filled",
                fillcolor="#dfe9f5" if data["output"] is None else "#f9e0b8",
                margin="0.02",
            )
    with dot.subgraph(name="inputs") as sub:
        sub.attr(rank="source")
        for name in genome.inputs:
            node = g.nodes[f"I{name}"]
            sub.node(
                ids[f"I{name}"],
                label=_html(_esc(name)),
                shape="box",
                style="filled",
                fillcolor="#ffffff",
                tooltip=f"input {node['index']}",
            )
            if node["index"]:  # keep the inputs left to right in the order they are fed
                sub.edge(f"input{node['index'] - 1}", ids[f"I{name}"], style="invis")
    with dot.subgraph(name="outputs") as sub:
        sub.attr(rank="sink")
        for k, _ in enumerate(genome.structure.outputs):
            sub.node(f"output{k}", label=_html(f"<I>out {k}</I>"), shape="plaintext")
            if k:  # invisible edges keep the outputs left to right in order
                sub.edge(f"output{k - 1}", f"output{k}", style="invis")
    for k, i in enumerate(genome.structure.outputs):
        extra = {"label": _num(genome.genes[i].weight)} if weights else {}
        dot.edge(f"neuron{i}", f"output{k}", **extra)
    for u, v, data in sorted(g.edges(data=True), key=lambda e: e[2]["position"]):
        attrs: dict[str, str] = {}
        if weights:
            attrs["label"] = _num(data["weight"])
        if data["kind"] == "forward":
            attrs.update(color=FORWARD_COLOR, fontcolor=FORWARD_COLOR, penwidth="1.6")
        elif data["kind"] == "recurrent":
            attrs.update(
                color=RECURRENT_COLOR,
                fontcolor=RECURRENT_COLOR,
                style="dashed",
                constraint="false",
            )
        dot.edge(ids[u], ids[v], **attrs)
    return dot


def tree(genome: Genome, *, weights: bool = False) -> graphviz.Digraph:
    """The tree-program drawing of figure 2(b): one node per gene, each neuron above its
    inputs in gene order; inputs, bias genes and jumpers are the leaves.

    Jumpers are drawn as terminals in the colours of :func:`topology` (forward blue,
    recurrent dashed red).  With ``weights=True`` every edge carries the weight of the gene
    below it.  Raises :class:`~eantlang.GenomeValidationError` for an invalid genome.
    """
    _valid(genome, "tree")
    t = to_tree(genome)
    dot = _digraph(genome, "tree")
    dot.attr("graph", rankdir="TB", ordering="out", nodesep="0.25", ranksep="0.4")
    for i, data in t.nodes(data=True):
        kind = data["kind"]
        gene = genome.genes[i]
        if kind == "neuron":
            own = gene.activation  # type: ignore[union-attr]
            dot.node(
                f"g{i}",
                label=_neuron_label(data["label"], own),
                shape="circle",
                style="filled",
                fillcolor="#dfe9f5" if data["depth"] else "#f9e0b8",
                margin="0.02",
            )
        elif kind == "input":
            dot.node(f"g{i}", label=_html(_esc(gene.name)), shape="box")  # type: ignore[union-attr]
        elif kind == "bias":
            dot.node(
                f"g{i}",
                label=_html("<I>1</I>"),
                shape="box",
                style="rounded,filled",
                fillcolor="#eeeeee",
            )
        elif kind == "forward":
            dot.node(
                f"g{i}",
                label=_html(_esc(data["label"])),
                shape="box",
                color=FORWARD_COLOR,
                fontcolor=FORWARD_COLOR,
                penwidth="1.6",
            )
        else:
            dot.node(
                f"g{i}",
                label=_html(_esc(data["label"])),
                shape="box",
                style="dashed",
                color=RECURRENT_COLOR,
                fontcolor=RECURRENT_COLOR,
            )
    for u, v, data in t.edges(data=True):
        attrs = {"label": _num(data["weight"])} if weights else {}
        dot.edge(f"g{u}", f"g{v}", **attrs)
    if weights:
        for k, i in enumerate(genome.structure.outputs):
            dot.node(f"output{k}", label=_html(f"<I>out {k}</I>"), shape="plaintext")
            dot.edge(f"output{k}", f"g{i}", label=_num(genome.genes[i].weight), dir="back")
    return dot


def linear(genome: Genome) -> graphviz.Digraph:
    """The linear-genome drawing of figure 5: the genes in one row, each with its weight
    and integer value beneath, and every sub-network shaded.

    Below the values, one bracket row per depth (the deepest first) spans each neuron's
    sub-genome and notes that its values sum to 1; a gene's cell takes the shade of the
    innermost sub-network that holds it.  The last row gives the sum over the genome, the
    number of outputs.  Needs only a genome whose structure is complete (no ``orphan`` or
    ``incomplete`` problem).
    """
    _valid(genome, "linear")
    broken = [p for p in problems(genome) if p.code in ("empty", "orphan", "incomplete", "arity")]
    if broken:
        from ..errors import GenomeValidationError

        raise GenomeValidationError(broken, genome.name)
    genes = genome.genes
    s = genome.structure
    n = len(genes)
    # Shade of each neuron's sub-network: by depth, alternating between neighbours.
    shade: dict[int, str] = {}
    seen_at_depth: dict[int, int] = {}
    for i, gene in enumerate(genes):
        if type(gene) is Neuron:
            d = s.depth[i]
            k = seen_at_depth.get(d, 0)  # type: ignore[arg-type]
            seen_at_depth[d] = k + 1  # type: ignore[index]
            shade[i] = SHADES[d % len(SHADES)][k % 2]  # type: ignore[operator]

    def cell_shade(i: int) -> str:
        owner = i if type(genes[i]) is Neuron else s.parent[i]
        return shade[owner]  # type: ignore[index]

    rows: list[str] = []
    cells: list[str] = []
    for i, gene in enumerate(genes):
        label = f"<B>{_esc(gene.label)}</B>"
        if type(gene) is Neuron and gene.activation is not None:
            label += f'<FONT POINT-SIZE="8">:{_esc(gene.activation)}</FONT>'
        cells.append(
            f'<TD BGCOLOR="{cell_shade(i)}" BORDER="1">{label}<BR/>'
            f"W={_esc(_num(gene.weight))}<BR/>[{gene.value}]</TD>"
        )
    rows.append(f"<TR>{''.join(cells)}</TR>")

    by_depth: dict[int, list[int]] = {}
    for i in shade:
        by_depth.setdefault(s.depth[i], []).append(i)  # type: ignore[arg-type]
    for d in sorted(by_depth, reverse=True):
        cells: list[str] = []
        at = 0
        for i in by_depth[d]:  # in gene order, so the spans never overlap
            if i > at:
                cells.append(f'<TD COLSPAN="{i - at}" BORDER="0"> </TD>')
            span = s.end[i] - i
            cells.append(
                f'<TD COLSPAN="{span}" BGCOLOR="{shade[i]}" BORDER="1">'
                f'<FONT POINT-SIZE="9">N{genes[i].id}: Σ = 1</FONT></TD>'  # type: ignore[union-attr]
            )
            at = s.end[i]
        if at < n:
            cells.append(f'<TD COLSPAN="{n - at}" BORDER="0"> </TD>')
        rows.append(f"<TR>{''.join(cells)}</TR>")
    total = sum(genome.values)
    outs = genome.n_outputs
    rows.append(
        f'<TR><TD COLSPAN="{n}" BORDER="0"><FONT POINT-SIZE="10">sum of the values: {total}'
        f" = {outs} output{'s' * (outs != 1)}</FONT></TD></TR>"
    )
    table = (
        '<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="2" CELLPADDING="4">'
        + "".join(rows)
        + "</TABLE>"
    )
    dot = _digraph(genome, "genome")
    if genome.name:
        dot.attr("graph", label=_html(_esc(genome.name)), labelloc="t")
    dot.node("genome", label=_html(table), shape="plaintext", margin="0")
    return dot


#: The drawings by the view name of ``eant draw --view``.
VIEWS: dict[str, Callable[..., graphviz.Digraph]] = {
    "topology": topology,
    "tree": tree,
    "genome": linear,
}


def drawing(genome: Genome, view: str = "topology", *, weights: bool = False) -> graphviz.Digraph:
    """The drawing called ``view`` (``topology``, ``tree`` or ``genome``) of ``genome``.

    ``weights`` labels the edges of the topology and tree views; the linear view always
    shows every weight.
    """
    if view not in VIEWS:
        raise DrawError(f"unknown view {view!r}; expected one of " + ", ".join(VIEWS))
    if view == "genome":
        return linear(genome)
    return VIEWS[view](genome, weights=weights)


def render(dot: graphviz.Digraph, fmt: str) -> bytes:
    """The drawing rendered by graphviz's ``dot`` as ``fmt`` (one of :data:`FORMATS`).

    Raises :class:`DrawError` for another format and :class:`GraphvizNotFoundError` when the
    ``dot`` program is not installed.
    """
    if fmt not in FORMATS:
        raise DrawError(f"cannot render format {fmt!r}; expected one of " + ", ".join(FORMATS))
    import subprocess

    from ..procs import die_with_parent

    try:
        # dot dies with this process (a killed eant draw leaves no dot running); its
        # layout warnings on stderr are dropped (the CLI's one line on stderr).
        done = subprocess.run(
            [dot.engine, f"-T{fmt}"],
            input=dot.source.encode("utf-8"),
            capture_output=True,
            preexec_fn=die_with_parent,
            check=False,
        )
    except FileNotFoundError:
        raise GraphvizNotFoundError() from None
    if done.returncode != 0:
        reason = done.stderr.decode("utf-8", "replace").strip().splitlines()
        raise DrawError(f"dot failed: {reason[0] if reason else f'exit {done.returncode}'}")
    return done.stdout


def format_of(path: str | os.PathLike[str]) -> str:
    """The output format that ``path``'s extension names (``.svg``, ``.png``, ``.pdf``)."""
    ext = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    if ext not in FORMATS:
        shown = f"extension '.{ext}'" if ext else "no extension"
        raise DrawError(
            f"{os.fspath(path)}: cannot tell the format from {shown}; use .svg, .png or .pdf"
        )
    return ext


def save(dot: graphviz.Digraph, path: str | os.PathLike[str]) -> str:
    """Render the drawing into ``path`` in the format of its extension; return the format.

    The file is written whole or not at all (a temporary file, then a rename).
    """
    fmt = format_of(path)
    data = render(dot, fmt)
    atomic_write(path, data)
    return fmt


#: Genomes longer than this show as text in Jupyter: laying out a huge network would stall
#: the notebook, and the drawing would be unreadable anyway.
REPR_MAX_GENES = 1000


def repr_svg(genome: Genome) -> str | None:
    """The topology drawing as SVG text, for Jupyter; None when it cannot be drawn (the
    ``dot`` program is missing, the genome is invalid or longer than
    :data:`REPR_MAX_GENES`), so that Jupyter falls back to the text."""
    if not isinstance(genome, Genome) or len(genome) > REPR_MAX_GENES or problems(genome):
        return None
    try:
        return render(topology(genome), "svg").decode("utf-8")
    except (GraphvizNotFoundError, graphviz.CalledProcessError):
        return None
