"""The self-adaptive ES of many structures stepped as one: bit for bit what each
structure's own ES gives, and the same phases as one structure at a time."""

from __future__ import annotations

import numpy as np
import pytest

from eantlang.evolution import EvolutionConfig
from eantlang.evolution.exploitation import Job, exploit
from eantlang.evolution.parallel import exploit_in_lockstep
from eantlang.evolution.population import initial_state
from eantlang.evolution.strategies import SelfAdaptiveES
from eantlang.evolution.strategies.es_many import ManyES
from eantlang.evolution.trials import rank
from eantlang.tasks.registry import make_task


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64).tolist()


@pytest.mark.parametrize("mu", [1, 2, 3, 5, 10])
def test_many_es_draws_what_each_es_draws(mu):
    rng = np.random.default_rng(mu)
    sizes = [1, 2, 5, 1, 9, 3]
    lam = max(mu, 6)
    x0s = [rng.normal(0, 2, n) for n in sizes]
    s0s = [rng.uniform(0.01, 1.5, n) for n in sizes]

    def gens():
        return [np.random.default_rng(100 + i) for i in range(len(sizes))]

    one = [
        SelfAdaptiveES(x, s, g, mu=mu, lam=lam, eps0=1e-3)
        for x, s, g in zip(x0s, s0s, gens(), strict=True)
    ]
    many = ManyES(x0s, s0s, gens(), mu=mu, lam=lam, eps0=1e-3)
    active = tuple(range(len(sizes)))
    for generation in range(6):
        w, s = many.ask(active)
        lay = many.layout(active)
        fit = rng.normal(size=(len(active), lam))
        fit[rng.random(fit.shape) < 0.2] = np.nan
        fit[:, -1] = fit[:, 0]  # ties
        for a, j in enumerate(active):
            x = one[j].ask()
            assert bits(many.block(a, lay, w)) == bits(x)
            assert bits(many.block(a, lay, s)) == bits(one[j]._s)
            one[j].tell(fit[a])
        ranks = np.stack([rank(f) for f in fit])
        many.tell(active, ranks, w, s)
        if generation == 2:
            active = (0, 2, 3, 5)  # structures stop; the others keep their own state


def _jobs(name, schedules, seed=7, **task_options):
    task = make_task(name, **task_options)
    config = EvolutionConfig(strategy="es").for_task(task)
    state = initial_state(task, config, seed)
    pop = state.population
    return task, [
        None
        if sched is None
        else Job.of(task, sp.genome, sp.sigmas, config, (seed, 1, 0, sp.id), sched)
        for sp, sched in zip(pop, schedules, strict=False)
    ]


@pytest.mark.parametrize(
    ("name", "options", "schedules"),
    [
        ("crawler", {}, [(6, 6), None, (6, 3)]),
        ("crawler", {"target": 0.05}, [(6, 6, 6), (6, 6, 6), (2,)]),  # trials that solve
        ("xor", {}, [(6, 6, 6), (6, 4), ()]),  # output weights not searched
    ],
)
def test_es_together_equals_one_by_one(name, options, schedules):
    task, jobs = _jobs(name, schedules, **options)
    together = exploit_in_lockstep(task, jobs)
    alone = [None if job is None else exploit(job) for job in jobs]
    for a, b in zip(together, alone, strict=True):
        assert (a is None) == (b is None)
        if a is None:
            continue
        assert a.sizes == b.sizes
        for field in ("weights", "sigmas", "trial_fitness"):
            assert bits(getattr(a, field)) == bits(getattr(b, field))
        assert a.trial_solved.tolist() == b.trial_solved.tolist()
        assert bits([a.fitness]) == bits([b.fitness])
        assert (a.solved_weights is None) == (b.solved_weights is None)
        if a.solved_weights is not None:
            assert bits(a.solved_weights) == bits(b.solved_weights)
    if options:
        assert any(p is not None and p.solved_weights is not None for p in together)


def test_the_compiled_layout_is_numpys():
    pytest.importorskip("numba")
    rng = np.random.default_rng(3)
    for _ in range(60):
        k = int(rng.integers(1, 9))
        sizes = [int(x) for x in rng.integers(1, 20, size=k)]
        lam = int(rng.integers(1, 12))
        es = ManyES(
            [np.zeros(n) for n in sizes],
            [np.ones(n) for n in sizes],
            [np.random.default_rng(i) for i in range(k)],
            mu=1,
            lam=lam,
            eps0=1e-3,
        )
        some = tuple(sorted({int(x) for x in rng.integers(0, k, size=k)}))
        for active in (tuple(range(k)), some):
            a, b = es._compiled_layout(active), es._numpy_layout(active)
            for field in a._fields:
                x, y = getattr(a, field), getattr(b, field)
                if isinstance(x, np.ndarray):
                    assert (x.dtype, x.shape, x.tobytes()) == (y.dtype, y.shape, y.tobytes())
                else:
                    assert x == y, field
