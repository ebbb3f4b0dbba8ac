"""Genomes as networkx graphs: the network of figure 2(a) and the tree program of figure 2(b).

The seed paper (Kassahun & Sommer, section 2, figure 2) shows one network three ways: (a) the
neural network, (b) the same network read as a tree program whose terminals are the inputs
and the jumpers, (c) the linear genome.  :func:`to_networkx` gives (a) as a
:class:`networkx.MultiDiGraph` and :func:`from_networkx` turns such a graph back into the
linear genome (c), exactly; :func:`to_tree` gives (b) as a :class:`networkx.DiGraph`.

Network graph (``to_networkx``)
-------------------------------

Node keys (they never collide: each kind has its own prefix, and an input name cannot hold
``@``):

- ``"N<id>"`` for a neuron, e.g. ``"N3"``: ``kind="neuron"``, ``id``, ``activation`` (the
  one it uses, its own or the genome's default), ``gene_activation`` (the one written in the
  gene, None for the default), ``depth``, ``output`` (its output index, None for a hidden
  neuron), ``position`` (its gene index) and ``weight`` (the neuron gene's weight: for an
  output neuron the factor of that network output; for a hidden neuron the same number as
  the weight of its link edge).
- ``"I<name>"`` for each distinct input name (every declared input, read or not):
  ``kind="input"``, ``name``, ``index`` (its place in the ``inputs`` order).
- ``"B@<position>"`` for each bias gene, e.g. ``"B@7"``: ``kind="bias"``, ``position``.

One edge per gene that is not an output neuron, from what the gene reads to the neuron it
is an input of (its parent), with edge key ``position`` (the gene index) and attributes
``weight``, ``position`` and ``kind``: ``"link"`` for an input gene, a bias gene or a child
neuron, ``"forward"`` for a forward jumper (from its source neuron), ``"recurrent"`` for a
recurrent jumper.  Parallel edges are real: a neuron may read the same input twice.

Graph attributes keep the genome's headers: ``inputs`` (tuple of names, in feeding order),
``name``, ``activation`` (the default) and ``outputs`` (the declared count or None).

The inverse (``from_networkx``)
-------------------------------

:func:`from_networkx` reads only attributes, never node keys, so a graph built by hand may
use any keys.  The gene order comes from the edges' ``position``: a neuron's inputs are its
in-edges sorted by position, outputs are ordered by their ``output`` index.  Positions need
not be consecutive, but must increase along the genome that they describe.  Where the
effective ``activation`` of a neuron node disagrees with its ``gene_activation`` (someone
edited it), the edited ``activation`` wins.  A hidden neuron's weight is that of its link
edge; the node's ``weight`` counts only for output neurons.

Everything here runs in loops over genes with explicit stacks, never recursion over the
depth of the genome, so a chain of 100,000 neurons converts like any other genome.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import pairwise
from numbers import Integral, Real
from typing import Any

import networkx as nx

from ..errors import EantError
from ..language.validate import validate
from ..model import Bias, ForwardJumper, Gene, Genome, Input, Neuron, RecurrentJumper

__all__ = [
    "GraphError",
    "bias_key",
    "from_networkx",
    "input_key",
    "neuron_key",
    "to_networkx",
    "to_tree",
]

class GraphError(EantError, ValueError):
    """A networkx graph encodes no genome: a missing or wrong attribute, an edge that cannot
    be a gene, a cycle of link edges, positions that do not form a genome..."""


def neuron_key(neuron_id: int) -> str:
    """The node key of neuron ``neuron_id`` in :func:`to_networkx` graphs (``"N3"``)."""
    return f"N{neuron_id}"


def input_key(name: str) -> str:
    """The node key of input ``name`` in :func:`to_networkx` graphs (``"Ix"``)."""
    return f"I{name}"


def bias_key(position: int) -> str:
    """The node key of the bias gene at ``position`` in :func:`to_networkx` graphs."""
    return f"B@{position}"


#: For each kind of gene: the ``kind`` of its edge, and the key of the node that the edge
#: comes from, as a function of the gene and its index.
_EDGE: dict[type, tuple[str, Callable[[Any, int], str]]] = {
    Neuron: ("link", lambda g, i: neuron_key(g.id)),
    Input: ("link", lambda g, i: input_key(g.name)),
    Bias: ("link", lambda g, i: bias_key(i)),
    ForwardJumper: ("forward", lambda g, i: neuron_key(g.source)),
    RecurrentJumper: ("recurrent", lambda g, i: neuron_key(g.source)),
}


def _check_genome(genome: Genome, where: str) -> Genome:
    if not isinstance(genome, Genome):
        raise TypeError(f"{where}: expected a Genome but got genome={genome!r:.60}")
    return validate(genome)


def to_networkx(genome: Genome) -> nx.MultiDiGraph:
    """The network of a valid genome as a :class:`networkx.MultiDiGraph` (figure 2(a)).

    See the module docstring for node keys and attributes.  Raises
    :class:`~eantlang.GenomeValidationError` for an invalid genome.
    """
    _check_genome(genome, "to_networkx")
    s = genome.structure
    genes = genome.genes
    graph = nx.MultiDiGraph(
        inputs=genome.inputs,
        name=genome.name,
        activation=genome.activation,
        outputs=genome.outputs,
    )
    for index, name in enumerate(genome.inputs):
        graph.add_node(input_key(name), kind="input", name=name, index=index)
    output_of = {p: k for k, p in enumerate(s.outputs)}
    # Nodes first, so that a forward jumper may read a neuron further right in the genome.
    for i, gene in enumerate(genes):
        if type(gene) is Neuron:
            graph.add_node(
                neuron_key(gene.id),
                kind="neuron",
                id=gene.id,
                activation=genome.activation_of(i),
                gene_activation=gene.activation,
                depth=s.depth[i],
                output=output_of.get(i),
                position=i,
                weight=gene.weight,
            )
        elif type(gene) is Bias:
            graph.add_node(bias_key(i), kind="bias", position=i)
    for i, gene in enumerate(genes):
        p = s.parent[i]
        if p is None:
            continue  # an output neuron: its weight lives on its node
        kind, source = _EDGE[type(gene)]
        graph.add_edge(
            source(gene, i),
            neuron_key(genes[p].id),  # type: ignore[union-attr]
            key=i,
            weight=gene.weight,
            position=i,
            kind=kind,
        )
    return graph


def to_tree(genome: Genome) -> nx.DiGraph:
    """The genome read as a tree program (figure 2(b)): inputs and jumpers are terminals.

    One node per gene, keyed by the gene index, with attributes ``label`` (``N2``, ``Ix``,
    ``B``, ``JF3``, ``JR0``), ``kind`` (``neuron``, ``input``, ``bias``, ``forward``,
    ``recurrent``), ``weight``, ``value`` (the gene's integer value) and ``depth``.  Edges
    run from each neuron to its inputs, added in gene order, with ``order`` (0 for the first
    input) and the child's ``weight``.  Output neurons are roots; the graph attribute
    ``outputs`` lists their gene indices in output order.
    """
    _check_genome(genome, "to_tree")
    s = genome.structure
    tree = nx.DiGraph(name=genome.name, outputs=s.outputs)
    for i, gene in enumerate(genome.genes):
        tree.add_node(
            i,
            label=gene.label,
            kind=gene.kind,
            weight=gene.weight,
            value=gene.value,
            depth=s.depth[i],
        )
    for i, children in enumerate(s.children):
        for order, c in enumerate(children):
            tree.add_edge(i, c, order=order, weight=genome.genes[c].weight)
    return tree


# -- the inverse ---------------------------------------------------------------------------


def _describe(graph: nx.MultiDiGraph, node: Any) -> str:
    data = graph.nodes[node]
    if data.get("kind") == "neuron" and isinstance(data.get("id"), Integral):
        return f"neuron node {node!r} (N{data['id']})"
    return f"{data.get('kind', 'node')} node {node!r}"


def _require(data: dict, attr: str, what: str) -> Any:
    if attr not in data:
        raise GraphError(f"from_networkx: {what} has no {attr!r} attribute")
    return data[attr]


def _integer(value: Any, attr: str, what: str, *, optional: bool = False) -> int | None:
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise GraphError(f"from_networkx: {what} has {attr}={value!r}; expected an int")
    return int(value)


def _weight(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise GraphError(f"from_networkx: {what} has weight={value!r}; expected a number")
    return float(value)


def from_networkx(graph: nx.MultiDiGraph) -> Genome:
    """The genome that a graph of the :func:`to_networkx` shape encodes; its exact inverse.

    ``from_networkx(to_networkx(g)) == g`` for every valid genome.  Raises
    :class:`GraphError` when the graph encodes no genome (a missing or mistyped attribute, an
    edge into something that is not a neuron, a neuron with two parents or none, a cycle of
    link edges, positions out of genome order) and
    :class:`~eantlang.GenomeValidationError` when the genome it encodes breaks a rule of the
    language (for instance a forward jumper that could close a loop).
    """
    if not isinstance(graph, nx.Graph) or not graph.is_directed():
        raise TypeError(
            f"from_networkx: expected a directed networkx graph but got graph={graph!r:.60}"
        )
    attrs = graph.graph
    default = attrs.get("activation", "linear")
    if not isinstance(default, str):
        raise GraphError(
            f"from_networkx: the graph's activation={default!r} is not an activation name"
        )

    # Classify the nodes and check their attributes.
    neurons: dict[Any, dict] = {}
    for node, data in graph.nodes(data=True):
        kind = data.get("kind")
        what = f"node {node!r}"
        if kind == "neuron":
            _integer(_require(data, "id", what), "id", what)
            output = _integer(data.get("output"), "output", what, optional=True)
            neurons[node] = {"output": output}
        elif kind == "input":
            name = _require(data, "name", what)
            if not isinstance(name, str):
                raise GraphError(f"from_networkx: {what} has name={name!r}; expected a str")
        elif kind != "bias":
            raise GraphError(
                f"from_networkx: {what} has kind={kind!r}; expected 'neuron', 'input' or 'bias'"
            )

    # Every edge is one gene: (position, source node, kind, weight), grouped by target.
    inputs_of: dict[Any, list[tuple[int, Any, str, float]]] = {n: [] for n in neurons}
    parent_of: dict[Any, Any] = {}
    bias_uses: dict[Any, int] = {}
    positions: dict[int, str] = {}
    for u, v, data in _edges(graph):
        what = f"edge {u!r} -> {v!r}"
        if v not in neurons:
            raise GraphError(
                f"from_networkx: {what} ends at {_describe(graph, v)}; edges must end at a neuron"
            )
        kind = _require(data, "kind", what)
        position = _integer(_require(data, "position", what), "position", what)
        weight = _weight(_require(data, "weight", what), what)
        if position in positions:
            raise GraphError(
                f"from_networkx: {what} has position={position}, "
                f"already used by {positions[position]}"
            )
        positions[position] = what
        source_kind = graph.nodes[u].get("kind")
        if kind == "link":
            if source_kind == "neuron":
                if u in parent_of:
                    raise GraphError(
                        f"from_networkx: {_describe(graph, u)} has two parents via link edges "
                        f"(to {parent_of[u]!r} and to {v!r}); a neuron feeds one neuron"
                    )
                parent_of[u] = v
            elif source_kind == "bias":
                bias_uses[u] = bias_uses.get(u, 0) + 1
        elif kind in ("forward", "recurrent"):
            if source_kind != "neuron":
                raise GraphError(
                    f"from_networkx: {what} is a {kind} jumper but starts at "
                    f"{_describe(graph, u)}; a jumper reads a neuron"
                )
        else:
            raise GraphError(
                f"from_networkx: {what} has kind={kind!r}; expected 'link', 'forward' or "
                "'recurrent'"
            )
        inputs_of[v].append((position, u, kind, weight))
    for node, data in graph.nodes(data=True):
        if data.get("kind") == "bias" and bias_uses.get(node, 0) != 1:
            count = bias_uses.get(node, 0)
            raise GraphError(
                f"from_networkx: bias node {node!r} feeds {count} neurons; a bias node is one "
                "bias gene and feeds exactly one neuron"
            )

    # Outputs: the neurons that feed no neuron, numbered by their ``output`` attribute.
    outputs: dict[int, Any] = {}
    for node, info in neurons.items():
        output = info["output"]
        if node in parent_of:
            if output is not None:
                raise GraphError(
                    f"from_networkx: {_describe(graph, node)} is output {output} but has a link "
                    f"edge to {parent_of[node]!r}; an output neuron feeds no neuron"
                )
            continue
        if output is None:
            raise GraphError(
                f"from_networkx: {_describe(graph, node)} feeds no neuron and is no output "
                "(its 'output' attribute is None)"
            )
        if output in outputs:
            raise GraphError(
                f"from_networkx: {_describe(graph, node)} and {_describe(graph, outputs[output])} "
                f"are both output {output}"
            )
        outputs[output] = node
    if sorted(outputs) != list(range(len(outputs))):
        raise GraphError(
            f"from_networkx: the output indices {sorted(outputs)} are not 0..{len(outputs) - 1}"
        )
    for node, ins in inputs_of.items():
        if not ins:
            raise GraphError(
                f"from_networkx: {_describe(graph, node)} has no incoming edges; "
                "a neuron has at least one input"
            )
        ins.sort(key=lambda item: item[0])

    # Lay the genes out in preorder with an explicit stack: each neuron, then its inputs.
    genes: list[Gene] = []
    gene_positions: list[int | None] = []
    placed: set[Any] = set()
    stack: list[tuple[Any, ...]] = []
    for k in reversed(range(len(outputs))):
        node = outputs[k]
        data = graph.nodes[node]
        what = _describe(graph, node)
        weight = _weight(_require(data, "weight", what), what)
        position = _integer(data.get("position"), "position", what, optional=True)
        stack.append(("neuron", node, weight, position))
    while stack:
        item = stack.pop()
        if item[0] == "terminal":
            _, source, kind, weight, position = item
            genes.append(_terminal(graph, source, kind, weight))
            gene_positions.append(position)
            continue
        _, node, weight, position = item
        placed.add(node)
        data = graph.nodes[node]
        ins = inputs_of[node]
        genes.append(Neuron(int(data["id"]), len(ins), weight, _activation(graph, node, default)))
        gene_positions.append(position)
        for pos, source, kind, w in reversed(ins):
            if kind == "link" and graph.nodes[source].get("kind") == "neuron":
                stack.append(("neuron", source, w, pos))
            else:
                stack.append(("terminal", source, kind, w, pos))
    missing = [n for n in neurons if n not in placed]
    if missing:
        raise GraphError(f"from_networkx: {_cycle(graph, missing[0], parent_of)}")

    known = [p for p in gene_positions if p is not None]
    for a, b in pairwise(known):
        if b <= a:
            raise GraphError(
                f"from_networkx: positions do not form a genome: position {b} comes after "
                f"position {a} in the gene order the edges describe"
            )

    inputs = attrs.get("inputs")
    if inputs is not None:
        if isinstance(inputs, str):
            raise GraphError(
                f"from_networkx: the graph's inputs={inputs!r} must be a sequence of names"
            )
        inputs = tuple(inputs)
    name = attrs.get("name")
    outputs_header = attrs.get("outputs")
    if outputs_header is not None:
        outputs_header = _integer(outputs_header, "outputs", "the graph")
    try:
        genome = Genome(tuple(genes), inputs, name, default, outputs_header)
    except (TypeError, EantError) as exc:
        raise GraphError(f"from_networkx: the graph's headers are wrong: {exc}") from None
    return validate(genome)


def _edges(graph: nx.DiGraph) -> Any:
    if graph.is_multigraph():
        return ((u, v, d) for u, v, _, d in graph.edges(keys=True, data=True))
    return graph.edges(data=True)


def _activation(graph: nx.MultiDiGraph, node: Any, default: str) -> str | None:
    data = graph.nodes[node]
    gene_activation = data.get("gene_activation")
    effective = data.get("activation")
    for attr, value in (("gene_activation", gene_activation), ("activation", effective)):
        if value is not None and not isinstance(value, str):
            raise GraphError(
                f"from_networkx: {_describe(graph, node)} has {attr}={value!r}; "
                "expected an activation name"
            )
    if effective is None or effective == (gene_activation or default):
        return gene_activation
    return effective


def _terminal(graph: nx.MultiDiGraph, source: Any, kind: str, weight: float) -> Gene:
    data = graph.nodes[source]
    if kind == "forward":
        return ForwardJumper(int(data["id"]), weight)
    if kind == "recurrent":
        return RecurrentJumper(int(data["id"]), weight)
    if data["kind"] == "input":
        return Input(data["name"], weight)
    return Bias(weight)


def _cycle(graph: nx.MultiDiGraph, start: Any, parent_of: dict) -> str:
    # Every neuron not reached from an output has a parent; following parents must
    # therefore end in a loop, which is what the message names.
    seen: dict[Any, int] = {}
    path: list[Any] = []
    node = start
    while node not in seen:
        seen[node] = len(path)
        path.append(node)
        node = parent_of[node]
    loop = path[seen[node] :]
    names = " -> ".join(repr(n) for n in [*loop, loop[0]])
    return f"link edges form a cycle ({names}); a network's links must form trees"
