"""The crawler's plateau: which structural operation turns a stalled controller into a gait.

    .venv/bin/python bench/plateau.py                  # seeds 1000-1149, 400 samples each

Runs the engine with the five structural operations drawn uniformly and no restarts (the
crawler's defaults before its operation weights and restarts) for 700 trials on each seed and
keeps the best controllers of the runs still stalled there (best fitness < 0.5 cm/step: one
stroke of the arm).  On each, one operation is applied at a random output neuron and ``--samples``
weight vectors are drawn around it: the old weights with N(0, s_old²) noise, the genes the
operation added with N(0, s_new²) (the output neurons' own weights kept).  Printed: the
fraction of trials above 0.6 cm/step and above 1.0 cm/step (a gait), per operation and
pair of scales, and for the weights perturbed without any operation.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.operators import OPERATIONS, IdSource, apply_operation
from eantlang.tasks.registry import make_task

UNIFORM = {op: 1.0 for op in OPERATIONS}
SCALES = ((0.0, 1.0), (0.0, 4.0), (1.0, 1.0), (1.0, 4.0), (2.0, 2.0))


def stalled(task, seeds, budget):
    config = EvolutionConfig(budget=budget, operation_weights=UNIFORM, stagnation_trials=0)
    out = []
    for seed in seeds:
        r = evolve(task, config, seed=seed)
        if not r.solved and r.best_fitness < 0.5:
            out.append(r.best)
    return out


def added(old, new) -> np.ndarray:
    """Mask of the genes of ``new`` that ``old`` lacks (operations only insert genes)."""
    mask = np.ones(len(new), dtype=bool)
    j = 0
    for k, gene in enumerate(new.genes):
        if j < len(old) and gene == old.genes[j]:
            mask[k] = False
            j += 1
    return mask


def escape(task, genomes, op, s_old, s_new, samples, rng):
    above06 = above1 = total = 0
    for g in genomes:
        if op is None:
            g2, new = g, np.zeros(len(g), dtype=bool)
        else:
            outputs = list(g.structure.outputs)
            ids = IdSource()
            ids.observe(g)
            g2 = apply_operation(
                g, outputs[rng.integers(len(outputs))], op, rng, ids, init_scale=8.0
            )
            if g2 is None:
                continue
            new = added(g, g2)
        scale = np.where(new, s_new, s_old)
        w = g2.weights[None, :] + rng.normal(0.0, 1.0, (samples, len(g2))) * scale
        outs = list(g2.structure.outputs)
        w[:, outs] = g2.weights[outs]
        f = task.evaluate(g2, w, 0).fitness
        above06 += int((f > 0.6).sum())
        above1 += int((f > 1.0).sum())
        total += samples
    return above06 / max(total, 1), above1 / max(total, 1)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default="1000-1149", metavar="A-B")
    p.add_argument("--budget", type=int, default=700)
    p.add_argument("--samples", type=int, default=400)
    args = p.parse_args(argv)
    a, _, b = args.seeds.partition("-")
    task = make_task("crawler")
    genomes = stalled(task, range(int(a), int(b or a) + 1), args.budget)
    print(f"{len(genomes)} stalled controllers (seeds {args.seeds}, {args.budget} trials)")
    rng = np.random.default_rng(0)
    print(f"{'operation':16} {'s_old':>5} {'s_new':>5} {'P(f>0.6)':>9} {'P(f>1)':>9}  (per 1,000)")
    for s_old in (1.0, 2.0, 4.0):
        p06, p1 = escape(task, genomes, None, s_old, 0.0, args.samples, rng)
        print(f"{'(weights only)':16} {s_old:5.1f} {'-':>5} {1000 * p06:9.2f} {1000 * p1:9.2f}")
    for op in ("add-recurrent", "add-subnetwork", "add-bias", "add-forward"):
        for s_old, s_new in SCALES:
            p06, p1 = escape(task, genomes, op, s_old, s_new, args.samples, rng)
            print(f"{op:16} {s_old:5.1f} {s_new:5.1f} {1000 * p06:9.2f} {1000 * p1:9.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
