"""The crawling robot of the seed paper (section 3, figures 8 and 9; equations 1 to 3).

A rectangular body with a two-link arm at its upper right corner and a touch sensor at the
arm's tip (after Kimura & Kobayashi).  The controller sees the two joint angles and the
touch sensor and changes the angles; when the tip rests on the ground, moving the arm drags
the body along.  The fitness of a trial is the body's average velocity (equation 3).

The contract is ``shared/spec/crawler.md``; this module implements it in four layers:

- :class:`CrawlerParams`: the task parameters (frozen, hashable, validated);
- the pure, vectorised step over a batch of robots (:func:`arm_vector`, :func:`touching`,
  :func:`observe`, :func:`joint_changes`, :func:`step_deltas`, :func:`step`);
- trial runners: :func:`run_policy` (any batched policy function), :func:`run_trial` (one
  genome) and :func:`run_population` (one topology with P weight vectors), and the task
  :class:`CrawlerTask` of :mod:`eantlang.tasks.base`;
- :func:`optimal_velocity`, the optimum v* over the 1° grid by dynamic programming, which
  defines when the task counts as learned.

Drawing (figure 9(c) and an animation) lives in :func:`plot_waveforms` and :func:`animate`,
which import matplotlib only when called; :func:`robot_points` is the one geometry both
these and the Gymnasium renderer of :mod:`eantlang.envs` use.

Angles are in degrees everywhere in the API.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..errors import EantError
from ..evaluation.backends import DEFAULT_BACKEND, check_backend
from ..model import Genome
from .base import Evaluation

if TYPE_CHECKING:
    import os

__all__ = [
    "INPUTS",
    "TOUCH_TOLERANCE",
    "CrawlerError",
    "CrawlerParams",
    "CrawlerState",
    "CrawlerTask",
    "Trial",
    "animate",
    "arm_vector",
    "initial_state",
    "joint_changes",
    "observe",
    "optimal_actions",
    "optimal_velocity",
    "plot_waveforms",
    "robot_points",
    "run_batch",
    "run_policy",
    "run_population",
    "run_trial",
    "step",
    "step_deltas",
    "touching",
]

#: The names of the observation's components, in order: what a genome's inputs may read.
INPUTS: tuple[str, ...] = ("theta1", "theta2", "touch")

#: Slack (cm) of the touch comparison -dy >= H.  The contract says "at or below the
#: ground"; a tip exactly on the ground (say theta1 = 90 with cos computed as 6e-17) must
#: count as touching, so rounding noise of the trigonometry may not push it above.  Far
#: below any distance the 1 degree grid or a controller can resolve.
TOUCH_TOLERANCE: float = 1e-9


class CrawlerError(EantError, ValueError):
    """Bad crawler parameters, or a genome that does not fit the crawler (its input names,
    its number of outputs)."""


# -- parameters --------------------------------------------------------------------------


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise CrawlerError(f"CrawlerParams: expected a number but got {name}={value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise CrawlerError(f"CrawlerParams: expected a finite number but got {name}={value!r}")
    return x


def _pair(name: str, value: object) -> tuple[float, float]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence | np.ndarray):
        raise CrawlerError(f"CrawlerParams: expected a pair of numbers but got {name}={value!r}")
    items = tuple(value)
    if len(items) != 2:
        raise CrawlerError(f"CrawlerParams: expected a pair of numbers but got {name}={value!r}")
    return (_number(name, items[0]), _number(name, items[1]))


@dataclass(frozen=True, slots=True)
class CrawlerParams:
    """The parameters of the crawler task; the defaults are the contract's.

    ``l1``, ``l2``: link lengths (cm); ``H``: body height (cm), where the first joint rests;
    ``theta1_range``, ``theta2_range``: joint limits (degrees from the vertical);
    ``theta0``: the start pose (degrees); ``delta_max``: the largest joint change per step
    (degrees); ``steps``: N, time steps per trial; ``width``: body width (cm, drawing only).

    Frozen and hashable (the optimum is cached per parameters); numbers are stored as
    floats, ``steps`` as an int.  Bad values raise :class:`CrawlerError` naming the argument.
    """

    l1: float = 34.0
    l2: float = 20.0
    H: float = 18.0
    theta1_range: tuple[float, float] = (55.0, 94.0)
    theta2_range: tuple[float, float] = (-34.0, 135.0)
    theta0: tuple[float, float] = (75.0, 50.0)
    delta_max: float = 10.0
    steps: int = 50
    width: float = 32.0

    def __post_init__(self) -> None:
        def put(name: str, value: object) -> None:
            object.__setattr__(self, name, value)

        for name in ("l1", "l2", "H", "delta_max", "width"):
            x = _number(name, getattr(self, name))
            if x <= 0:
                raise CrawlerError(
                    f"CrawlerParams: {name} must be positive but got {name}={getattr(self, name)!r}"
                )
            put(name, x)
        for name in ("theta1_range", "theta2_range"):
            lo, hi = _pair(name, getattr(self, name))
            if not lo < hi:
                raise CrawlerError(
                    f"CrawlerParams: {name} must be (low, high) with low < high but got "
                    f"{name}={getattr(self, name)!r}"
                )
            put(name, (lo, hi))
        t1, t2 = _pair("theta0", self.theta0)
        for value, (lo, hi), joint in ((t1, self.theta1_range, 1), (t2, self.theta2_range, 2)):
            if not lo <= value <= hi:
                raise CrawlerError(
                    f"CrawlerParams: theta0 must lie in the joint ranges but joint {joint} is "
                    f"{value:g}, outside [{lo:g}, {hi:g}] (theta0={self.theta0!r})"
                )
        put("theta0", (t1, t2))
        steps = self.steps
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)):
            raise CrawlerError(f"CrawlerParams: expected an int but got steps={steps!r}")
        if steps < 1:
            raise CrawlerError(f"CrawlerParams: steps must be at least 1 but got steps={steps!r}")
        put("steps", int(steps))

    @property
    def N(self) -> int:
        """The number of time steps per trial (the paper's N)."""
        return self.steps


# -- the step ------------------------------------------------------------------------------


class CrawlerState(NamedTuple):
    """The state of a batch of robots: arrays of shape (B,).  Angles in degrees; the first
    joint (the body's upper right corner) at (x0, y0)."""

    theta1: np.ndarray
    theta2: np.ndarray
    x0: np.ndarray
    y0: np.ndarray


def arm_vector(
    theta1: np.ndarray, theta2: np.ndarray, params: CrawlerParams
) -> tuple[np.ndarray, np.ndarray]:
    """``(dx, dy)``: the vector from the first joint to the tip,
    ``dx = l1 sin θ1 + l2 sin θ2``, ``dy = l1 cos θ1 − l2 cos θ2`` (angles in degrees)."""
    a1 = np.radians(theta1)
    a2 = np.radians(theta2)
    dx = params.l1 * np.sin(a1) + params.l2 * np.sin(a2)
    dy = params.l1 * np.cos(a1) - params.l2 * np.cos(a2)
    return dx, dy


def touching(theta1: np.ndarray, theta2: np.ndarray, params: CrawlerParams) -> np.ndarray:
    """φ(θ) as a bool array: resting on its body, the tip is at or below the ground
    (``−dy(θ) ≥ H``, up to :data:`TOUCH_TOLERANCE`)."""
    _, dy = arm_vector(theta1, theta2, params)
    return -dy >= params.H - TOUCH_TOLERANCE


def observe(theta1: np.ndarray, theta2: np.ndarray, params: CrawlerParams) -> np.ndarray:
    """The observation of each robot, shape (B, 3): the angles scaled to [0, 1] by the joint
    ranges (defaults: ``(θ1 − 55)/39``, ``(θ2 + 34)/169``) and the touch sensor (0 or 1)."""
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    t1 = np.asarray(theta1, dtype=np.float64)
    t2 = np.asarray(theta2, dtype=np.float64)
    return np.stack(
        [(t1 - lo1) / (hi1 - lo1), (t2 - lo2) / (hi2 - lo2), touching(t1, t2, params)],
        axis=-1,
    ).astype(np.float64)


def joint_changes(outputs: np.ndarray, params: CrawlerParams) -> np.ndarray:
    """The joint changes δ (degrees) for network outputs of shape (B, 2):
    ``δmax · clip(o, −1, 1)``, NaN counting as 0 and ±inf as ±1."""
    o = np.asarray(outputs, dtype=np.float64)
    o = np.nan_to_num(o, nan=0.0, posinf=1.0, neginf=-1.0)
    return params.delta_max * np.clip(o, -1.0, 1.0)


def initial_state(params: CrawlerParams, batch: int = 1) -> CrawlerState:
    """``batch`` robots in the start pose θ(0), the body at x0 = 0, y0 = H."""
    full = functools.partial(np.full, batch, dtype=np.float64)
    return CrawlerState(full(params.theta0[0]), full(params.theta0[1]), full(0.0), full(params.H))


def step_deltas(
    state: CrawlerState, deltas: np.ndarray, params: CrawlerParams
) -> tuple[CrawlerState, np.ndarray]:
    """One time step with the joint changes ``deltas`` (B, 2) in degrees; returns the new
    state and the reward ``x0(t+1) − x0(t)`` of each robot.

    The joints move by δ and stop at their limits.  Not touching (φ(t) = 0), the body stays
    (equation 1); touching, the tip stays and the body is dragged (equation 2):
    ``x0(t+1) = x0(t) + dx(θ(t)) − dx(θ(t+1))``, ``y0(t+1) = max(H, −dy(θ(t+1)))``.
    """
    d = np.asarray(deltas, dtype=np.float64)
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    t1 = np.clip(state.theta1 + d[..., 0], lo1, hi1)
    t2 = np.clip(state.theta2 + d[..., 1], lo2, hi2)
    dx_old, dy_old = arm_vector(state.theta1, state.theta2, params)
    dx_new, dy_new = arm_vector(t1, t2, params)
    # The touch of the pose the move starts from decides which equation applies.
    touch = -dy_old >= params.H - TOUCH_TOLERANCE
    x0 = np.where(touch, state.x0 + dx_old - dx_new, state.x0)
    y0 = np.where(touch, np.maximum(params.H, -dy_new), state.y0)
    return CrawlerState(t1, t2, x0, y0), x0 - state.x0


def step(
    state: CrawlerState, outputs: np.ndarray, params: CrawlerParams
) -> tuple[CrawlerState, np.ndarray]:
    """One time step driven by network outputs (B, 2): :func:`joint_changes`, then
    :func:`step_deltas`."""
    return step_deltas(state, joint_changes(outputs, params), params)


# -- trials --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Trial:
    """The record of one trial, or of a batch of B trials.

    ``fitness``: the mean reward over the N steps (a float; (B,) for a batch).
    ``theta1``, ``theta2``, ``touch``, ``x0``, ``y0``: the state at t = 0..N, arrays of
    length N+1 (shape (B, N+1) for a batch); ``touch`` holds 0 and 1 as int8.
    """

    fitness: float | np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    touch: np.ndarray
    x0: np.ndarray
    y0: np.ndarray

    def __len__(self) -> int:
        """The number of trials in a batch (a single trial is not a batch)."""
        if self.theta1.ndim != 2:
            raise TypeError("a single Trial has no len(); it is not a batch")
        return self.theta1.shape[0]

    def row(self, i: int) -> Trial:
        """Trial ``i`` of a batch, as a single trial."""
        return Trial(
            float(self.fitness[i]),  # type: ignore[index]
            self.theta1[i],
            self.theta2[i],
            self.touch[i],
            self.x0[i],
            self.y0[i],
        )

    @property
    def rewards(self) -> np.ndarray:
        """The reward of each step, ``x0(t) − x0(t−1)`` for t = 1..N."""
        return np.diff(self.x0, axis=-1)

    def to_json(self) -> dict[str, object]:
        """The single trial as the CLI's JSON record (``fitness``, ``theta1``, ``theta2``,
        ``touch``, ``x0``; angles in degrees)."""
        return {
            "fitness": float(self.fitness),  # type: ignore[arg-type]
            "theta1": self.theta1.tolist(),
            "theta2": self.theta2.tolist(),
            "touch": [int(v) for v in self.touch],
            "x0": self.x0.tolist(),
        }


Policy = Callable[[np.ndarray], np.ndarray]


def run_policy(policy: Policy, params: CrawlerParams = CrawlerParams(), batch: int = 1) -> Trial:
    """Run ``batch`` trials at once with ``policy``, which maps the observations (B, 3) of a
    time step to the outputs (B, 2) (it may keep state of its own between calls).

    Returns a batched :class:`Trial` (arrays of shape (B, N+1), fitness (B,)).
    """
    n = params.steps
    state = initial_state(params, batch)
    t1 = np.empty((batch, n + 1))
    t2 = np.empty((batch, n + 1))
    x0 = np.empty((batch, n + 1))
    y0 = np.empty((batch, n + 1))
    touch = np.empty((batch, n + 1), dtype=np.int8)
    rewards = np.empty((batch, n))
    for t in range(n + 1):
        t1[:, t], t2[:, t], x0[:, t], y0[:, t] = state
        obs = observe(state.theta1, state.theta2, params)
        touch[:, t] = obs[:, 2]
        if t == n:
            break
        out = np.asarray(policy(obs), dtype=np.float64)
        if out.shape != (batch, 2):
            raise CrawlerError(
                f"crawler: the controller must give 2 outputs per robot, shape ({batch}, 2), "
                f"but gave shape {out.shape}"
            )
        state, rewards[:, t] = step(state, out, params)
    return Trial(rewards.mean(axis=1), t1, t2, touch, x0, y0)


def _input_columns(genome: Genome) -> np.ndarray:
    """Which observation column feeds each of the genome's inputs, in its input order."""
    unknown = [name for name in genome.inputs if name not in INPUTS]
    if unknown:
        what = f"genome {genome.name!r}" if genome.name else "the genome"
        raise CrawlerError(
            f"crawler: {what} reads input {unknown[0]!r}, but the crawler's inputs are "
            f"{', '.join(INPUTS)}"
        )
    return np.array([INPUTS.index(name) for name in genome.inputs], dtype=np.intp)


def _check_outputs(genome: Genome) -> None:
    if genome.n_outputs != 2:
        what = f"genome {genome.name!r}" if genome.name else "the genome"
        raise CrawlerError(
            f"crawler: {what} has {genome.n_outputs} output neurons; the crawler needs "
            "exactly 2 (one joint change per joint)"
        )


def _network_policy(network: object, columns: np.ndarray) -> Policy:
    def policy(obs: np.ndarray) -> np.ndarray:
        return network.step(obs[:, columns])  # type: ignore[attr-defined]

    return policy


def run_population(
    genome: Genome,
    weights: np.ndarray,
    params: CrawlerParams = CrawlerParams(),
    *,
    trajectories: bool = False,
    backend: str = DEFAULT_BACKEND,
) -> np.ndarray | tuple[np.ndarray, Trial]:
    """The fitness of each of P weight vectors (``weights`` of shape (P, len(genome))) of
    the topology of ``genome``, one trial each, simulated together.

    With ``trajectories=True``, returns ``(fitness, trials)`` with the batched
    :class:`Trial`.  Each row gives exactly what :func:`run_trial` gives for
    ``genome.with_weights(row)``.  ``backend``: ``"compiled"`` (one compiled call,
    :mod:`eantlang.tasks.crawler_compiled`) or ``"numpy"``.
    """
    from ..evaluation import Network

    columns = _input_columns(genome)
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != len(genome):
        raise CrawlerError(
            f"crawler: expected weights of shape (P, {len(genome)}) but got shape {w.shape}"
        )
    if check_backend(backend) == "compiled":
        return run_batch([genome], [w], params, trajectories=trajectories)
    network = Network(genome, weights=w)
    _check_outputs(genome)
    trials = run_policy(_network_policy(network, columns), params, batch=w.shape[0])
    fitness = np.asarray(trials.fitness, dtype=np.float64)
    return (fitness, trials) if trajectories else fitness


def run_trial(
    genome: Genome, params: CrawlerParams = CrawlerParams(), *, backend: str = DEFAULT_BACKEND
) -> Trial:
    """One trial of the controller ``genome`` (validated by the interpreter): the inputs
    named ``theta1``, ``theta2``, ``touch`` are fed by name (any subset, any order); the
    genome must have exactly 2 outputs.  Returns the :class:`Trial` record."""
    from ..evaluation import Network

    columns = _input_columns(genome)
    if check_backend(backend) == "compiled":
        _, trials = run_batch([genome], [genome.weights[None, :]], params, trajectories=True)
        return trials.row(0)  # type: ignore[union-attr]
    # A population of one: the same evaluation path as run_population, so that a trial
    # gives bit for bit what the same weights give inside a population (the batched path
    # of one network sums dense levels with BLAS, which may differ in the last bit).
    network = Network(genome, weights=genome.weights[np.newaxis, :])
    _check_outputs(genome)
    return run_policy(_network_policy(network, columns), params, batch=1).row(0)


def run_batch(
    genomes: Sequence[Genome],
    weights_list: Sequence[np.ndarray],
    params: CrawlerParams = CrawlerParams(),
    *,
    trajectories: bool = False,
) -> np.ndarray | tuple[np.ndarray, Trial]:
    """The fitness of every (genome, weight row) pair on the compiled backend:
    ``weights_list[i]`` holds the rows (P_i, len(genomes[i])) to try with genome i; the
    result has one fitness per pair, genome 0's rows first.  One compiled call runs all the
    trials (:mod:`eantlang.tasks.crawler_compiled`): the structures of a whole ES generation.

    With ``trajectories=True``, returns ``(fitness, trials)``, the batched :class:`Trial`
    of all pairs.  Each pair gives what :func:`run_population` on the numpy backend gives
    for its row: the same bits for ``linear`` and ``relu`` networks, ``exp``/``tanh`` to
    the last bit otherwise (:mod:`eantlang.evaluation.kernel`).
    """
    from ..evaluation.kernel import pack
    from .crawler_compiled import run_packed

    for genome in genomes:
        _input_columns(genome)
    packed = pack(genomes, INPUTS)  # validates
    for genome in genomes:
        _check_outputs(genome)
    fitness, rec = run_packed(
        packed, weights_list, params, TOUCH_TOLERANCE, trajectories=trajectories
    )
    if rec is None:
        return fitness
    return fitness, Trial(fitness, rec[0], rec[1], rec[4].astype(np.int8), rec[2], rec[3])


class CrawlerTask:
    """The crawler as a task for the evolution engine (:class:`eantlang.tasks.base.Task`).

    A trial solves the task when its fitness reaches ``target_fraction · v*``
    (contract, "Interactions and learned"); ``v_star`` is :func:`optimal_velocity` and
    ``target`` the fitness to reach.  Deterministic: ``seed`` is ignored.
    """

    name = "crawler"
    inputs: tuple[str, ...] = INPUTS
    outputs = 2

    def __init__(
        self,
        params: CrawlerParams = CrawlerParams(),
        target_fraction: float = 0.8,
        backend: str = DEFAULT_BACKEND,
    ):
        self.backend = check_backend(backend, "CrawlerTask")
        if not isinstance(params, CrawlerParams):
            raise TypeError(f"CrawlerTask: expected CrawlerParams but got params={params!r}")
        if (
            isinstance(target_fraction, bool)
            or not isinstance(target_fraction, (int, float))
            or not math.isfinite(target_fraction)
            or target_fraction <= 0
        ):
            raise CrawlerError(
                "CrawlerTask: expected a positive finite fraction of v* but got "
                f"target_fraction={target_fraction!r}"
            )
        self.params = params
        self.target_fraction = float(target_fraction)
        self.v_star = optimal_velocity(params)
        self.target = self.target_fraction * self.v_star

    def __repr__(self) -> str:
        return f"CrawlerTask({self.params!r}, target_fraction={self.target_fraction!r})"

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        """One trial per row of ``weights`` (P, len(genome)); solved where the fitness
        reaches :attr:`target`."""
        fitness = np.asarray(run_population(genome, weights, self.params, backend=self.backend))
        return Evaluation(fitness, fitness >= self.target)

    def evaluate_many(
        self, genomes: Sequence[Genome], weights_list: Sequence[np.ndarray], seeds: Sequence[int]
    ) -> list[Evaluation]:
        """:meth:`evaluate` of each genome with its weights; on the compiled backend, all
        the trials in one compiled call."""
        if self.backend != "compiled":
            return [
                self.evaluate(g, w, s) for g, w, s in zip(genomes, weights_list, seeds, strict=True)
            ]
        fitness = np.asarray(run_batch(genomes, weights_list, self.params))
        out = []
        start = 0
        for w in weights_list:
            f = fitness[start : start + len(w)]
            start += len(w)
            out.append(Evaluation(f, f >= self.target))
        return out


# -- the optimum ---------------------------------------------------------------------------


def _joint_values(v0: float, lo: float, hi: float, moves: np.ndarray) -> np.ndarray:
    """The angles one joint can reach from ``v0`` by the integer changes ``moves`` with
    clipping at [lo, hi], sorted.  With integer v0, lo, hi: the integers in [lo, hi]; else
    also the lattices through v0, lo and hi (a clipped move lands on a limit)."""
    found = {round(v0, 9): v0}
    frontier = [v0]
    while frontier:
        new = []
        for v in frontier:
            for w in np.clip(v + moves, lo, hi).tolist():
                key = round(w, 9)
                if key not in found:
                    found[key] = w
                    new.append(w)
        frontier = new
    return np.array(sorted(found.values()), dtype=np.float64)


def _successors(values: np.ndarray, lo: float, hi: float, moves: np.ndarray) -> np.ndarray:
    """``index[i, k]``: where ``clip(values[i] + moves[k])`` lies in ``values``."""
    targets = np.clip(values[:, None] + moves[None, :], lo, hi)
    index = np.searchsorted(values, targets)
    # Rounding may put an exact neighbour one place off: pick the nearer of the two.
    lower = np.clip(index - 1, 0, len(values) - 1)
    upper = np.clip(index, 0, len(values) - 1)
    nearer = np.abs(values[lower] - targets) <= np.abs(values[upper] - targets)
    return np.where(nearer, lower, upper)


@dataclass(frozen=True, slots=True)
class _Programme:
    t1: np.ndarray  # (n1,) the first joint's grid
    t2: np.ndarray  # (n2,) the second joint's grid
    moves: np.ndarray  # (m,) the integer joint changes
    next1: np.ndarray  # (n1, m) successor indices
    next2: np.ndarray  # (n2, m)
    dx: np.ndarray  # (n1, n2)
    touch: np.ndarray  # (n1, n2) bool
    values: np.ndarray  # (N+1, n1, n2): best total reward from each pose with k steps left
    start: tuple[int, int]


@functools.lru_cache(maxsize=64)
def _programme(params: CrawlerParams) -> _Programme:
    d = math.floor(params.delta_max)
    moves = np.arange(-d, d + 1, dtype=np.float64)
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    t1 = _joint_values(params.theta0[0], lo1, hi1, moves)
    t2 = _joint_values(params.theta0[1], lo2, hi2, moves)
    next1 = _successors(t1, lo1, hi1, moves)
    next2 = _successors(t2, lo2, hi2, moves)
    g1, g2 = np.meshgrid(t1, t2, indexing="ij")
    dx, _ = arm_vector(g1, g2, params)
    touch = touching(g1, g2, params)
    n = params.steps
    values = np.zeros((n + 1, len(t1), len(t2)))

    def best_successor(a: np.ndarray) -> np.ndarray:
        # The joints move independently, so the max over the joint pairs is a max over
        # the second joint's successors, then over the first's.
        return a[:, next2].max(axis=2)[next1, :].max(axis=1)

    for k in range(1, n + 1):
        # The reward of a move depends only on where it starts (its touch, its dx) and
        # where it ends (dx): touching, dx(θ) − dx(θ'); else 0.  y0 never enters it.
        v = values[k - 1]
        values[k] = np.where(touch, best_successor(v - dx) + dx, best_successor(v))
    start = (
        int(np.argmin(np.abs(t1 - params.theta0[0]))),
        int(np.argmin(np.abs(t2 - params.theta0[1]))),
    )
    for arr in (t1, t2, moves, next1, next2, dx, touch, values):
        arr.flags.writeable = False
    return _Programme(t1, t2, moves, next1, next2, dx, touch, values, start)


def optimal_velocity(params: CrawlerParams = CrawlerParams()) -> float:
    """v*: the best average velocity (cm/step) reachable from θ(0) over N steps, with poses
    on the 1° grid and integer joint changes in [−δmax, δmax] (contract, "Interactions and
    learned"), by dynamic programming backwards over time.  Cached per parameters; for
    the defaults 2.2234 cm/step."""
    if not isinstance(params, CrawlerParams):
        raise TypeError(f"optimal_velocity: expected CrawlerParams but got params={params!r}")
    p = _programme(params)
    return float(p.values[params.steps][p.start]) / params.steps


def optimal_actions(params: CrawlerParams = CrawlerParams()) -> np.ndarray:
    """A sequence of integer joint changes (N, 2), in degrees, that reaches v* from θ(0)
    (one of the optimal ones).  Fed to :func:`step_deltas` it gives fitness v*."""
    p = _programme(params)
    i, j = p.start
    out = np.empty((params.steps, 2))
    for t in range(params.steps):
        k = params.steps - t  # steps left, this one included
        ni, nj = p.next1[i], p.next2[j]
        future = p.values[k - 1][np.ix_(ni, nj)]
        gain = (p.dx[i, j] - p.dx[np.ix_(ni, nj)]) if p.touch[i, j] else 0.0
        a, b = np.unravel_index(np.argmax(future + gain), future.shape)
        out[t] = p.moves[a], p.moves[b]
        i, j = int(ni[a]), int(nj[b])
    return out


# -- drawing -------------------------------------------------------------------------------


def robot_points(
    theta1: float, theta2: float, x0: float, y0: float, params: CrawlerParams
) -> dict[str, np.ndarray]:
    """The geometry of one robot for drawing (cm): ``body`` (4, 2) the rectangle's corners,
    ``arm`` (3, 2) the first joint, the second joint and the tip."""
    a1, a2 = math.radians(theta1), math.radians(theta2)
    x1 = x0 + params.l1 * math.sin(a1)
    y1 = y0 + params.l1 * math.cos(a1)
    x2 = x1 + params.l2 * math.sin(a2)
    y2 = y1 - params.l2 * math.cos(a2)
    w, h = params.width, params.H
    body = np.array([[x0 - w, y0 - h], [x0, y0 - h], [x0, y0], [x0 - w, y0]])
    return {"body": body, "arm": np.array([[x0, y0], [x1, y1], [x2, y2]])}


def plot_waveforms(
    trial: Trial, path: str | os.PathLike[str], *, title: str | None = None, dpi: int = 100
) -> None:
    """Figure 9(c): the joint angles and the touch sensor over time, written to ``path``
    (the format follows its extension)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    t = np.arange(len(trial.theta1))
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 5), constrained_layout=True)
    try:
        axes[0].plot(t, trial.theta1, "o-", ms=3, color="tab:blue")
        axes[0].set_ylabel("θ1 (°)")
        axes[1].plot(t, trial.theta2, "o-", ms=3, color="tab:orange")
        axes[1].set_ylabel("θ2 (°)")
        axes[2].step(t, trial.touch, where="post", color="tab:red")
        axes[2].set_ylim(-0.15, 1.15)
        axes[2].set_yticks([0, 1])
        axes[2].set_ylabel("touch φ")
        axes[2].set_xlabel("time step t")
        for ax in axes:
            ax.grid(True, alpha=0.3)
        head = title if title is not None else "Crawler waveforms"
        axes[0].set_title(f"{head} (fitness {float(trial.fitness):.4f} cm/step)")
        fig.savefig(path, dpi=dpi)
    finally:
        plt.close(fig)


def animate(
    trial: Trial,
    path: str | os.PathLike[str],
    params: CrawlerParams = CrawlerParams(),
    *,
    fps: int = 8,
    dpi: int = 60,
) -> None:
    """A GIF of the robot crawling through ``trial`` (written with the pillow writer).
    The tip is drawn red while it touches the ground."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Polygon

    reach = params.l1 + params.l2
    lo = float(np.min(trial.x0)) - params.width - 5
    hi = float(np.max(trial.x0)) + reach + 5
    fig, ax = plt.subplots(figsize=(max(4.0, min(9.0, (hi - lo) / 25)), 2.6))
    try:
        ax.set_xlim(lo, hi)
        ax.set_ylim(-6, params.H + reach + 4)
        ax.set_aspect("equal")
        ax.axhspan(-6, 0, color="0.85", zorder=0)
        ax.axhline(0, color="0.4", lw=1)
        ax.set_xlabel("x (cm)")
        ax.set_yticks([])
        body = Polygon(np.zeros((4, 2)), closed=True, fc="tab:blue", ec="k", alpha=0.8)
        ax.add_patch(body)
        (arm,) = ax.plot([], [], "-o", color="k", lw=3, ms=4)
        (tip,) = ax.plot([], [], "o", ms=7)
        label = ax.text(0.01, 0.95, "", transform=ax.transAxes, va="top", fontsize=8)

        def draw(t: int) -> tuple:
            pts = robot_points(
                float(trial.theta1[t]),
                float(trial.theta2[t]),
                float(trial.x0[t]),
                float(trial.y0[t]),
                params,
            )
            body.set_xy(pts["body"])
            arm.set_data(pts["arm"][:, 0], pts["arm"][:, 1])
            tip.set_data(pts["arm"][2:, 0], pts["arm"][2:, 1])
            tip.set_color("tab:red" if trial.touch[t] else "tab:green")
            label.set_text(f"t = {t}   x0 = {float(trial.x0[t]):.1f} cm")
            return body, arm, tip, label

        anim = FuncAnimation(fig, draw, frames=len(trial.theta1), blit=False)
        anim.save(str(path), writer=PillowWriter(fps=fps), dpi=dpi)
    finally:
        plt.close(fig)
