"""The parameters of an EANT run: one frozen :class:`EvolutionConfig` made of a group per
concern — :class:`Stopping`, :class:`Exploitation`, :class:`Exploration`,
:class:`Restarts` — and each registered strategy's own parameters, defined in its module
(:data:`eantlang.evolution.strategies.REGISTRY`, the one list of their names); every field
declares its check (:func:`eantlang.evolution.checks.param`).

EANT has two time-scales (Kassahun's thesis §5.3.5–5.3.6, seed paper section 2):
*exploitation* optimises the weights of every structure by an evolution strategy for
``exploitation_generations`` generations; *exploration* then selects structures and makes
structurally mutated (and crossed-over) offspring.  The thesis gives no values for µ, λ, N or
the protection age M; the defaults were tuned with ``bench/evolve.py`` on seeds other than
those reported in ``docs/evolution.md``, which lists them beside the literature's.

A configuration is flat to its users: ``EvolutionConfig(budget=2000, lam=10)`` sets fields of
any group, ``config.lam`` reads one, ``config.replace(budget=3000)`` changes one, and
``to_dict`` (``settings.json``, a run file's ``[evolution]``) holds every field by its name.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..limits import MAX_POPULATION, MAX_STEP_SIZE, SMALL_POPULATION, population_limit
from ..model import ACTIVATIONS
from ..operators import OperatorError
from ..operators.structural import THESIS_WEIGHTS, check_weights
from ..tasks.base import DEFAULT_WEIGHT_SCALE
from .checks import (
    NO_TASK,
    STEP_BOUND,
    ConfigError,
    Flag,
    Int,
    Number,
    OneOf,
    Probability,
    check_fields,
    fail,
    param,
)
from .strategies import REGISTRY

__all__ = [
    "DEFAULT_WEIGHT_SCALE",
    "FIELDS",
    "PRESETS",
    "STRATEGIES",
    "TASK_FIELDS",
    "ConfigError",
    "EvolutionConfig",
    "Exploitation",
    "Exploration",
    "Restarts",
    "Stopping",
    "weight_scale",
]

if TYPE_CHECKING:
    from ..tasks.base import Task


def _operation_weights(name: str, value: Any) -> tuple[tuple[str, float], ...]:
    """Check ``operation_weights`` and give it as a tuple of (name, weight) pairs (so that
    the configuration stays hashable and compares equal however it was given)."""
    if isinstance(value, (tuple, list)) and all(
        isinstance(p, (tuple, list)) and len(p) == 2 for p in value
    ):
        pairs = [tuple(p) for p in value]
        if len({k for k, _ in pairs}) != len(pairs):
            raise fail(f"a name repeats in {name}={value!r}")
        value = dict(pairs)
    try:
        check_weights("EvolutionConfig", value)
    except OperatorError as exc:
        message = str(exc).removeprefix("EvolutionConfig: ").replace("weights=", f"{name}=")
        raise fail(message if f"{name}=" in message else f"{name}: {message}") from None
    return tuple((str(k), float(w)) for k, w in value.items())


@dataclass(frozen=True, slots=True)
class Stopping:
    """When a run ends.

    - ``budget``: interactions (trials, episodes) the run may spend; 10,000 as GA-IS needed.
    - ``keep_going``: evolve past the task's target to the budget instead of stopping at the
      first solving trial (``settings.json`` holds it only when true).
    """

    budget: int = param(10_000, Int(1))
    keep_going: bool = param(False, Flag())

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True, slots=True)
class Exploitation:
    """The weights' time-scale.

    - ``strategy``: a name of :data:`~eantlang.evolution.strategies.REGISTRY`: ``"es"``
      (self-adaptive (µ,λ)-ES, EANT) or ``"cmaes"`` (CMA-ES, EANT2); None: the task's
      choice (the double pole's CMA-ES), else ``"es"``.
    - ``exploitation_generations``: strategy generations per structure and exploration step
      (N; None: the task's choice, else 2 — :data:`TASK_FIELDS`).
    - ``optimise_outputs``: also optimise the output neurons' own weights (EANT2 leaves
      them at 1: they only scale the outputs); None leaves it to the task (its field
      ``optimise_outputs``, default True; XOR: False, so that its output stays in (0, 1)).
    """

    strategy: str | None = param(None, OneOf(lambda: tuple(REGISTRY)), task="es")
    exploitation_generations: int | None = param(None, Int(1), task=2)
    optimise_outputs: bool | None = param(None, Flag())

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True, slots=True)
class Exploration:
    """The structures' time-scale (thesis §5.3.3, §5.3.5).

    - ``initial_structures``: copies of the initial structure (figure 9(a): one neuron per
      output reading every input) with independent random weights (None: the task's, or 3).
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
    """

    initial_structures: int | None = param(None, Int(1), generation=True, task=3)
    initial_bias: bool | None = param(None, Flag())
    initial_weight_scale: float | None = param(
        None, Number(high=MAX_STEP_SIZE, why=STEP_BOUND), scale=0.5
    )
    subnetwork_weight_scale: float = param(8.0, Number(low_open=False))
    p_m: float | None = param(None, Probability(), task=0.05)
    p_crossover: float = param(0.1, Probability())
    offspring: int = param(1, Int(1), generation=True)
    max_structures: int | None = param(None, Int(1), task=6)
    protection_age: int = param(1, Int(0))
    operation_weights: tuple[tuple[str, float], ...] | dict[str, float] | None = param(  # noqa: RUF009 (a Field)
        None, _operation_weights, task=None
    )
    force_mutation: bool | None = param(None, Flag(), task=True)
    restart_fraction: float = param(0.0, Probability())
    hidden_activation: str | None = param(None, OneOf(ACTIVATIONS))

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True, slots=True)
class Restarts:
    """Starting over when a run stagnates.

    - ``stagnation_trials``: when the best fitness of the run has not risen for this many
      interactions (and again at the end of each next window while it does not), the run
      starts over: the next population is ``initial_structures`` copies of the initial
      structure with fresh weights (:func:`eantlang.evolution.exploration.restart_due`;
      the best controller found stays the run's result); 0: never (the thesis).  None:
      the task's choice (:data:`TASK_FIELDS`; the crawler 500, XOR 1,000), else 0.
    - ``stagnation_growth``: each restart without progress since multiplies the window by
      this (windows K, gK, g²K, ...: a fresh start has longer to beat the run's best); None:
      the task's choice (the crawler 2), else 1 (every window ``stagnation_trials``).
    - ``keep_going``: evolve past the target to the budget (in ``to_dict`` only when true).
    """

    stagnation_trials: int | None = param(None, Int(0), task=0)
    stagnation_growth: float | None = param(None, Number(1.0, low_open=False), task=1.0)

    def __post_init__(self) -> None:
        check_fields(self)


#: The concerns' groups by attribute; then each registered strategy's own parameters, in
#: the registry's order (the attribute ``strategies``, :meth:`EvolutionConfig.parameters`).
_CONCERNS: dict[str, type] = {
    "stopping": Stopping,
    "exploitation": Exploitation,
    "exploration": Exploration,
    "restarts": Restarts,
}
_GROUPS: dict[str, type] = {
    **_CONCERNS,
    **{name: cls.parameters for name, cls in REGISTRY.items()},
}

#: The order of the fields in ``settings.json`` and run files, as recorded since the first
#: version (a field of a new group goes after them, in its group's order).
_RECORDED_ORDER = (
    "budget", "keep_going", "strategy", "exploitation_generations", "mu", "lam",
    "recombination", "optimise_outputs", "sigma0", "eps0", "cmaes_popsize", "cmaes_sigma0",
    "initial_structures", "initial_bias", "initial_weight_scale", "subnetwork_weight_scale",
    "p_m", "p_crossover", "offspring", "max_structures", "protection_age",
    "operation_weights", "force_mutation", "restart_fraction", "hidden_activation",
    "cmaes_runs", "cmaes_carry", "stagnation_trials", "stagnation_growth",
)  # fmt: skip


def _fields() -> dict[str, tuple[str, dataclasses.Field]]:
    found = {f.name: (attr, f) for attr, cls in _GROUPS.items() for f in dataclasses.fields(cls)}
    order = [n for n in _RECORDED_ORDER if n in found]
    order += [n for n in found if n not in order]
    return {n: found[n] for n in order}


#: Every field of a configuration by its flat name: (its group: a concern's attribute or a
#: strategy's name, the field).
FIELDS: dict[str, tuple[str, dataclasses.Field]] = _fields()

#: The fields a task may choose: left None in a configuration, they take the task's value
#: (its mapping ``evolution_defaults``, :class:`eantlang.tasks.base.Task`) or else the
#: engine's default given here (:meth:`EvolutionConfig.for_task`).
TASK_FIELDS: dict[str, Any] = {
    n: f.metadata["task"] for n, (_, f) in FIELDS.items() if f.metadata["task"] is not NO_TASK
}

#: The strategies' names: :data:`eantlang.evolution.strategies.REGISTRY`'s.
STRATEGIES: tuple[str, ...] = tuple(REGISTRY)


@dataclass(frozen=True, slots=True, init=False, repr=False)
class EvolutionConfig:
    """Every parameter of an EANT run (frozen; see ``docs/evolution.md`` for the table): a
    group per concern (:class:`Stopping`, :class:`Exploitation`, :class:`Exploration`,
    :class:`Restarts`) and ``strategies``, each registered strategy's parameters), built
    from flat keywords, ``EvolutionConfig(budget=2000, lam=10)``, whose fields are read flat,
    ``config.lam``.  Every field's value is checked by its declared check; across groups, a
    generation's sizes are bounded by the budget."""

    stopping: Stopping
    exploitation: Exploitation
    exploration: Exploration
    restarts: Restarts
    strategies: tuple[Any, ...]

    def __init__(self, **fields: Any) -> None:
        unknown = [n for n in fields if n not in FIELDS]
        if unknown:
            raise TypeError(f"EvolutionConfig() got an unexpected keyword argument {unknown[0]!r}")
        groups = {}
        for key, cls in _GROUPS.items():
            groups[key] = cls(**{n: v for n, v in fields.items() if FIELDS[n][0] == key})
        for attr in _CONCERNS:
            object.__setattr__(self, attr, groups.pop(attr))
        object.__setattr__(self, "strategies", tuple(groups.values()))
        limit = population_limit(self.budget)
        for name, (_, f) in FIELDS.items():
            value = getattr(self, name)
            if f.metadata["generation"] and value is not None and value > limit:
                raise fail(
                    f"expected {name} <= {limit:,} but got {name}={value!r} "
                    f"(one generation never needs more than the budget, {self.budget:,} "
                    f"interactions, or {SMALL_POPULATION} when that is less; and never more "
                    f"than {MAX_POPULATION:,}: each is a weight vector in memory)"
                )

    def __repr__(self) -> str:
        return f"EvolutionConfig({', '.join(f'{n}={getattr(self, n)!r}' for n in FIELDS)})"

    def parameters(self, strategy: str) -> Any:
        """The parameters of the strategy named ``strategy`` (its ``parameters`` dataclass)."""
        return self.strategies[_STRATEGY_INDEX[strategy]]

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
        those that depend on the scale of the task's weights (:func:`weight_scale`; a field
        declared with a ``scale`` takes that multiple of it: ``sigma0`` and
        ``initial_weight_scale`` half of it, ``cmaes_sigma0`` all of it); and those of
        :data:`TASK_FIELDS`, the task's ``evolution_defaults`` or else the engine's default.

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
        scaled = {
            name: f.metadata["scale"]
            for name, (_, f) in FIELDS.items()
            if f.metadata["scale"] is not None and getattr(self, name) is None
            and name not in changes  # (the task chose it)
        }
        if scaled:
            scale = weight_scale(task)
            changes.update({name: scale * k for name, k in scaled.items()})
        return self.replace(**changes) if changes else self

    def replace(self, **changes: Any) -> EvolutionConfig:
        """A copy with some fields changed (checked like the constructor's arguments)."""
        return EvolutionConfig(**{**{n: getattr(self, n) for n in FIELDS}, **changes})

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a JSON-able dict by flat name (in :data:`FIELDS`' order;
        ``operation_weights`` as a dict; ``keep_going`` only when true, so that the files of
        a run that stops at its target keep their bytes)."""
        data = {n: getattr(self, n) for n in FIELDS}
        if data["operation_weights"] is not None:
            data["operation_weights"] = dict(data["operation_weights"])
        if not data["keep_going"]:
            del data["keep_going"]
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EvolutionConfig:
        """The configuration of :meth:`to_dict`'s dict; unknown keys are an error."""
        if not isinstance(data, dict):
            raise ConfigError(f"EvolutionConfig: expected a dict but got {data!r}")
        unknown = sorted(set(data) - set(FIELDS))
        if unknown:
            raise ConfigError(f"EvolutionConfig: unknown parameter(s) {unknown}")
        return cls(**data)


_STRATEGY_INDEX = {name: k for k, name in enumerate(REGISTRY)}


def _flat(group: str, name: str) -> property:
    if group in _CONCERNS:

        def get(self: EvolutionConfig) -> Any:
            return getattr(getattr(self, group), name)

        return property(get, doc=f"``{group}.{name}``")
    k = _STRATEGY_INDEX[group]

    def get_own(self: EvolutionConfig) -> Any:
        return getattr(self.strategies[k], name)

    return property(get_own, doc=f"``parameters({group!r}).{name}``")


def _frozen(self: EvolutionConfig, name: str, value: Any = None) -> None:
    raise dataclasses.FrozenInstanceError(f"cannot assign to field {name!r}")


for _name, (_attr, _) in FIELDS.items():
    setattr(EvolutionConfig, _name, _flat(_attr, _name))
del _name, _attr
EvolutionConfig.__setattr__ = _frozen  # type: ignore[method-assign, assignment]
EvolutionConfig.__delattr__ = _frozen  # type: ignore[method-assign, assignment]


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


#: Named configurations (:meth:`EvolutionConfig.preset`, ``eant evolve --preset``,
#: ``bench/evolve.py --preset``): each a dict of fields over the defaults.  ``"thesis"`` is
#: Kassahun's algorithm as written (thesis §5.3.3–5.3.6; EANT2 for CMA-ES): the three
#: structural operations at 1/3 each, ``p_m = 0.1`` (the thesis: "usually 0.05–0.1"; its
#: upper end), no forced mutation, everything new starting at weight 0 (new jumpers already
#: do; a new sub-network's input weights too), the ES (with ``strategy="cmaes"``: a fresh
#: CMA-ES each phase, three runs per structure, EANT2's several).  The thesis gives no µ,
#: λ, N or M: those, and every other field, keep the defaults (a task's choices where it
#: makes them, the CMA-ES population too).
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
