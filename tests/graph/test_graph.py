"""Tests of eantlang.pictures.graph: genomes as networkx graphs (figure 2(a)) and tree
programs (2(b))."""

from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import eantlang
from eantlang import GenomeValidationError, from_networkx, to_networkx, to_tree
from eantlang.model import Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper
from eantlang.pictures.graph import GraphError
from eantlang.testing.strategies import genomes


@pytest.fixture(scope="module")
def fig5() -> Genome:
    return eantlang.load("examples/fig5.eant")[0]


def _kinds(graph: nx.MultiDiGraph) -> dict[str, int]:
    counts: dict[str, int] = {}
    for _, _, kind in graph.edges(data="kind"):
        counts[kind] = counts.get(kind, 0) + 1
    return counts


# -- to_networkx on hand-made genomes -------------------------------------------------------


def test_fig5_nodes(fig5: Genome) -> None:
    g = to_networkx(fig5)
    assert set(g.nodes) == {"N0", "N1", "N2", "N3", "Ix", "Iy"}
    assert [n for n, k in g.nodes(data="kind") if k == "neuron"] == ["N0", "N1", "N3", "N2"]
    assert g.nodes["Ix"] == {"kind": "input", "name": "x", "index": 0}
    assert g.nodes["Iy"]["index"] == 1
    n0 = g.nodes["N0"]
    assert (n0["id"], n0["depth"], n0["output"], n0["weight"], n0["activation"]) == (
        0,
        0,
        0,
        0.6,
        "linear",
    )
    assert g.nodes["N3"]["depth"] == 2 and g.nodes["N3"]["output"] is None
    assert g.nodes["N2"]["position"] == 6
    assert g.graph == {"inputs": ("x", "y"), "name": "fig5", "activation": "linear", "outputs": 1}


def test_fig5_edges(fig5: Genome) -> None:
    g = to_networkx(fig5)
    # One edge per gene except the output neuron N0.
    assert g.number_of_edges() == len(fig5) - 1 == 10
    assert _kinds(g) == {"link": 8, "forward": 1, "recurrent": 1}
    assert g.get_edge_data("N3", "N2") == {7: {"weight": 0.3, "position": 7, "kind": "forward"}}
    assert g.get_edge_data("N0", "N2") == {10: {"weight": 0.2, "position": 10, "kind": "recurrent"}}
    assert g.get_edge_data("N3", "N1") == {2: {"weight": 0.9, "position": 2, "kind": "link"}}
    # Figure 2(a): y feeds N3, N1 and N2; x feeds N3 and N2.
    assert sorted(v for _, v in g.out_edges("Iy")) == ["N1", "N2", "N3"]
    assert sorted(v for _, v in g.out_edges("Ix")) == ["N2", "N3"]
    assert g.in_degree("N2") == 4 and g.in_degree("N0") == 2


def test_same_input_twice_gives_parallel_edges() -> None:
    genome = eantlang.loads("N0/3 Ix=0.5 Ix=-2 Iy")[0]
    g = to_networkx(genome)
    assert g.number_of_edges("Ix", "N0") == 2
    assert sorted(d["weight"] for d in g.get_edge_data("Ix", "N0").values()) == [-2.0, 0.5]
    assert from_networkx(g) == genome


def test_bias_genes_are_distinct_nodes() -> None:
    genome = eantlang.loads("N0/2 B=0.5 N1/2 B=-1 Ia")[0]
    g = to_networkx(genome)
    assert {n for n, k in g.nodes(data="kind") if k == "bias"} == {"B@1", "B@3"}
    assert g.get_edge_data("B@1", "N0")[1]["weight"] == 0.5
    assert g.get_edge_data("B@3", "N1")[3]["weight"] == -1.0


def test_declared_unused_inputs_and_headers_survive() -> None:
    text = "genome g {\n inputs b a c\n outputs 2\n activation tanh\n N0/1:relu Ia N1/1=3 Ib\n}"
    genome = eantlang.loads(text)[0]
    g = to_networkx(genome)
    assert g.nodes["Ic"] == {"kind": "input", "name": "c", "index": 2}
    assert g.degree("Ic") == 0
    assert g.nodes["N0"]["activation"] == "relu"
    assert g.nodes["N1"]["activation"] == "tanh"
    assert g.nodes["N1"]["gene_activation"] is None
    assert g.nodes["N1"]["output"] == 1 and g.nodes["N1"]["weight"] == 3.0
    assert from_networkx(g) == genome


def test_invalid_genome_is_refused() -> None:
    bad = Genome((Neuron(0, 2), Input("x")))
    with pytest.raises(GenomeValidationError, match="incomplete"):
        to_networkx(bad)
    with pytest.raises(GenomeValidationError):
        to_tree(bad)
    with pytest.raises(TypeError, match="expected a Genome"):
        to_networkx("N0/1 Ix")  # type: ignore[arg-type]


# -- properties -----------------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(genomes())
def test_round_trip(genome: Genome) -> None:
    assert from_networkx(to_networkx(genome)) == genome


@settings(max_examples=100, deadline=None)
@given(genomes())
def test_without_recurrent_edges_the_network_is_acyclic(genome: Genome) -> None:
    g = to_networkx(genome)
    forward_only = nx.MultiDiGraph()
    forward_only.add_nodes_from(g.nodes)
    forward_only.add_edges_from(
        (u, v, k) for u, v, k, kind in g.edges(keys=True, data="kind") if kind != "recurrent"
    )
    assert nx.is_directed_acyclic_graph(forward_only)


@settings(max_examples=100, deadline=None)
@given(genomes())
def test_counts(genome: Genome) -> None:
    g = to_networkx(genome)
    n_neurons = sum(type(x) is Neuron for x in genome)
    n_bias = sum(type(x) is Bias for x in genome)
    assert g.number_of_nodes() == n_neurons + n_bias + len(genome.inputs)
    assert g.number_of_edges() == len(genome) - genome.n_outputs
    assert sorted(p for _, _, p in g.edges(data="position")) == sorted(
        set(range(len(genome))) - set(genome.structure.outputs)
    )
    kinds = _kinds(g)
    assert kinds.get("forward", 0) == sum(type(x) is ForwardJumper for x in genome)
    assert kinds.get("recurrent", 0) == sum(type(x) is RecurrentJumper for x in genome)


@settings(max_examples=100, deadline=None)
@given(genomes())
def test_tree_is_a_forest_of_the_outputs(genome: Genome) -> None:
    t = to_tree(genome)
    assert nx.is_forest(t) and t.number_of_nodes() == len(genome)
    roots = [n for n in t if t.in_degree(n) == 0]
    assert roots == list(genome.structure.outputs) == list(t.graph["outputs"])
    leaves = {n for n in t if t.out_degree(n) == 0}
    assert leaves == {i for i, x in enumerate(genome) if type(x) is not Neuron}
    for i in t:
        kids = sorted(t.successors(i), key=lambda c: t.edges[i, c]["order"])
        assert tuple(kids) == genome.structure.children[i]


@settings(max_examples=60, deadline=None)
@given(genomes(), st.data())
def test_positions_need_only_increase(genome: Genome, data: st.DataObject) -> None:
    # Spreading positions apart keeps the gene order, so the genome is the same.
    g = to_networkx(genome)
    scale = data.draw(st.integers(2, 10))
    for _, _, d in g.edges(data=True):
        d["position"] = d["position"] * scale + 1
    for _, d in g.nodes(data=True):
        if "position" in d:
            d["position"] = d["position"] * scale + 1
    assert from_networkx(g) == genome


# -- to_tree ----------------------------------------------------------------------------------


def test_fig5_tree(fig5: Genome) -> None:
    t = to_tree(fig5)
    assert t.number_of_nodes() == 11 and t.number_of_edges() == 10
    assert [t.nodes[i]["label"] for i in range(11)] == [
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
    assert t.nodes[7]["kind"] == "forward" and t.nodes[10]["kind"] == "recurrent"
    assert t.nodes[6]["value"] == -3 and t.nodes[6]["weight"] == 0.2
    assert list(t.successors(6)) == [7, 8, 9, 10]
    assert [t.edges[6, c]["order"] for c in (7, 8, 9, 10)] == [0, 1, 2, 3]
    assert t.edges[0, 6]["weight"] == 0.2


# -- from_networkx errors ---------------------------------------------------------------------


def _graph(text: str) -> nx.MultiDiGraph:
    return to_networkx(eantlang.loads(text)[0])


def test_cycle_of_links() -> None:
    g = _graph("N0/1 N1/1 N2/1 Ix")
    g.remove_edge("Ix", "N2")
    g.add_edge("N1", "N2", key=3, weight=1.0, position=3, kind="link")
    # N1 now has two parents; fix that by cutting N1 -> N0 and feeding N0 from x.
    g.remove_edge("N1", "N0")
    g.add_edge("Ix", "N0", key=1, weight=1.0, position=1, kind="link")
    with pytest.raises(GraphError, match=r"cycle \('N1' -> 'N2' -> 'N1'\)|cycle \('N2' -> 'N1'"):
        from_networkx(g)


def test_self_link_is_a_cycle() -> None:
    g = _graph("N0/1 N1/1 Ix")
    g.remove_edge("N1", "N0")
    g.add_edge("Ix", "N0", key=1, weight=1.0, position=1, kind="link")
    g.add_edge("N1", "N1", key=5, weight=1.0, position=5, kind="link")
    with pytest.raises(GraphError, match="cycle"):
        from_networkx(g)


def test_two_parents() -> None:
    g = _graph("N0/2 N1/1 Ix N2/1 Iy")
    g.add_edge("N1", "N2", key=9, weight=1.0, position=9, kind="link")
    with pytest.raises(GraphError, match="two parents"):
        from_networkx(g)


@pytest.mark.parametrize("attr", ["kind", "position", "weight"])
def test_missing_edge_attribute(attr: str) -> None:
    g = _graph("N0/2 Ix Iy")
    del g.edges["Iy", "N0", 2][attr]
    with pytest.raises(GraphError, match=rf"edge 'Iy' -> 'N0' has no '{attr}'"):
        from_networkx(g)


def test_missing_node_attributes() -> None:
    g = _graph("N0/2 Ix Iy")
    del g.nodes["N0"]["weight"]
    with pytest.raises(GraphError, match="no 'weight'"):
        from_networkx(g)
    g = _graph("N0/2 Ix Iy")
    del g.nodes["N0"]["id"]
    with pytest.raises(GraphError, match="no 'id'"):
        from_networkx(g)
    g = _graph("N0/2 Ix Iy")
    del g.nodes["Ix"]["kind"]
    with pytest.raises(GraphError, match="kind=None"):
        from_networkx(g)


def test_wrong_attribute_types() -> None:
    g = _graph("N0/2 Ix Iy")
    g.edges["Ix", "N0", 1]["weight"] = "0.5"
    with pytest.raises(GraphError, match=r"weight='0\.5'"):
        from_networkx(g)
    g = _graph("N0/2 Ix Iy")
    g.edges["Ix", "N0", 1]["position"] = True
    with pytest.raises(GraphError, match="position=True"):
        from_networkx(g)
    g = _graph("N0/2 Ix Iy")
    g.edges["Ix", "N0", 1]["kind"] = "sideways"
    with pytest.raises(GraphError, match="kind='sideways'"):
        from_networkx(g)


def test_positions_that_form_no_genome() -> None:
    g = _graph("N0/2 N1/1 Ix Iy")
    # N1 at 1, its input x at 2, then y at 3: x after y cannot be inside N1's sub-genome.
    g.edges["Ix", "N1", 2]["position"] = 5
    with pytest.raises(GraphError, match="positions do not form a genome"):
        from_networkx(g)
    g = _graph("N0/2 Ix Iy")
    g.edges["Iy", "N0", 2]["position"] = 1
    with pytest.raises(GraphError, match="position=1, already used"):
        from_networkx(g)


def test_edges_that_are_no_genes() -> None:
    g = _graph("N0/2 Ix Iy")
    g.add_edge("N0", "Ix", key=7, weight=1.0, position=7, kind="link")
    with pytest.raises(GraphError, match="must end at a neuron"):
        from_networkx(g)
    g = _graph("N0/2 Ix Iy")
    g.add_edge("Ix", "N0", key=7, weight=1.0, position=7, kind="forward")
    with pytest.raises(GraphError, match="a jumper reads a neuron"):
        from_networkx(g)
    g = _graph("N0/2 B Iy")
    g.add_edge("B@1", "N0", key=7, weight=1.0, position=7, kind="link")
    with pytest.raises(GraphError, match="feeds 2 neurons"):
        from_networkx(g)


def test_outputs_must_be_consistent() -> None:
    g = _graph("N0/1 N1/1 Ix")
    g.nodes["N1"]["output"] = 1
    with pytest.raises(GraphError, match="is output 1 but has a link edge"):
        from_networkx(g)
    g = _graph("N0/1 Ix N1/1 Iy")
    g.nodes["N1"]["output"] = None
    with pytest.raises(GraphError, match="feeds no neuron and is no output"):
        from_networkx(g)
    g = _graph("N0/1 Ix N1/1 Iy")
    g.nodes["N1"]["output"] = 5
    with pytest.raises(GraphError, match=r"output indices \[0, 5\]"):
        from_networkx(g)
    g = _graph("N0/1 Ix")
    g.add_node("N9", kind="neuron", id=9, output=None)
    with pytest.raises(GraphError, match="feeds no neuron"):
        from_networkx(g)
    g = _graph("N0/1 Ix")
    g.add_node("N9", kind="neuron", id=9, output=1, weight=1.0)
    with pytest.raises(GraphError, match="has no incoming edges"):
        from_networkx(g)


def test_built_genome_is_validated() -> None:
    # A forward jumper into a neuron from a shallower one could close a loop: the validator
    # says so with its code.
    g = _graph("N0/2 N1/2 Ix Ix Iy")
    g.remove_edge("Ix", "N1", 3)
    g.add_edge("N0", "N1", key=3, weight=1.0, position=3, kind="forward")
    with pytest.raises(GenomeValidationError, match="forward-depth"):
        from_networkx(g)
    g = _graph("genome g {\n inputs x\n N0/1 Ix\n}")
    g.add_node("Iz", kind="input", name="z")
    g.add_edge("Iz", "N0", key=5, weight=1.0, position=5, kind="link")
    with pytest.raises(GenomeValidationError, match="unknown-input"):
        from_networkx(g)


def test_not_a_graph() -> None:
    with pytest.raises(TypeError, match="directed networkx graph"):
        from_networkx(nx.Graph())  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        from_networkx([])  # type: ignore[arg-type]


def test_graph_built_by_hand() -> None:
    # Any node keys; positions only ordered; headers left out; a DiGraph works too.
    g = nx.DiGraph()
    g.add_node("out", kind="neuron", id=4, output=0, weight=2.0, activation="tanh")
    g.add_node("h", kind="neuron", id=7, output=None)
    g.add_node("x", kind="input", name="x")
    g.add_node("one", kind="bias")
    g.add_edge("h", "out", weight=0.5, position=10, kind="link")
    g.add_edge("x", "h", weight=-1, position=20, kind="link")
    g.add_edge("one", "out", weight=0.25, position=30, kind="link")
    g.add_edge("out", "h", weight=0.1, position=25, kind="recurrent")
    genome = from_networkx(g)
    assert eantlang.dumps([genome]).split() == [
        "N4/2:tanh=2",
        "N7/2=0.5",
        "Ix=-1",
        "JR4=0.1",
        "B=0.25",
    ]


def test_edited_activation_wins() -> None:
    g = _graph("N0/1:relu Ix")
    g.nodes["N0"]["activation"] = "gauss"
    assert from_networkx(g)[0] == Neuron(0, 1, 1.0, "gauss")


def test_long_chain_without_recursion() -> None:
    # Far deeper than Python's recursion limit (1,000): any recursive walk would fail.
    n = 20_000
    genes = [Neuron(i, 1) for i in range(n)] + [Input("x")]
    genome = Genome(tuple(genes))
    g = to_networkx(genome)
    assert g.nodes[f"N{n - 1}"]["depth"] == n - 1
    assert from_networkx(g) == genome
    t = to_tree(genome)
    assert t.number_of_edges() == n


def test_activation_must_be_a_name() -> None:
    g = _graph("N0/1 Ix")
    g.nodes["N0"]["activation"] = 3
    with pytest.raises(GraphError, match="activation=3"):
        from_networkx(g)
    g = _graph("N0/1 Ix")
    g.nodes["N0"]["activation"] = "swish"
    with pytest.raises(GenomeValidationError, match="unknown-activation"):
        from_networkx(g)


def test_headers_must_make_a_genome() -> None:
    g = _graph("N0/1 Ix")
    g.graph["inputs"] = ("x", "x")
    with pytest.raises(GraphError, match="headers are wrong"):
        from_networkx(g)
    g = _graph("N0/1 Ix")
    g.graph["outputs"] = 2
    with pytest.raises(GenomeValidationError, match="outputs"):
        from_networkx(g)
