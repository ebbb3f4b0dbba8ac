"""Large genomes export in seconds and compile: the C step split into static functions of
at most PART_TERMS terms, the Python step into statements of a few dozen terms; each still
gives the interpreter's bits.  10^4 genes (and a chain 5,000 neurons deep) in the fast
suite, 10^5 genes (and a chain 50,000 deep) in the slow one."""

from __future__ import annotations

import re

import numpy as np
import pytest
from big_genomes import big_genome, deep_chain
from export_harness import CC, interpreter, random_inputs, run_c, run_python, same_bits

from eantlang.export import to_c
from eantlang.export.c import PART_TERMS
from eantlang.export.common import Schedule

needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc)")


def part_terms(source: str, name: str) -> list[int]:
    """The number of terms each static function ``name_partK`` of the C source sums."""
    counts = []
    for body in source.split(f"static void {name}_part")[1:]:
        body = body.split("\n}\n", 1)[0]
        n = 0
        for m in re.finditer(r"^    (v\[\d+\]) = (.*);$", body, flags=re.M):
            target, rhs = m.groups()
            if "(" in rhs or "?" in rhs:
                continue  # an activation
            terms = rhs.split(" + ")
            n += len(terms) - (terms[0] == target)  # a continued sum reads its own register
        counts.append(n)
    return counts


def check_c_shape(genome) -> None:
    """The C step is split into static functions of at most PART_TERMS terms (a neuron of
    more terms alone in its own) that together sum every term once."""
    _, source = to_c(genome, "big")
    sched = Schedule.of(genome)
    counts = part_terms(source, "big")
    widest = max(len(n.terms) for n in sched.neurons)
    assert sum(counts) == sum(len(n.terms) for n in sched.neurons)
    assert len(counts) > 1 and max(counts) <= max(PART_TERMS, widest)
    assert "malloc" not in source and "static double" not in source.split("_reset(")[1]


def check_bits(genome, tmp_path, steps: int, python: bool = True) -> None:
    xs = random_inputs(len(genome.inputs), steps, 3)
    ref = interpreter(genome, xs)
    if CC is not None:
        (out,) = run_c([genome], [xs], tmp_path / "c")
        assert same_bits(out, ref)
    if python:
        assert same_bits(run_python(genome, xs, tmp_path / "py"), ref)


def test_ten_thousand_genes(tmp_path):
    g = big_genome(10_000, seed=1)
    assert 10_000 <= len(g) < 11_000
    assert len(Schedule.of(g).recurrent) > 100  # many recurrent sources: a large state
    check_c_shape(g)
    check_bits(g, tmp_path, 100)


def test_chain_five_thousand_deep(tmp_path):
    g = deep_chain(5_000)
    check_c_shape(g)
    check_bits(g, tmp_path, 20)


@pytest.mark.slow
def test_hundred_thousand_genes(tmp_path):
    g = big_genome(100_000, seed=1)
    assert len(g) > 90_000
    check_c_shape(g)
    check_bits(g, tmp_path, 20)


@pytest.mark.slow
def test_chain_fifty_thousand_deep(tmp_path):
    g = deep_chain(50_000)
    assert len(g) == 100_002
    check_bits(g, tmp_path, 5)


def test_a_neuron_of_ten_thousand_inputs(tmp_path):
    # One sum longer than a part: it is a part of its own, still summed left to right
    # (x·w alternating in sign, so that any other order would change the bits).
    from eantlang.model import Genome, Input, Neuron

    n = 10_000
    genes = [Neuron(0, n, 1.0, "tanh")]
    genes += [Input("x", (-1.0) ** k * (1 + k / n)) for k in range(n)]
    g = Genome(tuple(genes))
    _, source = to_c(g, "wide")
    assert "static void wide_part" not in source  # one neuron: the step itself computes it
    xs = np.array([[1e300], [1.0], [3.0], [-0.1]])
    ref = interpreter(g, xs)
    if CC is not None:
        (out,) = run_c([g], [xs], tmp_path / "c")
        assert same_bits(out, ref)
    assert same_bits(run_python(g, xs, tmp_path / "py"), ref)
