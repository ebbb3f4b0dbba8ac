"""The C and Python exports give the interpreter's outputs bit for bit: the shipped genomes,
the paper's figures, evolved champions, every activation over its whole range, and genomes
drawn by Hypothesis (every gene kind, forward and recurrent jumpers), over 1,000 steps of
random inputs; the C compiled by ``cc -std=c99 -O2 -Wall -Wextra -Werror -pedantic`` and
run with a small main, the Python run by a clean interpreter (``-I -S``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from export_harness import (
    CC,
    interpreter,
    largest_relative,
    random_inputs,
    run_c,
    run_python,
    same_bits,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eantlang
from eantlang import Genome, evaluate_reference
from eantlang.evaluation import fpmath
from eantlang.testing.strategies import genomes

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent

needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc)")


def shipped() -> list[Genome]:
    """The examples (the paper's figures 2, 5 and 6 among them), the tutorial's valid
    genomes, an evolved crawler champion and the largest 15 of each file of the benchmark's
    double-pole champions."""
    files = sorted((ROOT / "examples").glob("*.eant"))
    files += [ROOT / "docs" / "tutorial" / f for f in ("first.eant", "gait.eant", "messy.eant")]
    files.append(HERE / "crawler_champion.eant")
    out = []
    for f in files:
        out += [g for g in eantlang.load(f) if g.is_valid]
    for f in sorted((ROOT / "bench" / "results").glob("*.champions.eant")):
        out += sorted(eantlang.load(f), key=len, reverse=True)[:15]
    return out


SHIPPED = shipped()


def test_the_shipped_set_covers_what_it_claims():
    names = {g.name for g in SHIPPED}
    assert {"fig5", "fig6_before", "fig6_after", "xor", "dpole_nv_champion", "best"} <= names
    assert len(SHIPPED) > 20
    # Recurrent jumpers, forward jumpers and several activations occur.
    kinds = {type(gene).__name__ for g in SHIPPED for gene in g.genes}
    assert {"RecurrentJumper", "ForwardJumper", "Bias", "Neuron", "Input"} <= kinds


@needs_cc
def test_shipped_genomes_c_bit_for_bit(tmp_path):
    runs = [random_inputs(len(g.inputs), 1000, seed) for seed, g in enumerate(SHIPPED)]
    outs = run_c(SHIPPED, runs, tmp_path / "c")
    for g, xs, out in zip(SHIPPED, runs, outs, strict=True):
        ref = interpreter(g, xs)
        assert same_bits(out, ref), (g.name, largest_relative(out, ref))
        assert same_bits(out[:50], evaluate_reference(g, xs[:50])), g.name


def test_shipped_genomes_python_bit_for_bit(tmp_path):
    for seed, g in enumerate(SHIPPED):
        xs = random_inputs(len(g.inputs), 1000, seed)
        out = run_python(g, xs, tmp_path / f"py{seed}")
        ref = interpreter(g, xs)
        assert same_bits(out, ref), (g.name, largest_relative(out, ref))


# One output per activation, each reading the input x alone: the exported activations
# against fpmath's over the whole range of doubles.
ACTIVATIONS = eantlang.parse(
    "genome acts {\n  inputs x\n"
    "  N0/1 Ix N1/1:sigmoid Ix N2/1:tanh Ix N3/1:relu Ix N4/1:gauss Ix\n}\n"
)


def activation_arguments() -> np.ndarray:
    """Arguments that reach every branch of fpmath: tiny, subnormal, around the reduction
    thresholds, the overflow and underflow bounds, up to the largest doubles; NaN, ±inf, ±0."""
    rng = np.random.default_rng(7)
    mags = 10.0 ** rng.uniform(-320, 308, 40_000)
    around = rng.uniform(-60, 60, 40_000)
    small = rng.normal(0, 1, 20_000)
    edges = [
        0.0, -0.0, 5e-324, -5e-324, 1e-300, 0.34657359027997264 / 2, 0.17328679513998632,
        11.0, 22.0, -22.0, 26.6, 27.3, fpmath._EXP_MAX, -fpmath._EXP_MIN, 709.0, 745.0,
        745.1332191019412, 744.44, 1e308, -1e308, np.inf, -np.inf, np.nan,
    ]  # fmt: skip
    near = []
    for e in edges:
        if np.isfinite(e):
            near += list(np.nextafter(e, [-np.inf, np.inf]))
    xs = np.concatenate([mags, -mags, around, small, edges, near, [-x for x in edges]])
    return xs.reshape(-1, 1)


@needs_cc
def test_activations_c_bit_for_bit_over_the_whole_range(tmp_path):
    xs = activation_arguments()
    (out,) = run_c([ACTIVATIONS], [xs], tmp_path / "c")
    ref = interpreter(ACTIVATIONS, xs)
    for k in range(5):
        assert same_bits(out[:, k], ref[:, k]), (k, largest_relative(out[:, k], ref[:, k]))


def test_activations_python_bit_for_bit_over_the_whole_range(tmp_path):
    xs = activation_arguments()
    out = run_python(ACTIVATIONS, xs, tmp_path / "py")
    assert same_bits(out, interpreter(ACTIVATIONS, xs))


drawn = st.lists(
    genomes(max_neurons=10, max_depth=4, max_arity=5, max_outputs=3), min_size=8, max_size=8
)


@needs_cc
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gs=drawn, seed=st.integers(0, 2**32 - 1))
def test_drawn_genomes_bit_for_bit(tmp_path_factory, gs, seed):
    directory = tmp_path_factory.mktemp("drawn")
    runs = [
        random_inputs(len(g.inputs), 1000, seed + k, specials=k % 2 == 1) for k, g in enumerate(gs)
    ]
    outs = run_c(gs, runs, directory / "c")
    for k, (g, xs, out) in enumerate(zip(gs, runs, outs, strict=True)):
        ref = interpreter(g, xs)
        assert same_bits(out, ref), (str(g), largest_relative(out, ref))
        assert same_bits(out[:20], evaluate_reference(g, xs[:20])), str(g)
        if k < 3:  # a clean interpreter per genome costs more than the C program
            assert same_bits(run_python(g, xs, directory / f"py{k}"), ref), str(g)


@needs_cc
@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gs=drawn, seed=st.integers(0, 2**32 - 1))
def test_drawn_genomes_split_into_parts_bit_for_bit(tmp_path_factory, gs, seed):
    # Parts of at most 3 terms: the large genomes' path (static functions over a stack
    # array of registers) on small genomes of every kind, with and without inputs or state.
    import eantlang.export.c as c_export

    directory = tmp_path_factory.mktemp("parts")
    before = c_export.PART_TERMS
    c_export.PART_TERMS = 3
    try:
        gs = [*gs, eantlang.parse("N0/2:tanh B=0.5 N1/1:sigmoid B=-1\nN2/2 B=3 B")]
        runs = [random_inputs(len(g.inputs), 200, seed + k) for k, g in enumerate(gs)]
        outs = run_c(gs, runs, directory / "c")
    finally:
        c_export.PART_TERMS = before
    for g, xs, out in zip(gs, runs, outs, strict=True):
        assert same_bits(out, interpreter(g, xs)), str(g)
