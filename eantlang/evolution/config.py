"""The parameters of an EANT run, in one frozen dataclass with documented defaults.

EANT's meta-level evolution (Kassahun's thesis §5.3.5–5.3.6, seed paper section 2) has two
time-scales: *exploitation* optimises the weights of every structure by an evolution strategy
for ``exploitation_generations`` generations; *exploration* then selects structures and makes
structurally mutated (and crossed-over) offspring.  The thesis gives no values for µ, λ, the
number of exploitation generations N or the protection age M; the defaults below were tuned
with ``bench/evolve.py`` on seeds other than those reported in ``docs/evolution.md``, which
lists them beside the values of the literature.

No configuration file is needed: ``EvolutionConfig()`` is a complete configuration and
``config.replace(budget=2000)`` changes one field.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import EantError
from ..limits import MAX_POPULATION, MAX_STEP_SIZE, SMALL_POPULATION, population_limit
from ..operators import OperatorError
from ..operators.structural import THESIS_WEIGHTS, check_weights
from ..tasks.base import DEFAULT_WEIGHT_SCALE

__all__ = [
    "DEFAULT_WEIGHT_SCALE",
    "PRESETS",
    "STRATEGIES",
    "TASK_FIELDS",
    "ConfigError",
    "EvolutionConfig",
    "weight_scale",
]

if TYPE_CHECKING:
    from ..tasks.base import Task

#: The exploitation strategies: the self-adaptive (µ,λ)-ES of EANT, CMA-ES of EANT2.
STRATEGIES: tuple[str, ...] = ("es", "cmaes")
_RECOMBINATIONS = ("intermediate", "discrete", "none")

#: The fields a task may choose: left None in a configuration, they take the task's value
#: (its mapping ``evolution_defaults``, :class:`eantlang.tasks.base.Task`) or else the
#: engine's default given here (:meth:`EvolutionConfig.for_task`).
TASK_FIELDS: dict[str, Any] = {
    **{"strategy": "es", "cmaes_carry": False, "cmaes_popsize": None, "cmaes_sigma0": None},
    **{"initial_structures": 3},
    **{"exploitation_generations": 2, "p_m": 0.05, "force_mutation": True, "max_structures": 6},
    **{"operation_weights": None, "stagnation_trials": 0, "stagnation_growth": 1.0},
}


class ConfigError(EantError, ValueError):
    """A parameter of :class:`EvolutionConfig` has a bad value (names the field and value)."""


@dataclass(frozen=True, slots=True)
class EvolutionConfig:
    """Every parameter of an EANT run (frozen; see ``docs/evolution.md`` for the table).

    Budget and time-scales:

    - ``budget``: interactions (trials, episodes) the run may spend; 10,000 as GA-IS needed.
    - ``strategy``: ``"es"`` (self-adaptive (µ,λ)-ES, EANT) or ``"cmaes"`` (CMA-ES, EANT2);
      None: the task's choice (the double pole's CMA-ES), else ``"es"``.
    - ``exploitation_generations``: ES generations per structure and exploration step (N;
      None: the task's choice, else 2 — :data:`TASK_FIELDS`).

    Self-adaptive (µ,λ)-ES (thesis §5.3.4):

    - ``mu``, ``lam``: parents and offspring per structure and generation.
    - ``recombination``: of the parents' weights, ``"intermediate"`` (their mean),
      ``"discrete"`` (each weight from a random parent) or ``"none"`` (one random parent);
      step sizes are always recombined intermediately.
    - ``optimise_outputs``: also optimise the output neurons' own weights (EANT2 leaves
      them at 1: they only scale the outputs); None leaves it to the task (its field
      ``optimise_outputs``, default True; XOR: False, so that its output stays in (0, 1)).
    - ``sigma0``: initial step size of every weight (None: half the task's weight scale);
      ``eps0``: the floor of step sizes.

    CMA-ES (EANT2, Siebel & Sommer §5.2):

    - ``cmaes_popsize``: offspring per generation; None: the task's choice, else CMA-ES'
      default ``4 + 3 ln n``.
    - ``cmaes_sigma0``: the initial step size of each exploitation phase (None: the task's
      choice, else its weight scale; the grids are in ``docs/evolution.md``).

    Structures (thesis §5.3.3, §5.3.5):

    - ``initial_structures``: copies of the initial structure (figure 9(a): one neuron per
      output reading every input) with independent random weights (None: the task's
      choice, else 3).
    - ``initial_bias``: give each output neuron of the initial structure a bias gene; None
      leaves it to the task (its field ``initial_bias``, default False; XOR: True, the
      bias gene of EANT2).
    - ``initial_weight_scale``: initial input weights are ``N(0, scale²)`` (None: half the
      task's weight scale).
    - ``subnetwork_weight_scale``: the input weights of a new sub-network are
      ``N(0, scale²)`` — large, so that the new neuron computes a feature at once (its
      link starts at 0, so the network's outputs do not change).
    - ``p_m``: probability that a neuron is chosen for structural mutation (None: the
      task's choice, else 0.05).
    - ``p_crossover``: probability that an offspring is the crossover child of its parent
      and another structure (then mutated) rather than a mutant alone.
    - ``offspring``: offspring per surviving structure and exploration step (the best
      structures first, as long as the population stays within ``max_structures``).
    - ``max_structures``: the cap on the number of structures exploited per generation
      (None: the task's choice, else 6).
    - ``protection_age``: structures younger than this many exploration generations survive
      selection regardless of their fitness (M): the non-protected structures are cut to
      make room, never a protected one (:func:`eantlang.evolution.exploration.survivors`).
    - ``operation_weights``: the structural operations' weights (a mapping of the names of
      :data:`eantlang.operators.OPERATIONS`, or ``"add-connection"`` for a forward or a
      recurrent jumper, to weights >= 0; stored as a tuple of pairs); a chosen neuron gets
      an operation that applies to it with probability proportional to its weight.  None
      (default): the task's choice (:data:`TASK_FIELDS`; the crawler's: add-recurrent 12,
      the other four 1 each), or, for a task without one, the five operations uniformly
      among those that apply (add-connection then has 2/5);
      :data:`eantlang.operators.THESIS_WEIGHTS` is the thesis' three at 1/3.
    - ``force_mutation``: when no neuron was chosen (probability ``(1 - p_m)^neurons``),
      apply one mutation anyway (None: the task's choice, else True).  False is the
      thesis: such a child is a copy of its parent's structure and weights — still a new
      structure of the population, with its own id, age and exploitation phase (a second
      search from its parent's weights).
    - ``restart_fraction``: the fraction of offspring whose weights, all but the output
      neurons' own, are redrawn ``N(0, initial_weight_scale²)`` — a fresh basin for an old
      structure (default 0: offspring keep their parent's weights).
    - ``hidden_activation``: the activation of the neurons that add-subnetwork adds (one of
      :data:`eantlang.model.ACTIVATIONS`); None (default): the genome's default activation
      (the task's: linear for the crawler, sigmoid for XOR).

    Several CMA-ES runs per structure (EANT2):

    - ``cmaes_runs``: CMA-ES instances per structure and exploitation phase, side by side:
      the first from the structure's weights, the others from them plus ``N(0,
      cmaes_sigma0²)`` noise; every generation asks each for its population (the trials in
      run order) and the structure keeps the best weights of all.  Default 1.
    - ``cmaes_carry``: a structure's CMA-ES carries on from phase to phase (and a child that
      copies its parent's structure continues a copy of it) instead of starting afresh from
      its weights (:mod:`eantlang.evolution.strategies.carried`); needs ``cmaes_runs`` 1.
      None: the task's choice, else False.

    Restarts:

    - ``stagnation_trials``: when the best fitness of the run has not risen for this many
      interactions (and again at the end of each next window while it does not), the run
      starts over: the next population is ``initial_structures`` copies of the initial
      structure with fresh weights (:func:`eantlang.evolution.exploration.restart_due`;
      the best controller found stays the run's result); 0: never (the thesis).  None:
      the task's choice (:data:`TASK_FIELDS`; the crawler 500, XOR 1,000), else 0.
    - ``stagnation_growth``: each restart without progress since multiplies the window by
      this (windows K, gK, g²K, ...: a fresh start has longer to beat the run's best); None:
      the task's choice (the crawler 2), else 1 (every window ``stagnation_trials``).
    """

    budget: int = 10_000
    strategy: str | None = None
    exploitation_generations: int | None = None
    mu: int = 2
    lam: int = 6
    recombination: str = "intermediate"
    optimise_outputs: bool | None = None
    sigma0: float | None = None
    eps0: float = 1e-3
    cmaes_popsize: int | None = None
    cmaes_sigma0: float | None = None
    initial_structures: int | None = None
    initial_bias: bool | None = None
    initial_weight_scale: float | None = None
    subnetwork_weight_scale: float = 8.0
    p_m: float | None = None
    p_crossover: float = 0.1
    offspring: int = 1
    max_structures: int | None = None
    protection_age: int = 1
    operation_weights: tuple[tuple[str, float], ...] | dict[str, float] | None = None
    force_mutation: bool | None = None
    restart_fraction: float = 0.0
    hidden_activation: str | None = None
    cmaes_runs: int = 1
    cmaes_carry: bool | None = None
    stagnation_trials: int | None = None
    stagnation_growth: float | None = None

    def __post_init__(self) -> None:
        _int(self, "budget", 1)
        if self.strategy is not None and self.strategy not in STRATEGIES:
            raise ConfigError(
                f"EvolutionConfig: expected strategy in {STRATEGIES} but got "
                f"strategy={self.strategy!r}"
            )
        if self.exploitation_generations is not None:
            _int(self, "exploitation_generations", 1)
        _int(self, "mu", 1)
        _int(self, "lam", 1)
        if self.mu > self.lam:
            raise ConfigError(
                f"EvolutionConfig: a (µ,λ)-ES needs mu <= lam but got mu={self.mu!r}, "
                f"lam={self.lam!r}"
            )
        if self.recombination not in _RECOMBINATIONS:
            raise ConfigError(
                f"EvolutionConfig: expected recombination in {_RECOMBINATIONS} but got "
                f"recombination={self.recombination!r}"
            )
        if self.optimise_outputs is not None and type(self.optimise_outputs) is not bool:
            raise ConfigError(
                f"EvolutionConfig: expected bool but got optimise_outputs={self.optimise_outputs!r}"
            )
        _positive(self, "sigma0", none=True)
        _positive(self, "eps0")
        if self.cmaes_popsize is not None:
            _int(self, "cmaes_popsize", 2)
        _positive(self, "cmaes_sigma0", none=True)
        if self.initial_structures is not None:
            _int(self, "initial_structures", 1)
        if self.initial_bias is not None and type(self.initial_bias) is not bool:
            raise ConfigError(
                f"EvolutionConfig: expected bool but got initial_bias={self.initial_bias!r}"
            )
        _positive(self, "initial_weight_scale", none=True)
        _positive(self, "subnetwork_weight_scale", zero=True)
        if self.p_m is not None:
            _probability(self, "p_m")
        _probability(self, "p_crossover")
        _int(self, "offspring", 1)
        if self.max_structures is not None:
            _int(self, "max_structures", 1)
        _int(self, "protection_age", 0)
        _operation_weights(self)
        if self.force_mutation is not None and type(self.force_mutation) is not bool:
            raise ConfigError(
                f"EvolutionConfig: expected bool but got force_mutation={self.force_mutation!r}"
            )
        _probability(self, "restart_fraction")
        if self.hidden_activation is not None:
            from ..model import ACTIVATIONS

            if self.hidden_activation not in ACTIVATIONS:
                raise ConfigError(
                    f"EvolutionConfig: expected hidden_activation in {ACTIVATIONS} or None "
                    f"but got hidden_activation={self.hidden_activation!r}"
                )
        _int(self, "cmaes_runs", 1)
        for name in ("sigma0", "cmaes_sigma0", "initial_weight_scale"):
            value = getattr(self, name)
            if value is not None and value > MAX_STEP_SIZE:
                raise ConfigError(
                    f"EvolutionConfig: expected {name} <= {MAX_STEP_SIZE:g} (a larger step "
                    f"size or weight overflows the first mutation) but got {name}={value!r}"
                )
        limit = population_limit(self.budget)
        for name in ("lam", "cmaes_popsize", "initial_structures", "offspring"):
            value = getattr(self, name)
            if value is not None and value > limit:
                raise ConfigError(
                    f"EvolutionConfig: expected {name} <= {limit:,} but got {name}={value!r} "
                    f"(one generation never needs more than the budget, {self.budget:,} "
                    f"interactions, or {SMALL_POPULATION} when that is less; and never more "
                    f"than {MAX_POPULATION:,}: each is a weight vector in memory)"
                )
        carry = self.cmaes_carry
        if carry is not None and (type(carry) is not bool or (carry and self.cmaes_runs > 1)):
            raise ConfigError(
                "EvolutionConfig: cmaes_carry is true or false, and true needs cmaes_runs 1 "
                f"(got cmaes_carry={self.cmaes_carry!r}, cmaes_runs={self.cmaes_runs!r})"
            )
        if self.stagnation_trials is not None:
            _int(self, "stagnation_trials", 0)
        g = self.stagnation_growth
        if g is not None and not (type(g) in (int, float) and 1 <= g < math.inf):
            raise ConfigError(
                f"EvolutionConfig: expected a number >= 1 but got stagnation_growth={g!r}"
            )

    @classmethod
    def preset(cls, name: str, **changes: Any) -> EvolutionConfig:
        """The configuration of the preset ``name`` of :data:`PRESETS` (``"default"``,
        ``"thesis"``), with ``changes`` over it."""
        if name not in PRESETS:
            raise ConfigError(
                f"EvolutionConfig: unknown preset {name!r}; expected one of {tuple(PRESETS)}"
            )
        return cls(**{**PRESETS[name], **changes})

    def for_task(self, task: Task, *, recorded: bool = False) -> EvolutionConfig:
        """This configuration with the task's choices filled in for the fields left None:
        those that depend on the scale of the task's weights (:func:`weight_scale`):
        ``sigma0`` and ``initial_weight_scale`` become half of it, ``cmaes_sigma0`` all of
        it; and those of :data:`TASK_FIELDS`, the task's ``evolution_defaults`` or else the
        engine's default.

        ``recorded``: the configuration is one a run recorded (its ``settings.json``), which
        holds every choice made when it started: a field of :data:`TASK_FIELDS` it leaves
        None or lacks takes the *engine's* default — what it meant when it was recorded,
        before tasks chose such fields (``operation_weights`` None: the uniform choice;
        ``stagnation_trials`` missing: no restarts; ``stagnation_growth`` missing: fixed
        windows) — so that a run started by an older
        eantlang resumes to the files it would have written."""
        changes: dict[str, Any] = {}
        chosen = {} if recorded else task_defaults(task)
        for name, engine in TASK_FIELDS.items():
            value = chosen.get(name, engine)
            if getattr(self, name) is None and value is not None:
                # (operation_weights None: the uniform choice, nothing to fill in)
                changes[name] = value
        if self.sigma0 is None or self.cmaes_sigma0 is None or self.initial_weight_scale is None:
            scale = weight_scale(task)
            for name, value in (
                ("sigma0", scale / 2),
                ("cmaes_sigma0", scale),
                ("initial_weight_scale", scale / 2),
            ):
                if getattr(self, name) is None and name not in changes:  # (not the task's)
                    changes[name] = value
        return self.replace(**changes) if changes else self

    def replace(self, **changes: Any) -> EvolutionConfig:
        """A copy with some fields changed (checked like the constructor's arguments)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a JSON-able dict (field order kept; ``operation_weights`` as a
        dict)."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if data["operation_weights"] is not None:
            data["operation_weights"] = dict(data["operation_weights"])
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EvolutionConfig:
        """The configuration of :meth:`to_dict`'s dict; unknown keys are an error."""
        if not isinstance(data, dict):
            raise ConfigError(f"EvolutionConfig: expected a dict but got {data!r}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ConfigError(f"EvolutionConfig: unknown parameter(s) {unknown}")
        try:
            return cls(**data)
        except TypeError as exc:
            raise ConfigError(f"EvolutionConfig: {exc}") from None


def weight_scale(task: Task) -> float:
    """The scale of the weights a task needs: its field ``weight_scale`` (default
    :data:`DEFAULT_WEIGHT_SCALE`, :class:`eantlang.tasks.base.Task`), checked.  The
    crawler's linear, clipped outputs need weights of several units
    (``examples/crawler_handmade.eant``: up to 30) and take 2; XOR's sigmoid neurons
    saturate — its minimal network, with weights growing, locks into three right answers of
    four — and take 1."""
    value = task.weight_scale
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value <= 0:
        raise ConfigError(
            f"EvolutionConfig: expected a finite number > 0 but got the task's "
            f"weight_scale={value!r}"
        )
    return float(value)


def task_defaults(task: Task) -> dict[str, Any]:
    """The task's choices of :data:`TASK_FIELDS` (its ``evolution_defaults``), checked:
    another field is an error naming it."""
    chosen = dict(task.evolution_defaults or {})
    unknown = sorted(set(chosen) - set(TASK_FIELDS))
    if unknown:
        raise ConfigError(
            f"EvolutionConfig: the task's evolution_defaults name {unknown}, which a task "
            f"cannot choose (expected fields of {tuple(TASK_FIELDS)})"
        )
    return chosen


def _int(cfg: EvolutionConfig, name: str, low: int) -> None:
    value = getattr(cfg, name)
    if type(value) is not int or value < low:
        raise ConfigError(f"EvolutionConfig: expected an int >= {low} but got {name}={value!r}")


def _positive(cfg: EvolutionConfig, name: str, *, none: bool = False, zero: bool = False) -> None:
    value = getattr(cfg, name)
    if none and value is None:
        return
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value < 0 or (value == 0 and not zero):
        raise ConfigError(
            f"EvolutionConfig: expected a finite number {'>=' if zero else '>'} 0 but got "
            f"{name}={value!r}"
        )


def _operation_weights(cfg: EvolutionConfig) -> None:
    """Check ``operation_weights`` and store it as a tuple of (name, weight) pairs (so that
    the configuration stays hashable and compares equal however it was given)."""
    value = cfg.operation_weights
    if value is None:
        return

    if isinstance(value, (tuple, list)) and all(
        isinstance(p, (tuple, list)) and len(p) == 2 for p in value
    ):
        pairs = [tuple(p) for p in value]
        if len({k for k, _ in pairs}) != len(pairs):
            raise ConfigError(
                f"EvolutionConfig: a name repeats in operation_weights={value!r}"
            )
        value = dict(pairs)
    try:
        check_weights("EvolutionConfig", value)
    except OperatorError as exc:
        raise ConfigError(str(exc).replace("weights=", "operation_weights=")) from None
    normalised = tuple((str(k), float(w)) for k, w in value.items())
    object.__setattr__(cfg, "operation_weights", normalised)


#: Named configurations (:meth:`EvolutionConfig.preset`, ``eant evolve --preset``,
#: ``bench/evolve.py --preset``): each a dict of fields over the defaults.
#: ``"thesis"`` is Kassahun's algorithm as written (thesis §5.3.3–5.3.6; EANT2 for
#: CMA-ES): the three structural operations at 1/3 each, ``p_m = 0.1`` (the thesis:
#: "usually 0.05–0.1"; its upper end), no forced mutation, everything new starting at
#: weight 0 (new jumpers already do; a new sub-network's input weights too), the ES (with
#: ``strategy="cmaes"``: a fresh CMA-ES each phase, three runs per structure, EANT2's
#: several).  The thesis gives no µ, λ, N or M: those, and every other field, keep the
#: defaults (a task's choices where it makes them, the CMA-ES population too).
PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "thesis": {
        "operation_weights": dict(THESIS_WEIGHTS),
        "p_m": 0.1,
        "force_mutation": False,
        "subnetwork_weight_scale": 0.0,
        "restart_fraction": 0.0,
        "hidden_activation": None,
        **{"strategy": "es", "cmaes_carry": False, "cmaes_popsize": None, "cmaes_runs": 3},
        "stagnation_trials": 0,
    },
}


def _probability(cfg: EvolutionConfig, name: str) -> None:
    value = getattr(cfg, name)
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not ok or not 0.0 <= value <= 1.0:
        raise ConfigError(
            f"EvolutionConfig: expected a probability in [0, 1] but got {name}={value!r}"
        )
