"""Evaluation speed of the interpreter, against neat-python's FeedForwardNetwork.

Run: ``.venv/bin/python bench/interpret.py [--repeat N] [--quick]``.

Everything is measured in one run, on the same machine state:

1. ``single step``: :meth:`eantlang.Network.step` on one input row against
   ``neat.nn.FeedForwardNetwork.activate`` on a network of the same connections: layered,
   fully connected networks of about 4, 44, 270 and 2,000 connections, sigmoid neurons,
   one bias per neuron on both sides (EANT: a bias gene; neat: the node's bias).  In the
   linear genome the first output holds the hidden neurons as sub-networks and the other
   outputs read them by forward jumpers (seed paper, section 2), so the connection counts are
   the same.
2. ``batched``: per-row time of one step over B = 1,000 input rows (one network, per-row
   recurrent state) and over P = 1,000 weight vectors of one topology, against neat's time
   for one network (neat has no batched evaluation: its throughput is one row per call).
3. ``per gene``: the time of one single step divided by the genome's length, for random
   genomes of 10^3, 10^4 and 10^5 genes (all gene kinds, arities 1 to 6, jumpers), relative
   to the cost at 10^3.

Times are the minimum over ``--repeat`` runs, after ten warm-up calls (the machine is
shared; CPython specialises the generated code after a few calls).  Targets:
single step at least 3x faster than neat at 44 and 270 connections; per-gene cost at 10^5
within 2x of 10^3.  A further target was batched (B = 1,000 rows) at least 100x
neat's per-network throughput, met with BLAS matrix products that were removed later (they
summed in their own order, against the language's left-to-right sums), so the B column,
like the P = 1,000 weight-vector column, is now reported against the 100x level as a
note.  Exit status 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import gc
import platform
import time
from collections.abc import Callable

import numpy as np
from neat.activations import sigmoid_activation
from neat.aggregations import sum_aggregation
from neat.nn import FeedForwardNetwork

import eantlang
from eantlang import Bias, ForwardJumper, Genome, Input, Network, Neuron, RecurrentJumper

#: (inputs, hidden, outputs) of the layered networks; connections = i*h + h*o.
LAYERS: dict[int, tuple[int, int, int]] = {
    4: (2, 1, 2),
    44: (6, 4, 5),
    270: (10, 15, 8),
    2000: (40, 40, 10),
}


def best_of(repeat: int, number: int, fn: Callable[[], object], *, warmup: int = 0) -> float:
    """Minimum over ``repeat`` runs of the mean time of ``number`` calls, in seconds, after
    ``warmup`` untimed calls."""
    for _ in range(warmup):
        fn()
    best = float("inf")
    for _ in range(repeat):
        gc.collect()
        gc.disable()
        try:
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            best = min(best, (time.perf_counter() - t0) / number)
        finally:
            gc.enable()
    return best


def calls_for(seconds: float, fn: Callable[[], object], warmup: int = 10) -> int:
    """How many calls of ``fn`` take about ``seconds``, after ``warmup`` calls.

    The warm-up lets CPython specialise the generated code (it does so after a few calls of a
    function), as it will have done after the first steps of any trial.
    """
    for _ in range(warmup):
        fn()
    t0 = time.perf_counter()
    fn()
    once = max(time.perf_counter() - t0, 1e-7)
    return max(1, int(seconds / once))


def layered(n_in: int, n_hidden: int, n_out: int, rng: np.random.Generator):
    """The same layered network as a linear genome and as a neat FeedForwardNetwork."""
    w_ih = rng.uniform(-1, 1, (n_hidden, n_in))
    w_ho = rng.uniform(-1, 1, (n_out, n_hidden))
    b_h = rng.uniform(-1, 1, n_hidden)
    b_o = rng.uniform(-1, 1, n_out)
    names = [f"i{k}" for k in range(n_in)]
    hidden_ids = [n_out + j for j in range(n_hidden)]

    genes: list = []
    for o in range(n_out):
        genes.append(Neuron(o, n_hidden + 1, 1.0, "sigmoid"))
        for j in range(n_hidden):
            if o == 0:
                genes.append(Neuron(hidden_ids[j], n_in + 1, float(w_ho[o, j]), "sigmoid"))
                genes += [Input(names[k], float(w_ih[j, k])) for k in range(n_in)]
                genes.append(Bias(float(b_h[j])))
            else:
                genes.append(ForwardJumper(hidden_ids[j], float(w_ho[o, j])))
        genes.append(Bias(float(b_o[o])))
    genome = Genome(tuple(genes), inputs=tuple(names))

    inputs = [-(k + 1) for k in range(n_in)]
    evals = []
    for j in range(n_hidden):
        links = [(inputs[k], float(w_ih[j, k])) for k in range(n_in)]
        evals.append((hidden_ids[j], sigmoid_activation, sum_aggregation, b_h[j], 1.0, links))
    for o in range(n_out):
        links = [(hidden_ids[j], float(w_ho[o, j])) for j in range(n_hidden)]
        evals.append((o, sigmoid_activation, sum_aggregation, b_o[o], 1.0, links))
    neat_net = FeedForwardNetwork(inputs, list(range(n_out)), evals)
    return genome, neat_net


def random_genome(n_genes: int, rng: np.random.Generator, n_inputs: int = 5) -> Genome:
    """A valid random genome of exactly ``n_genes`` genes, built without recursion."""
    names = tuple(f"x{k}" for k in range(n_inputs))
    acts = ("sigmoid", "tanh", "linear", "relu", "gauss")
    genes: list = []
    slots: list[list[int]] = []  # [depth, inputs still to read] of the open neurons
    owed = 0
    by_depth: list[list[int]] = []
    next_id = 0
    while len(genes) < n_genes:
        rest = n_genes - len(genes) - 1
        max_arity = min(6, rest - max(owed - 1, 0))
        want = not slots or (len(slots) < 10 and rng.random() < 0.3)
        if slots and owed == 1 and rest == 1:
            want, max_arity = True, 1
        if want and max_arity >= 1:
            arity = int(rng.integers(1, max_arity + 1))
            depth = len(slots)
            while len(by_depth) <= depth:
                by_depth.append([])
            by_depth[depth].append(next_id)
            act = acts[int(rng.integers(len(acts)))]
            genes.append(Neuron(next_id, arity, float(rng.uniform(-1, 1)), act))
            next_id += 1
            if slots:
                slots[-1][1] -= 1
                owed -= 1
            slots.append([depth, arity])
            owed += arity
            continue
        w = float(rng.uniform(-1, 1))
        r = rng.random()
        deeper = [i for d in by_depth[len(slots) :] for i in d][-50:] if r < 0.85 else []
        if r < 0.55:
            genes.append(Input(names[int(rng.integers(n_inputs))], w))
        elif r < 0.7:
            genes.append(Bias(w))
        elif r < 0.85 and deeper:
            genes.append(ForwardJumper(deeper[int(rng.integers(len(deeper)))], w))
        else:
            genes.append(RecurrentJumper(int(rng.integers(next_id)), w))
        slots[-1][1] -= 1
        owed -= 1
        while slots and slots[-1][1] == 0:
            slots.pop()
    return Genome(tuple(genes), inputs=names)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print the tables; exit 1 when a target is missed."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="runs per measurement (min is kept)")
    ap.add_argument("--seconds", type=float, default=0.05, help="length of one run")
    ap.add_argument("--quick", action="store_true", help="fewer repeats, for a smoke test")
    args = ap.parse_args(argv)
    repeat = 2 if args.quick else args.repeat
    seconds = 0.01 if args.quick else args.seconds
    rng = np.random.default_rng(2024)
    missed: list[str] = []
    notes: list[str] = []  # below a target's level, where no target is set

    def timed(fn: Callable[[], object]) -> float:
        return best_of(repeat, calls_for(seconds, fn), fn)

    print(
        f"eantlang {eantlang.__version__}, numpy {np.__version__}, "
        f"Python {platform.python_version()}, {platform.machine()}"
    )
    print("\n1. single step: Network.step(x) vs neat FeedForwardNetwork.activate(x)")
    print(f"{'connections':>11} {'genes':>6} {'neat us':>9} {'eant us':>9} {'neat/eant':>10}")
    neat_times: dict[int, float] = {}
    nets: dict[int, tuple[Genome, Network]] = {}
    for conns, (ni, nh, no) in LAYERS.items():
        genome, neat_net = layered(ni, nh, no, rng)
        net = Network(genome)
        x = rng.uniform(0, 1, ni)
        xl = x.tolist()
        # The same values on both sides (neat's sigmoid is 1/(1+e^-5z), so compare shapes only).
        assert len(neat_net.activate(xl)) == len(net.step(x)) == no
        t_neat = timed(lambda n=neat_net, v=xl: n.activate(v))
        t_eant = timed(lambda n=net, v=x: n.step(v))
        neat_times[conns] = t_neat
        nets[conns] = (genome, net)
        ratio = t_neat / t_eant
        print(
            f"{conns:>11} {len(genome):>6} {t_neat * 1e6:>9.2f} {t_eant * 1e6:>9.2f} {ratio:>9.1f}x"
        )
        if conns in (44, 270) and ratio < 3:
            missed.append(f"single step at {conns} connections: {ratio:.1f}x < 3x")

    print("\n2. batched: per-row time of one step, B = P = 1,000 rows, vs one neat activate")
    print(
        f"{'connections':>11} {'neat us/row':>12} {'B=1000 us/row':>14} {'neat/B':>8} "
        f"{'P=1000 us/row':>14} {'neat/P':>8}"
    )
    rows = 1000
    for conns, (genome, _) in nets.items():
        ni = len(genome.inputs)
        xb = rng.uniform(0, 1, (rows, ni))
        batch = Network(genome)
        t_b = timed(lambda n=batch, v=xb: n.step(v)) / rows
        w = genome.weights[None, :] + rng.normal(0, 0.1, (rows, len(genome)))
        pop = Network(genome, weights=w)
        t_p = timed(lambda n=pop, v=xb: n.step(v)) / rows
        r_b, r_p = neat_times[conns] / t_b, neat_times[conns] / t_p
        print(
            f"{conns:>11} {neat_times[conns] * 1e6:>12.2f} {t_b * 1e6:>14.3f} {r_b:>7.0f}x "
            f"{t_p * 1e6:>14.3f} {r_p:>7.0f}x"
        )
        if r_b < 100:
            notes.append(f"batched B=1000 at {conns} connections: {r_b:.0f}x (below 100x)")
        if r_p < 100:
            notes.append(f"population P=1000 at {conns} connections: {r_p:.0f}x (below 100x)")

    print("\n3. per-gene cost of one single step, random genomes")
    print(
        f"{'genes':>7} {'depth':>6} {'build ms':>9} {'step us':>10} {'ns/gene':>8} {'vs 10^3':>8}"
    )
    base = None
    for n in (1_000, 10_000, 100_000):
        genome = random_genome(n, rng)
        t0 = time.perf_counter()
        net = Network(genome)
        x = rng.uniform(-1, 1, len(genome.inputs))
        net.step(x)  # the first step compiles the straight-line code
        build = time.perf_counter() - t0
        t = timed(lambda n=net, v=x: n.step(v))
        per_gene = t / n
        base = per_gene if base is None else base
        s = genome.structure
        depth = max(s.depth[i] for i in s.neurons.values())
        print(
            f"{n:>7} {depth:>6} {build * 1e3:>9.1f} {t * 1e6:>10.1f} {per_gene * 1e9:>8.1f} "
            f"{per_gene / base:>7.2f}x"
        )
        if n == 100_000 and per_gene / base > 2:
            missed.append(f"per-gene cost at 10^5: {per_gene / base:.2f}x the cost at 10^3 > 2x")

    print("\n4. the crawler's hot path: fig. 9(a) controller, P weight vectors, one step")
    (crawler,) = eantlang.load("examples/crawler_initial.eant")
    print(f"{'P':>5} {'step us':>9} {'us/row':>8}")
    for p in (1, 10, 50, 100):
        w = crawler.weights[None, :] + rng.normal(0, 0.1, (p, len(crawler)))
        pop = Network(crawler, weights=w)
        xp = rng.uniform(0, 1, (p, 3))
        t = timed(lambda n=pop, v=xp: n.step(v))
        print(f"{p:>5} {t * 1e6:>9.1f} {t / p * 1e6:>8.2f}")

    print()
    if notes:
        print("not targets, for the record:\n  " + "\n  ".join(notes))
    if missed:
        print("targets missed:\n  " + "\n  ".join(missed))
        return 1
    print("all targets met")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
