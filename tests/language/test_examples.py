"""The shipped examples: every file is valid and canonical, and the paper's networks have
the structure the figures show (seed paper, figures 2, 5, 6 and 9(a))."""

from pathlib import Path

import numpy as np
import pytest

import eantlang
from eantlang import Input, Neuron, RecurrentJumper
from eantlang.language.fmt import format_text

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.eant"))


def one(name):
    (genome,) = eantlang.load(Path(__file__).resolve().parents[2] / "examples" / name)
    return genome


def test_the_examples_of_issue_2_exist():
    names = {p.name for p in EXAMPLES}
    assert {"fig5.eant", "fig6_before.eant", "fig6_after.eant", "crawler_initial.eant"} <= names
    assert "xor.eant" in names


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_is_valid_and_canonical(path):
    text = path.read_text(encoding="utf-8")
    genomes = eantlang.loads(text, file=str(path))
    assert genomes
    for genome in genomes:
        assert eantlang.problems(genome) == []
    assert format_text(text) == text


def test_figure_5():
    g = one("fig5.eant")
    assert g.name == "fig5" and g.inputs == ("x", "y") and g.outputs == 1
    assert g.values == (-1, -1, -1, 1, 1, 1, -3, 1, 1, 1, 1)
    assert g.structure.parent == (None, 0, 1, 2, 2, 1, 0, 6, 6, 6, 6)
    assert g.structure.depth == (0, 1, 2, 3, 3, 2, 1, 2, 2, 2, 2)
    assert [x.weight for x in g.genes] == [0.6, 0.8, 0.9, 0.1, 0.4, 0.5, 0.2, 0.3, 0.7, 0.8, 0.2]


def test_figure_5_evaluates_as_the_contract_says():
    from eantlang.evaluation import evaluate_reference

    out = evaluate_reference(one("fig5.eant"), [[1.0, 1.0], [1.0, 1.0]])
    assert out[:, 0] == pytest.approx([0.654, 0.68016], abs=1e-12)


def test_figure_6_mutation():
    before, after = one("fig6_before.eant"), one("fig6_after.eant")
    assert before.genes == one("fig5.eant").genes
    # N1 loses its input Iy=0.5 and gains a self-recurrent jumper with weight 0.
    n1 = before.neuron_index(1)
    assert before.structure.children[n1] == (2, 5) and before.genes[5] == Input("y", 0.5)
    assert after.genes[:5] == before.genes[:5]
    assert after.genes[5] == RecurrentJumper(1, 0.0)
    assert after.genes[6:] == before.genes[6:]
    assert after.structure.children[after.neuron_index(1)] == (2, 5)
    assert before.values == after.values


def test_figure_9a_crawler_initial():
    g = one("crawler_initial.eant")
    assert g.inputs == ("theta1", "theta2", "touch") and g.n_outputs == 2
    for out in g.structure.outputs:
        assert g.genes[out].arity == 3
        kids = [g.genes[k] for k in g.structure.children[out]]
        assert [k.name for k in kids] == ["theta1", "theta2", "touch"]


def test_xor_network():
    g = one("xor.eant")
    assert g.activation == "sigmoid" and g.inputs == ("a", "b")
    assert sum(type(x) is Neuron for x in g.genes) == 3
    from eantlang.evaluation import evaluate_reference

    rows = [[0, 0], [0, 1], [1, 0], [1, 1]]
    out = np.array([evaluate_reference(g, [r])[0, 0] for r in rows])
    assert (out > 0.5).tolist() == [False, True, True, False]
