"""Large random genomes for the export tests: every gene kind, every activation, forward
jumpers that keep the depth rule and recurrent jumpers, built with an explicit stack."""

from __future__ import annotations

import numpy as np

from eantlang.model import ACTIVATIONS, Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper

INPUTS = ("a", "b", "c", "d", "e")


def big_genome(genes: int, seed: int = 0, outputs: int = 3, max_depth: int = 12) -> Genome:
    """A valid genome of about ``genes`` genes (a little more: the open neurons are
    completed with terminals once the budget is spent)."""
    rng = np.random.default_rng(seed)
    out: list = []
    depth_of: list[tuple[int, int]] = []  # (neuron id, depth) of the neurons so far
    stack: list[list[int]] = []  # [depth, inputs still to read] of the open neurons

    def weight() -> float:
        return float(np.round(rng.normal(0.0, 0.6), 6))

    def neuron(depth: int) -> None:
        nid = len(depth_of)
        arity = int(rng.integers(1, 9))
        act = ACTIVATIONS[int(rng.integers(len(ACTIVATIONS)))]
        out.append(Neuron(nid, arity, weight(), act))
        depth_of.append((nid, depth))
        stack.append([depth, arity])

    for k in range(outputs):
        budget = genes * (k + 1) // outputs
        neuron(0)
        while stack:
            top = stack[-1]
            if top[1] == 0:
                stack.pop()
                continue
            top[1] -= 1
            d = top[0] + 1  # the depth of the gene to add
            r = rng.random()
            if len(out) < budget and d <= max_depth and r < 0.5:
                neuron(d)
            elif r < 0.8:
                out.append(Input(INPUTS[int(rng.integers(len(INPUTS)))], weight()))
            elif r < 0.85:
                out.append(Bias(weight()))
            elif r < 0.93:
                deeper = [nid for nid, dd in depth_of[-200:] if dd >= d]
                if deeper:
                    out.append(ForwardJumper(deeper[int(rng.integers(len(deeper)))], weight()))
                else:
                    out.append(Bias(weight()))
            else:
                nid = depth_of[int(rng.integers(len(depth_of)))][0]
                out.append(RecurrentJumper(nid, weight()))
    return Genome(tuple(out), inputs=INPUTS)


def deep_chain(depth: int) -> Genome:
    """A chain of ``depth`` neurons, each the child of the one before, with a forward jumper
    from the deepest to the output and a recurrent one from the output to the deepest."""
    genes: list = [Neuron(0, 3, 0.5, "tanh"), ForwardJumper(depth - 1, 0.25)]
    for i in range(1, depth - 1):
        genes += [Neuron(i, 2, 0.999, "linear" if i % 3 else "tanh"), Input("a", 0.01)]
    genes += [Neuron(depth - 1, 2, 1.0, "sigmoid"), Input("b", 2.0), RecurrentJumper(0, -1.5)]
    genes.append(Bias(0.1))
    return Genome(tuple(genes), inputs=("a", "b"))
