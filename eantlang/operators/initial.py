"""Initial structures: the minimal network and the grow/full methods (thesis §5.3.3).

EANT starts from structures given by the domain expert; the experiments of the thesis and
of the seed paper (figure 9a) start from the *minimal* network: one output neuron per
output, each connected to every input.  The thesis also names the *grow* and *full*
methods of genetic programming, bounded by a maximum depth; since a neuron reading the same
input twice only splits one weight in two, repeated inputs of one neuron are edited out.

Weights: output neurons keep their own weight 1.0 (it only scales the output, which the
weights of its inputs already do); every other gene gets ``N(0, weight_scale)`` when an
RNG is given.  :func:`minimal` without an RNG sets every weight to 1.0 (a deterministic
network, e.g. for tests or as a template for :meth:`Genome.with_weights`).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from ..evaluation import fpmath_arrays
from ..model import ACTIVATIONS, Gene, Genome, Input, Neuron
from .errors import OperatorError
from .ids import IdSource

__all__ = ["full", "grow", "minimal"]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def minimal(
    inputs: Sequence[str],
    outputs: int,
    *,
    ids: IdSource,
    activation: str = "linear",
    rng: np.random.Generator | None = None,
    weight_scale: float = 1.0,
) -> Genome:
    """The minimal network of figure 9(a): ``outputs`` neurons, each reading every input.

    The genome declares ``inputs`` and ``outputs`` in its headers and ``activation`` as its
    default.  Input weights are ``N(0, weight_scale)`` when ``rng`` is given, else 1.0;
    output neurons have weight 1.0.  Neuron ids come from ``ids``, output 0 first.
    """
    names = _check_common("minimal", inputs, outputs, ids, activation, weight_scale)
    if rng is not None and not isinstance(rng, np.random.Generator):
        raise TypeError(f"minimal: expected a numpy.random.Generator but got rng={rng!r:.60}")
    n = len(names)
    if rng is None:
        w = np.ones((outputs, n))
    else:
        w = fpmath_arrays.normal(rng, 0.0, weight_scale, (outputs, n))
    genes: list[Gene] = []
    for k in range(outputs):
        genes.append(Neuron(ids.fresh(), n, 1.0))
        genes.extend(Input(name, float(w[k, j])) for j, name in enumerate(names))
    return Genome(tuple(genes), names, None, activation, outputs)


def grow(
    inputs: Sequence[str],
    outputs: int,
    max_depth: int,
    rng: np.random.Generator,
    *,
    ids: IdSource,
    activation: str = "linear",
    max_arity: int | None = None,
    p_neuron: float = 0.5,
    weight_scale: float = 1.0,
) -> Genome:
    """A random network by the *grow* method of genetic programming.

    Every neuron gets between 1 and ``max_arity`` (default: the number of inputs) inputs;
    each input is a new neuron with probability ``p_neuron`` while the neuron lies above
    ``max_depth`` (output neurons have depth 0), else a network input drawn at random.
    Repeated network inputs of one neuron are edited out, so neurons may end with fewer.
    """
    args = (inputs, outputs, max_depth, rng, ids, activation, max_arity, p_neuron, weight_scale)
    return _build("grow", *args, full=False)


def full(
    inputs: Sequence[str],
    outputs: int,
    max_depth: int,
    rng: np.random.Generator,
    *,
    ids: IdSource,
    activation: str = "linear",
    max_arity: int | None = None,
    weight_scale: float = 1.0,
) -> Genome:
    """A random network by the *full* method of genetic programming.

    Every neuron above ``max_depth`` has ``max_arity`` (default: the number of inputs) child
    neurons, so every branch reaches ``max_depth``; the neurons at ``max_depth`` read
    ``max_arity`` network inputs drawn at random, repeated ones edited out.  The network
    has ``outputs * max_arity ** max_depth`` neurons at its deepest level: keep it small.
    """
    args = (inputs, outputs, max_depth, rng, ids, activation, max_arity, 1.0, weight_scale)
    return _build("full", *args, full=True)


def _check_common(
    where: str,
    inputs: Sequence[str],
    outputs: int,
    ids: IdSource,
    activation: str,
    weight_scale: float,
) -> tuple[str, ...]:
    if isinstance(inputs, str):
        raise TypeError(f"{where}: expected a sequence of input names but got inputs={inputs!r}")
    names = tuple(inputs)
    if not names:
        raise OperatorError(f"{where}: a network needs at least one input but got inputs=()")
    for name in names:
        if not isinstance(name, str) or not _NAME.match(name):
            raise OperatorError(
                f"{where}: input names must match [A-Za-z_][A-Za-z0-9_]* but got {name!r}"
            )
    if len(set(names)) != len(names):
        dup = next(x for x in names if names.count(x) > 1)
        raise OperatorError(f"{where}: input {dup!r} is named twice in inputs={names!r}")
    if type(outputs) is not int or outputs < 1:
        raise OperatorError(f"{where}: expected an int >= 1 but got outputs={outputs!r}")
    if not isinstance(ids, IdSource):
        raise TypeError(f"{where}: expected an IdSource but got ids={ids!r:.60}")
    if activation not in ACTIVATIONS:
        raise OperatorError(
            f"{where}: unknown activation {activation!r}; expected one of " + ", ".join(ACTIVATIONS)
        )
    if not (isinstance(weight_scale, (int, float)) and 0 <= weight_scale < float("inf")):
        raise OperatorError(
            f"{where}: expected a finite float >= 0 but got weight_scale={weight_scale!r}"
        )
    return names


def _build(
    where: str,
    inputs: Sequence[str],
    outputs: int,
    max_depth: int,
    rng: np.random.Generator,
    ids: IdSource,
    activation: str,
    max_arity: int | None,
    p_neuron: float,
    weight_scale: float,
    *,
    full: bool,
) -> Genome:
    names = _check_common(where, inputs, outputs, ids, activation, weight_scale)
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"{where}: expected a numpy.random.Generator but got rng={rng!r:.60}")
    if type(max_depth) is not int or max_depth < 0:
        raise OperatorError(f"{where}: expected an int >= 0 but got max_depth={max_depth!r}")
    arity = len(names) if max_arity is None else max_arity
    if type(arity) is not int or arity < 1:
        raise OperatorError(f"{where}: expected an int >= 1 but got max_arity={max_arity!r}")
    if not (isinstance(p_neuron, (int, float)) and 0.0 <= p_neuron <= 1.0):
        raise OperatorError(f"{where}: expected a float in [0, 1] but got p_neuron={p_neuron!r}")

    # The tree, breadth first: node k is [depth, children]; a child is a node index (int)
    # or an input name (str).  Built with a work list, linearised with a stack below.
    nodes: list[list] = [[0, []] for _ in range(outputs)]
    k = 0
    while k < len(nodes):
        depth, children = nodes[k]
        can_grow = depth < max_depth
        n = arity if full else int(rng.integers(1, arity + 1))
        seen: set[str] = set()
        for _ in range(n):
            if can_grow and (full or rng.random() < p_neuron):
                children.append(len(nodes))
                nodes.append([depth + 1, []])
            else:
                name = names[int(rng.integers(len(names)))]
                if name not in seen:  # repeated inputs of one neuron are edited out
                    seen.add(name)
                    children.append(name)
        k += 1

    n_genes = len(nodes) + sum(type(c) is str for _, ch in nodes for c in ch)
    w = fpmath_arrays.normal(rng, 0.0, weight_scale, n_genes)
    genes: list[Gene] = []
    stack: list[int | str] = list(reversed(range(outputs)))
    while stack:
        item = stack.pop()
        weight = float(w[len(genes)])
        if isinstance(item, str):
            genes.append(Input(item, weight))
            continue
        children = nodes[item][1]
        # Output neurons (nodes 0..outputs-1) keep weight 1.0: see the module docstring.
        genes.append(Neuron(ids.fresh(), len(children), 1.0 if item < outputs else weight))
        stack.extend(reversed(children))
    return Genome(tuple(genes), names, None, activation, outputs)
