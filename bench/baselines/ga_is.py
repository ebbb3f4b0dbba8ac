"""The GA-IS policy of Tsuchiya, Kimura & Kobayashi, trained by a plain genetic algorithm.

Seed paper (Kassahun & Sommer), section 3: GA-IS ("policy learning by GA using importance
sampling", Tsuchiya et al., IAS-8 2004) needed 10,000 interactions on the crawler.  The
paper describes its policy: the observation X = (x1, x2, x3) (here the contract's scaled
θ1, θ2 and the touch sensor) gives the feature vector
``F = [x1, x2, x3, 1 − x1, 1 − x2, 1 − x3, 1.0]``; joint i draws its action ``a_i`` from a
normal distribution with mean ``μ_i = sigmoid(Σ_{k=1..6} θ_{k,i} F_k)`` and standard
deviation ``σ_i = sigmoid(θ_{7,i}) + 0.1``, resampled while it lies outside [0, 1].  That
is 14 parameters θ_{k,i}.

Choices made here, not in the paper:

- **Action to joint change**: an action ``a ∈ [0, 1]`` becomes the contract's output
  ``o = 2a − 1``, so ``δ_i = δmax · (2 a_i − 1)``: a = 0.5 keeps the joint still, the range
  ends move it by ±δmax.
- **The importance sampling is not reproduced.**  Tsuchiya et al. reuse earlier trials,
  reweighted by importance sampling, to estimate the fitness of new policies with fewer
  interactions; here every fitness is one fresh trial of the policy.  What is measured is
  therefore the policy class under a plain GA, not GA-IS itself.
- **The GA**: population ``pop`` = 20, θ initialised ``N(0, 1)``; each generation evaluates
  every individual with one trial (elites too: the fitness of a stochastic policy is noisy,
  so an elite must earn its place again); ``elites`` = 2 best are kept unchanged; every
  other child is the winner of a size-``tournament`` = 3 tournament, with probability
  ``p_crossover`` = 0.5 uniformly crossed with a second winner, then mutated by
  ``N(0, mutation²)`` on every parameter (``mutation`` = 0.5).  The best of five settings
  on seeds 1000..1007 (``python -m bench.baselines.tune --method ga-is``): mean 8,379
  trials to learn, against 8,508 to 9,580 for mutation 0.25 or 1.0, population 50, or
  population 10 with tournaments of 2.
- **Randomness**: trial number t of the run (counted from 0) draws its actions from its own
  generator ``SeedSequence([seed, 73, t])``; the GA's selection and mutation from
  ``SeedSequence([seed, 74])``.  A run is a pure function of its seed.
- **Learned**: as for every method, a run stops at its first trial whose fitness reaches
  the target; for a stochastic policy that trial may be a lucky one.
"""

from __future__ import annotations

import numpy as np

from eantlang.evaluation import fpmath_arrays
from eantlang.tasks.crawler import CrawlerTask, run_policy

from . import RunRecord, TrialLog, child_rng

__all__ = ["PARAMETERS", "features", "policy_moments", "run", "sample_actions"]

METHOD = "GA-IS policy + GA"

#: Parameters of the policy: 7 features × 2 joints.
PARAMETERS = 14


def features(obs: np.ndarray) -> np.ndarray:
    """F = [x1, x2, x3, 1 − x1, 1 − x2, 1 − x3, 1.0] of observations (B, 3): shape (B, 7)."""
    x = np.asarray(obs, dtype=np.float64)
    return np.concatenate([x, 1.0 - x, np.ones((x.shape[0], 1))], axis=1)


def _sigmoid(z: np.ndarray) -> np.ndarray:
    return fpmath_arrays.sigmoid_array(z)  # 1 / (1 + e^-z), without overflow


def policy_moments(theta: np.ndarray, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard deviation (B, 2) of the actions of policies ``theta`` (B, 7, 2)
    at observations (B, 3): ``μ_i = sigmoid(Σ_{k≤6} θ_{k,i} F_k)``,
    ``σ_i = sigmoid(θ_{7,i}) + 0.1``."""
    f = features(obs)
    mu = _sigmoid(np.einsum("bk,bki->bi", f[:, :6], theta[:, :6, :]))
    sigma = _sigmoid(theta[:, 6, :]) + 0.1
    return mu, sigma


#: Candidate draws made ahead per step and joint; a step takes the first in [0, 1].
_AHEAD = 16


def sample_actions(
    mu: np.ndarray, sigma: np.ndarray, ahead: np.ndarray, rngs: list[np.random.Generator]
) -> np.ndarray:
    """One action per row and joint from ``N(μ, σ)``, resampled while outside [0, 1].

    ``ahead`` (B, 2, K) holds the next K standard normal draws of each row and joint: the
    action is the first candidate ``μ + σ z`` inside [0, 1], exactly what drawing one by one
    and resampling gives.  When none of the K is inside (rare), row b keeps drawing from
    ``rngs[b]``, so a trial's actions never depend on the other rows of its batch.
    """
    cand = mu[..., None] + sigma[..., None] * ahead
    inside = (cand >= 0.0) & (cand <= 1.0)
    first = np.argmax(inside, axis=-1)
    out = np.take_along_axis(cand, first[..., None], axis=-1)[..., 0]
    for b, i in zip(*np.nonzero(~inside.any(axis=-1)), strict=True):
        while True:
            a = fpmath_arrays.normal(rngs[b], mu[b, i], sigma[b, i])
            if 0.0 <= a <= 1.0:
                out[b, i] = a
                break
    return out


def evaluate(theta: np.ndarray, task: CrawlerTask, seed: int, first_trial: int) -> np.ndarray:
    """One trial of each policy ``theta`` (B, 7, 2); row b is trial ``first_trial + b``,
    whose actions come from its own generator ``SeedSequence([seed, 73, first_trial + b])``."""
    rngs = [child_rng(seed, 73, first_trial + b) for b in range(theta.shape[0])]
    n = task.params.steps
    # Each trial draws its candidates for every step up front, then (rarely) more.
    ahead = np.stack([fpmath_arrays.standard_normal(r, (n, 2, _AHEAD)) for r in rngs], axis=1)
    t = 0

    def policy(obs: np.ndarray) -> np.ndarray:
        nonlocal t
        mu, sigma = policy_moments(theta, obs)
        a = sample_actions(mu, sigma, ahead[t], rngs)
        t += 1
        return 2.0 * a - 1.0

    trials = run_policy(policy, task.params, batch=theta.shape[0])
    return np.asarray(trials.fitness, dtype=np.float64)


def run(
    task: CrawlerTask,
    seed: int,
    budget: int,
    *,
    pop: int = 20,
    elites: int = 2,
    tournament: int = 3,
    p_crossover: float = 0.5,
    mutation: float = 0.5,
) -> RunRecord:
    """One seeded run of the GA on the GA-IS policy with ``budget`` trials on ``task``."""
    rng = child_rng(seed, 74)
    log = TrialLog(budget, task.target)
    population = fpmath_arrays.normal(rng, 0.0, 1.0, (pop, 7, 2))
    best_theta = population[0]
    generation = 0
    while not log.done:
        rows = min(pop, log.left)
        start = log.used
        fitness = evaluate(population[:rows], task, seed, start)
        log.add(fitness)
        if log.best_index is not None and log.best_index >= start:
            best_theta = population[log.best_index - start]
        if log.done:
            break
        generation += 1
        order = np.argsort(-np.where(np.isfinite(fitness), fitness, -np.inf), kind="stable")
        children = [population[i].copy() for i in order[:elites]]

        while len(children) < pop:
            child = _tournament(population, fitness, tournament, rng).copy()
            if rng.random() < p_crossover:
                other = _tournament(population, fitness, tournament, rng)
                swap = rng.random(child.shape) < 0.5
                child[swap] = other[swap]
            child += fpmath_arrays.normal(rng, 0.0, mutation, child.shape)
            children.append(child)
        population = np.stack(children)
    return log.record(
        METHOD,
        seed,
        generations=generation,
        theta=[[float(v) for v in row] for row in best_theta],
    )


def _tournament(
    population: np.ndarray, fitness: np.ndarray, size: int, rng: np.random.Generator
) -> np.ndarray:
    """The fittest of ``size`` individuals drawn with replacement (NaN loses)."""
    contenders = rng.integers(0, len(population), size)
    scores = np.where(np.isfinite(fitness[contenders]), fitness[contenders], -np.inf)
    return population[contenders[np.argmax(scores)]]
