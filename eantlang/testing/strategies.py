"""Hypothesis strategies for eantlang: valid genomes, their texts and their inputs.

Public API for users who property-test their own operators, tasks or tools::

    from hypothesis import given
    from eantlang.testing.strategies import genomes

    @given(genomes(max_neurons=6))
    def test_my_operator_keeps_genomes_valid(genome):
        assert eantlang.problems(my_operator(genome)) == []

Every genome drawn is valid (``eantlang.problems(g) == []``): it uses every gene kind of
the language (neurons with their own activations, inputs, bias genes, forward jumpers
that respect the depth rule, recurrent jumpers), one or several outputs, declared or
undeclared ``inputs``/``outputs`` headers.  The tree is built and linearised with explicit
work lists, as the rest of eantlang, and shrinks towards small genomes with few jumpers.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

try:
    from hypothesis import strategies as st
except ImportError as exc:  # pragma: no cover - hypothesis is a test extra
    raise ImportError(
        "eantlang.testing.strategies needs hypothesis: pip install 'eantlang[hypothesis]'"
    ) from exc

from ..language.printer import dumps
from ..model import (
    ACTIVATIONS,
    Bias,
    ForwardJumper,
    Gene,
    Genome,
    Input,
    Neuron,
    RecurrentJumper,
)

__all__ = ["genome_texts", "genomes", "input_names", "input_sequences", "names", "weights"]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_COMMON = ("x", "y", "z", "a", "b", "theta1", "theta2", "touch", "in_0", "_h")


def names() -> st.SearchStrategy[str]:
    """Names of the language (``[A-Za-z_][A-Za-z0-9_]*``), favouring short, common ones."""
    return st.sampled_from(_COMMON) | st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,7}", fullmatch=True)


def input_names(min_size: int = 1, max_size: int = 4) -> st.SearchStrategy[tuple[str, ...]]:
    """Tuples of distinct input names."""
    _check_bounds("input_names", min_size=min_size, max_size=max_size, low=0)
    return st.lists(names(), min_size=min_size, max_size=max_size, unique=True).map(tuple)


def weights(*, bound: float = 5.0) -> st.SearchStrategy[float]:
    """Finite weights in ``[-bound, bound]``, with 0, 1 and -1 drawn often."""
    if not (isinstance(bound, (int, float)) and np.isfinite(bound) and bound > 0):
        raise ValueError(f"weights: expected a finite bound > 0 but got bound={bound!r}")
    return st.sampled_from((1.0, 0.0, -1.0, 0.5)) | st.floats(
        -float(bound), float(bound), allow_nan=False, allow_infinity=False
    )


def _check_bounds(where: str, *, low: int = 1, **bounds: object) -> None:
    for key, value in bounds.items():
        if type(value) is not int or value < low:
            raise ValueError(f"{where}: expected an int >= {low} but got {key}={value!r}")


def genomes(
    *,
    inputs: Sequence[str] | st.SearchStrategy[tuple[str, ...]] | None = None,
    min_outputs: int = 1,
    max_outputs: int = 3,
    max_neurons: int = 8,
    max_depth: int = 4,
    max_arity: int = 4,
    jumpers: bool = True,
    bias: bool = True,
    activations: bool = True,
    declared: bool | None = None,
    weight: st.SearchStrategy[float] | None = None,
) -> st.SearchStrategy[Genome]:
    """Valid genomes.

    - ``inputs``: fixed input names, a strategy of name tuples, or None for drawn names.
    - ``min_outputs``/``max_outputs``: the number of output neurons.
    - ``max_neurons``: neurons in all (at least the outputs); ``max_depth``: deepest neuron
      depth (0 = outputs only); ``max_arity``: inputs per neuron.
    - ``jumpers``, ``bias``: whether forward/recurrent jumpers and bias genes may appear;
      ``activations``: whether neurons name their own activation and the default varies.
    - ``declared``: True for genomes with ``inputs``/``outputs`` headers (and possibly
      unused declared inputs), False for none, None for both.
    - ``weight``: a strategy of gene weights (default :func:`weights`).
    """
    _check_bounds("genomes", min_outputs=min_outputs, max_outputs=max_outputs)
    _check_bounds("genomes", max_neurons=max_neurons, max_arity=max_arity)
    _check_bounds("genomes", max_depth=max_depth, low=0)
    if max_outputs < min_outputs:
        raise ValueError(
            f"genomes: max_outputs={max_outputs!r} is below min_outputs={min_outputs!r}"
        )
    if max_neurons < min_outputs:
        raise ValueError(
            f"genomes: max_neurons={max_neurons!r} is below min_outputs={min_outputs!r}"
        )
    if isinstance(inputs, st.SearchStrategy) or inputs is None:
        pool_strategy = inputs if inputs is not None else input_names(1, 4)
    else:
        fixed = tuple(inputs)
        for name in fixed:
            if not isinstance(name, str) or not _NAME.match(name):
                raise ValueError(f"genomes: expected input names but got inputs={inputs!r}")
        if len(set(fixed)) != len(fixed):
            raise ValueError(f"genomes: input names repeat in inputs={inputs!r}")
        pool_strategy = st.just(fixed)
    return _genomes(
        pool_strategy,
        min_outputs,
        max_outputs,
        max_neurons,
        max_depth,
        max_arity,
        jumpers,
        bias,
        activations,
        declared,
        weight if weight is not None else weights(),
    )


@st.composite
def _genomes(
    draw: st.DrawFn,
    pool_strategy: st.SearchStrategy[tuple[str, ...]],
    min_outputs: int,
    max_outputs: int,
    max_neurons: int,
    max_depth: int,
    max_arity: int,
    jumpers: bool,
    bias: bool,
    activations: bool,
    declared: bool | None,
    w: st.SearchStrategy[float],
) -> Genome:
    pool = tuple(draw(pool_strategy))

    n_out = draw(st.integers(min_outputs, min(max_outputs, max_neurons)))
    # Neurons are built breadth first: each entry is [depth, list of input slots].
    # A slot is ("neuron", k), ("input", name), ("bias",), ("forward",) or ("recurrent",).
    neurons: list[list] = [[0, []] for _ in range(n_out)]
    terminal_kinds = ["input"] if pool else []
    if bias or not pool:
        terminal_kinds.append("bias")
    if jumpers:
        terminal_kinds += ["forward", "recurrent"]
    k = 0
    while k < len(neurons):
        depth, slots = neurons[k]
        arity = draw(st.integers(1, max_arity))
        for _ in range(arity):
            can_grow = depth < max_depth and len(neurons) < max_neurons
            kinds = (["neuron"] if can_grow else []) + terminal_kinds
            kind = draw(st.sampled_from(kinds))
            if kind == "neuron":
                slots.append(("neuron", len(neurons)))
                neurons.append([depth + 1, []])
            elif kind == "input":
                slots.append(("input", draw(st.sampled_from(pool))))
            else:
                slots.append((kind,))
        k += 1

    ids = draw(st.permutations(range(len(neurons) + 3)))[: len(neurons)]
    depth_of = [d for d, _ in neurons]
    default = draw(st.sampled_from(ACTIVATIONS)) if activations else "linear"

    def jumper(kind: str, parent: int) -> Gene:
        if kind == "forward":
            deeper = [j for j in range(len(neurons)) if depth_of[j] > depth_of[parent]]
            if deeper:
                return ForwardJumper(ids[draw(st.sampled_from(deeper))], draw(w))
        return RecurrentJumper(ids[draw(st.integers(0, len(neurons) - 1))], draw(w))

    genes: list[Gene] = []
    todo: list[tuple[int, tuple]] = [(-1, ("neuron", j)) for j in reversed(range(n_out))]
    while todo:
        parent, slot = todo.pop()
        kind = slot[0]
        if kind == "neuron":
            j = slot[1]
            act = draw(st.none() | st.sampled_from(ACTIVATIONS)) if activations else None
            genes.append(Neuron(ids[j], len(neurons[j][1]), draw(w), act))
            todo.extend((j, s) for s in reversed(neurons[j][1]))
        elif kind == "input":
            genes.append(Input(slot[1], draw(w)))
        elif kind == "bias":
            genes.append(Bias(draw(w)))
        else:
            genes.append(jumper(kind, parent))

    is_declared = draw(st.booleans()) if declared is None else declared
    header_inputs = None
    outputs = None
    if is_declared:
        used = list(dict.fromkeys(g.name for g in genes if type(g) is Input))
        extra = [n for n in pool if n not in used]
        header_inputs = tuple(draw(st.permutations(used + extra[: draw(st.integers(0, 2))])))
        outputs = n_out if draw(st.booleans()) else None
    name = draw(st.none() | names()) if is_declared or draw(st.booleans()) else None
    return Genome(tuple(genes), header_inputs, name, default, outputs)


def genome_texts(*, max_genomes: int = 3, **genome_options: object) -> st.SearchStrategy[str]:
    """Canonical texts of one or more valid genomes (options as for :func:`genomes`).

    A text of several genomes gives each a distinct name, as files require.
    """
    _check_bounds("genome_texts", max_genomes=max_genomes)
    return _texts(max_genomes, genomes(**genome_options))  # type: ignore[arg-type]


@st.composite
def _texts(draw: st.DrawFn, max_genomes: int, genome: st.SearchStrategy[Genome]) -> str:
    count = draw(st.integers(1, max_genomes))
    items = [draw(genome) for _ in range(count)]
    if count > 1:
        taken = draw(st.lists(names(), min_size=count, max_size=count, unique=True))
        items = [g.replace(name=n) for g, n in zip(items, taken, strict=True)]
    return dumps(items)


def input_sequences(
    genome: Genome, *, min_steps: int = 1, max_steps: int = 5, bound: float = 3.0
) -> st.SearchStrategy[np.ndarray]:
    """Sequences of input rows for ``genome``: float64 arrays of shape (T, len(inputs))."""
    _check_bounds("input_sequences", min_steps=min_steps, max_steps=max_steps)
    if max_steps < min_steps:
        raise ValueError(
            f"input_sequences: max_steps={max_steps!r} is below min_steps={min_steps!r}"
        )
    if not isinstance(genome, Genome):
        raise TypeError(f"input_sequences: expected a Genome but got genome={genome!r:.60}")
    return _sequences(len(genome.inputs), min_steps, max_steps, bound)


@st.composite
def _sequences(
    draw: st.DrawFn, width: int, min_steps: int, max_steps: int, bound: float
) -> np.ndarray:
    steps = draw(st.integers(min_steps, max_steps))
    values = st.floats(-bound, bound, allow_nan=False, allow_infinity=False)
    flat = draw(st.lists(values, min_size=steps * width, max_size=steps * width))
    return np.asarray(flat, dtype=np.float64).reshape(steps, width)
