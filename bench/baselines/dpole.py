"""The double pole's baselines: CMA-ES on a fixed network (Igel 2003) and neat-python.

Both run on the simulator of :mod:`eantlang.tasks.dpole` with the task's counting
(``docs/dpole.md``, "The simulator"): every network evaluated is one evaluation, in the order of
its population; with velocities a run is solved by the first trial that balances 100,000
actions, without velocities by the first generation whose best network by f (the first of
the best) passes the 100,000-action test and scores at least 200 of the 625 starts — the
count is then the evaluations before that generation plus the champion's index + 1 (NEAT's
pop × (gen − 1) + index).  The tests are not evaluations.

- :func:`run_cmaes`: Igel's set-up, only the weights of a fixed fully connected network
  searched by the project's CMA-ES (:class:`eantlang.evolution.strategies.CMAES`, its stop
  criteria on), no structure search.
  With velocities the network has no hidden neuron: one tanh neuron reading the six inputs
  and a bias (7 weights), as Igel's.  Without velocities, a fully connected recurrent
  network of two tanh neurons (the output and one hidden neuron), each reading the three
  inputs, a bias and the previous outputs of both, the output also reading the hidden
  neuron (13 weights).  Start x0 = 0, restarts from N(0, 1) (with a restart window);
  the settings (:data:`CMAES_SETTINGS`) tuned on seeds ≥ 1000.
- :func:`run_neat`: neat-python 2.0 (Stanley & Miikkulainen's NEAT) with the configurations
  ``neat_dpole.cfg`` / ``neat_dpole_nv.cfg``; its networks (``neat.nn.RecurrentNetwork``
  semantics: every node reads the previous step's values) are run by a compiled loop on
  the same physics.  The output is neat's sigmoid, mapped by the contract's
  F = 10·(2o − 1).  neat-python's own count (pop × generations) is converted to the
  contract's: the evaluations before the solving genome plus its index + 1.
"""

from __future__ import annotations

import random
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from eantlang.evaluation.fpmath_jit import exp as _exp
from eantlang.evaluation.fpmath_jit import tanh as _tanh
from eantlang.evolution.exploration import PROGRESS
from eantlang.tasks.dpole import DoublePoleTask
from eantlang.tasks.dpole.physics import START, advance, failed, force, observe
from eantlang.tasks.dpole.spec import PERTURBED_SCALES

__all__ = ["fixed_network", "run_cmaes", "run_neat"]

NEAT_CONFIGS = {
    "dpole": Path(__file__).with_name("neat_dpole.cfg"),
    "dpole-nv": Path(__file__).with_name("neat_dpole_nv.cfg"),
}
#: CMA-ES' settings per task: the initial step size, the population (None: CMA-ES' default
#: ``4 + ⌊3 ln n⌋``) and the restart window (a fresh CMA-ES from a new random start after
#: this many evaluations in which the current one's best has not risen by more than the
#: engine's ``PROGRESS``, 0.1 %; 0: restart only when the CMA-ES' own stop criteria end it).
#: Tuned on seeds >= 1000 with the same grid size as EANT's, the grids in docs/dpole.md
#: ("Tuning").
CMAES_SETTINGS: dict[str, dict[str, Any]] = {
    "dpole": {"sigma0": 2.0, "popsize": 20, "stagnation": 500},
    "dpole-nv": {"sigma0": 0.5, "popsize": 28, "stagnation": 1000},
}


def fixed_network(velocities: bool):
    """Igel's fixed network as an eantlang genome (weights 0, the output's own weight 1)."""
    import eantlang

    if velocities:
        text = (
            "genome igel {\n  inputs x x_dot theta1 theta1_dot theta2 theta2_dot\n  outputs 1\n"
            "  activation tanh\n  N0/7 Ix=0 Ix_dot=0 Itheta1=0 Itheta1_dot=0 Itheta2=0 "
            "Itheta2_dot=0 B=0\n}\n"
        )
    else:
        text = (
            "genome igel {\n  inputs x theta1 theta2\n  outputs 1\n  activation tanh\n"
            "  N0/6 Ix=0 Itheta1=0 Itheta2=0 B=0 JR0=0 N1/6=0 Ix=0 Itheta1=0 Itheta2=0 B=0 "
            "JR0=0 JR1=0\n}\n"
        )
    (genome,) = eantlang.loads(text)
    return genome


class _Count:
    """Evaluations in order, and the first solving one."""

    def __init__(self, budget: int) -> None:
        self.budget = budget
        self.used = 0
        self.solved_at: int | None = None
        self.best = -np.inf
        self.winner: Any = None

    @property
    def done(self) -> bool:
        return self.solved_at is not None or self.used >= self.budget


def run_cmaes(task_name: str, seed: int, budget: int, **settings: Any) -> dict:
    """One seeded run of CMA-ES on the fixed network; a dict of the run's facts.
    ``settings`` override the task's :data:`CMAES_SETTINGS` (``sigma0``, ``popsize``,
    ``stagnation``)."""
    from eantlang.evaluation import fpmath_arrays
    from eantlang.evolution.strategies import CMAES

    chosen = dict(CMAES_SETTINGS[task_name])
    unknown = set(settings) - set(chosen)
    if unknown:
        raise TypeError(f"run_cmaes: unknown settings {sorted(unknown)}")
    chosen.update(settings)
    sigma0, popsize, window = chosen["sigma0"], chosen["popsize"], int(chosen["stagnation"])
    task = DoublePoleTask(task_name == "dpole")
    genome = fixed_network(task.velocities)
    free = np.ones(len(genome), dtype=bool)
    free[list(genome.structure.outputs)] = False
    template = genome.weights
    n = int(free.sum())
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7301]))
    count = _Count(budget)
    restarts = 0
    while not count.done:
        # The first run starts at 0 (Igel's); a restart from a random point, N(0, 1) each.
        x0 = np.zeros(n) if restarts == 0 or not window else fpmath_arrays.standard_normal(rng, n)
        best, since = -np.inf, count.used
        es = CMAES(x0, sigma0, rng, popsize=popsize, stopping=True)
        while not count.done and not es.stopped():
            x = es.ask()[: count.budget - count.used]
            w = np.tile(template, (len(x), 1))
            w[:, free] = x
            ev = task.evaluate(genome, w, 0)
            hits = np.flatnonzero(ev.solved)
            if hits.size:
                count.solved_at = count.used + int(hits[0]) + 1
                count.winner = genome.with_weights(w[hits[0]])
            count.used += len(x)
            top = float(np.max(ev.fitness))
            count.best = max(count.best, top)
            if top > best + (PROGRESS * abs(best) if np.isfinite(best) else 0.0):
                best, since = top, count.used
            if count.done or len(x) < es.popsize:
                break
            es.tell(ev.fitness)
            if window and count.used - since >= window:
                break
        if not count.done:
            restarts += 1
    return _record("cmaes", task, seed, count, restarts=restarts, weights=n)


def _record(method: str, task: DoublePoleTask, seed: int, count: _Count, **info) -> dict:
    solved = count.solved_at is not None
    out: dict[str, Any] = {
        "method": method,
        "seed": seed,
        "solved": solved,
        "evaluations": count.solved_at if solved else count.used,
        "best_fitness": count.best,
    }
    if solved and isinstance(count.winner, dict):
        out.update(count.winner)
    elif solved:
        report = task.test(count.winner)
        out["generalization"] = report["generalization"]
        out["test_balanced"] = report["test_balanced"]
        out["genes"] = len(count.winner)
        out["champion"] = str(count.winner.replace(name=f"{method}_{seed}"))
    out.update(info)
    return out


# -- neat-python ---------------------------------------------------------------------------


def _neat_arrays(genome, config) -> tuple:
    """A neat genome's RecurrentNetwork as flat arrays for :func:`_neat_trials`."""
    import neat

    net = neat.nn.RecurrentNetwork.create(genome, config)
    gc = config.genome_config
    slot = {k: i for i, k in enumerate(gc.input_keys)}
    for node, *_rest in net.node_evals:
        slot.setdefault(node, len(slot))
    for k in gc.output_keys:
        slot.setdefault(k, len(slot))
    for _node, _a, _g, _b, _r, links in net.node_evals:
        for i, _w in links:
            slot.setdefault(i, len(slot))
    acts = {"sigmoid": 0, "tanh": 1, "identity": 2}
    node, act, bias, resp, start, src, weight = [], [], [], [], [0], [], []
    for key, _a, _g, b, r, links in net.node_evals:
        node.append(slot[key])
        act.append(acts[genome.nodes[key].activation])
        bias.append(b)
        resp.append(r)
        for i, w in links:
            src.append(slot[i])
            weight.append(w)
        start.append(len(src))
    out_slot = slot[gc.output_keys[0]]
    out_sigmoid = genome.nodes[gc.output_keys[0]].activation == "sigmoid"
    i64, f64 = np.int64, np.float64
    return (
        len(slot),
        np.array(node, i64),
        np.array(act, i64),
        np.array(bias, f64),
        np.array(resp, f64),
        np.array(start, i64),
        np.array(src, i64),
        np.array(weight, f64),
        out_slot,
        out_sigmoid,
    )


@njit(cache=True)
def _neat_run(
    node,
    act,
    bias,
    resp,
    start,
    src,
    weight,
    out_slot,
    out_sigmoid,
    s,
    a,
    velocities,
    steps,
    ring,
    scale=1.0,
):  # pragma: no cover - compiled
    """At most ``steps`` actions of one neat network (RecurrentNetwork semantics: every node
    reads the previous step's values ``a``) from the physical state ``s``; ``s`` and ``a``
    are advanced in place.  Returns the actions balanced; ``ring`` gets the damping window.
    The activations are eantlang's (``fpmath``: the same bits on every CPU); ``scale``
    multiplies every force (the perturbed tests of ``DoublePoleTask``)."""
    n_in = 6 if velocities else 3
    obs = np.empty(n_in)
    o = np.zeros(len(a))
    cur = a.copy()
    t_bal = 0
    for t in range(steps):
        observe(s, velocities, obs)
        for i in range(n_in):
            cur[i] = obs[i]
            o[i] = obs[i]
        for e in range(len(node)):
            total = 0.0
            for j in range(start[e], start[e + 1]):
                total += cur[src[j]] * weight[j]
            z = bias[e] + resp[e] * total
            if act[e] == 0:
                z = max(-60.0, min(60.0, 5.0 * z))
                v = 1.0 / (1.0 + _exp(-z))
            elif act[e] == 1:
                z = max(-60.0, min(60.0, 2.5 * z))
                v = _tanh(z)
            else:
                v = z
            o[node[e]] = v
        y = o[out_slot]
        cur, o = o, cur
        advance(s, force(y, out_sigmoid) * scale)
        if failed(s):
            break
        t_bal = t + 1
        ring[t_bal % 100] = abs(s[0]) + abs(s[1]) + abs(s[2]) + abs(s[3])
    a[:] = cur
    return t_bal


@njit(cache=True)
def _window(t_bal, ring):  # pragma: no cover - compiled
    total = 0.0
    if t_bal > 100:
        for i in range(t_bal - 99, t_bal + 1):
            total += ring[i % 100]
    return total


@njit(cache=True)
def _neat_trials(
    n_slots,
    node,
    act,
    bias,
    resp,
    start,
    src,
    weight,
    out_slot,
    out_sigmoid,
    starts,
    velocities,
    steps,
):  # pragma: no cover - compiled
    """T and the damping window sum of each start, neat's RecurrentNetwork semantics."""
    balanced = np.zeros(len(starts), dtype=np.int64)
    sums = np.zeros(len(starts))
    s = np.empty(6)
    ring = np.empty(100)
    net = (node, act, bias, resp, start, src, weight, out_slot, out_sigmoid)
    for b in range(len(starts)):
        a = np.zeros(n_slots)
        for i in range(6):
            s[i] = starts[b, i]
        t_bal = _neat_run(*net, s, a, velocities, steps, ring)
        balanced[b] = t_bal
        sums[b] = _window(t_bal, ring)
    return balanced, sums


@njit(cache=True)
def _neat_many(
    n_slots,
    node_at,
    link_at,
    node,
    act,
    bias,
    resp,
    start,
    src,
    weight,
    out_slot,
    out_sigmoid,
    s0,
    velocities,
    steps,
    finals,
    values,
):  # pragma: no cover - compiled
    """One trial from ``s0`` of each of several neat networks (their arrays concatenated,
    network k's nodes from ``node_at[k]``, its links from ``link_at[k]``): T, the damping
    window sums, and where each trial ended (``finals``, ``values``)."""
    n = len(n_slots)
    balanced = np.zeros(n, dtype=np.int64)
    sums = np.zeros(n)
    s = np.empty(6)
    ring = np.empty(100)
    for k in range(n):
        a = np.zeros(n_slots[k])
        s[:] = s0
        e0, e1 = node_at[k], node_at[k + 1]
        l0, l1 = link_at[k], link_at[k + 1]
        nodes = (node[e0:e1], act[e0:e1], bias[e0:e1], resp[e0:e1], start[e0 + k : e1 + k + 1])
        net = (*nodes, src[l0:l1], weight[l0:l1], out_slot[k], out_sigmoid[k])
        t_bal = _neat_run(*net, s, a, velocities, steps, ring)
        balanced[k] = t_bal
        sums[k] = _window(t_bal, ring)
        finals[k, :] = s
        values[k, : n_slots[k]] = a
    return balanced, sums


@njit(cache=True)
def _neat_grid(
    n_slots, node, act, bias, resp, start, src, weight, out_slot, out_sigmoid,
    starts, order, steps, target,
):  # pragma: no cover - compiled  # fmt: skip
    """The generalisation score of one neat network without velocities, its starts run in
    the order ``order`` and stopped once the score is decided against ``target`` (reached,
    or out of reach); the starts not run get T = -1."""
    balanced = np.full(len(starts), -1, dtype=np.int64)
    s = np.empty(6)
    ring = np.empty(100)
    score = 0
    n = len(order)
    net = (node, act, bias, resp, start, src, weight, out_slot, out_sigmoid)
    for k in range(n):
        b = order[k]
        a = np.zeros(n_slots)
        for i in range(6):
            s[i] = starts[b, i]
        t_bal = _neat_run(*net, s, a, False, steps, ring)
        balanced[b] = t_bal
        if t_bal == steps:
            score += 1
        if score >= target or score + n - 1 - k < target:
            break
    return score, balanced


def _neat_eval(arrays, starts, velocities: bool, steps: int):
    return _neat_trials(*arrays, np.ascontiguousarray(starts), velocities, steps)


def _neat_eval_many(nets: list[tuple], velocities: bool, steps: int):
    """One trial from s0 of each network of ``nets`` (:func:`_neat_arrays`) in one
    compiled call: (balanced, window sums, final states, final values)."""
    cat = [np.concatenate([np.asarray(n[i]) for n in nets]) for i in range(1, 8)]
    n_slots = np.array([n[0] for n in nets], np.int64)
    node_at = np.zeros(len(nets) + 1, np.int64)
    node_at[1:] = np.cumsum([len(n[1]) for n in nets])
    link_at = np.zeros(len(nets) + 1, np.int64)
    link_at[1:] = np.cumsum([len(n[6]) for n in nets])
    # Each network's start array has one more entry than it has nodes, from 0.
    finals = np.empty((len(nets), 6))
    values = np.zeros((len(nets), max(int(n_slots.max()), 1)))
    balanced, sums = _neat_many(
        n_slots,
        node_at,
        link_at,
        *cat,
        np.array([n[8] for n in nets], np.int64),
        np.array([n[9] for n in nets], np.bool_),
        np.array(START),
        velocities,
        steps,
        finals,
        values,
    )
    return balanced, sums, finals, values


def _neat_robust(arrays, velocities: bool) -> bool:
    """The perturbed tests of ``DoublePoleTask`` for a neat network: 100,000 actions from s0
    with every force scaled by each of ``PERTURBED_SCALES``, balanced throughout."""
    for f in PERTURBED_SCALES:
        s, a, ring = np.array(START), np.zeros(max(int(arrays[0]), 1)), np.empty(100)
        if _neat_run(*arrays[1:], s, a, velocities, 100_000, ring, f) < 100_000:
            return False
    return True


class _Stop(Exception):
    pass


def run_neat(task_name: str, seed: int, budget: int) -> dict:
    """One seeded run of neat-python; a dict of the run's facts."""
    import neat

    from eantlang.tasks.dpole import damping_fitness, generalization_starts

    velocities = task_name == "dpole"
    task = DoublePoleTask(velocities)
    config = neat.Config(
        neat.DefaultGenome,
        neat.DefaultReproduction,
        neat.DefaultSpeciesSet,
        neat.DefaultStagnation,
        str(NEAT_CONFIGS[task_name]),
    )
    grid = generalization_starts()
    count = _Count(budget)

    # Each start's T in the latest generalisation test that ran it: the starts that failed
    # soonest run first, so that a failing score is decided early (the order changes the
    # cost, never the decision), and whether the grid goes first (see DoublePoleTask._solves).
    key = np.zeros(len(grid))
    first = [0]

    def generalizes(arrays) -> bool:
        order = np.argsort(key, kind="stable")
        score, b = _neat_grid(*arrays, grid, order, 1000, 200)
        ran = b >= 0
        key[ran] = b[ran]
        return score >= 200

    def test(arrays, state, values) -> tuple[bool, int | None, int]:
        # The evaluation's 1,000 actions are the test's first: it continues from there.
        # As DoublePoleTask._solves: 5,000 actions of the long test, the grid, the rest.
        c = first[0]
        grid_first = c > 0 and c % 16 != 0
        a, s, t = values[: arrays[0]].copy(), state.copy(), 1000
        ring = np.empty(100)
        if grid_first:
            t += int(_neat_run(*arrays[1:], s, a, False, 5000, ring))
            if t < 6000:
                first[0] = 0
                return False, None, t
            if not generalizes(arrays):
                first[0] = c + 1
                return False, None, -1
        t += int(_neat_run(*arrays[1:], s, a, False, 100_000 - t, ring))
        if t < 100_000:
            first[0] = 0
            return False, None, t
        if not grid_first and not generalizes(arrays):
            first[0] = c + 1
            return False, None, t
        # Solved: the winner's whole score of 625.
        b, _ = _neat_eval(arrays, grid, False, 1000)
        return True, int(np.sum(b == 1000)), t

    steps = 100_000 if velocities else 1000

    def evaluate(genomes, cfg) -> None:
        best_f, best = -np.inf, None
        genomes = list(genomes)
        n = max(min(len(genomes), count.budget - count.used), 0)
        for _gid, g in genomes[n:]:
            g.fitness = 0.0
        nets = [_neat_arrays(g, cfg) for _gid, g in genomes[:n]]
        if nets:
            balanced, sums, finals, values = _neat_eval_many(nets, velocities, steps)
        for k, (_gid, g) in enumerate(genomes[:n]):
            arrays, t, w = nets[k], int(balanced[k]), float(sums[k])
            count.used += 1
            f = float(t) if velocities else damping_fitness(t, w)
            g.fitness = f
            count.best = max(count.best, f)
            if (
                velocities
                and t == 100_000
                and count.solved_at is None
                and _neat_robust(arrays, True)
            ):
                count.solved_at = count.used
                count.winner = _neat_facts(arrays, g, task, velocities, grid)
            if f > best_f:
                best_f, best = f, (k, g, arrays, count.used, t)
        if count.solved_at is None and not velocities and best is not None and best[4] == 1000:
            k = best[0]
            ok, score, t = test(best[2], finals[k], values[k])
            if ok and _neat_robust(best[2], False):
                count.solved_at = best[3]
                count.winner = {
                    "generalization": score,
                    "test_balanced": t,
                    **_size(best[1]),
                }
        if count.done:
            raise _Stop

    random.seed(seed)
    pop = neat.Population(config, seed=seed)
    try:
        pop.run(evaluate, 10**9)
    except _Stop:
        pass
    except neat.CompleteExtinctionException:
        pass
    return _record("neat", task, seed, count, pop_size=config.pop_size)


def _size(genome) -> dict[str, int]:
    enabled = sum(1 for c in genome.connections.values() if c.enabled)
    return {"nodes": len(genome.nodes), "connections": enabled}


def _neat_facts(arrays, genome, task, velocities: bool, grid) -> dict[str, Any]:
    b, _ = _neat_eval(arrays, grid, velocities, 1000)
    return {
        "generalization": int(np.sum(b == 1000)),
        "test_balanced": 100_000,
        **_size(genome),
    }
