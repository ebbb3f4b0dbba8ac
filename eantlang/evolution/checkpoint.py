"""The run directory: its settings and its checkpoint, in versioned text and JSON.

A run directory holds, first of all, ``settings.json`` (written before any work is done):

    {"format": "eantlang-run", "version": 1, "task": "crawler",
     "task_options": {...}, "seed": 3, "config": {... EvolutionConfig ...}}

and, on a schedule of exploration generations (thesis §5.3.6: the large time-scale;
:class:`~eantlang.evolution.observers.CheckpointWriter`), ``checkpoint.json``, replaced
atomically (:mod:`eantlang.fileio`: temporary file, fsync, rename):

    {"format": "eantlang-checkpoint", "version": 1, "task": ..., "seed": ...,
     "generation": next generation to run, "interactions": trials spent,
     "finished": bool, "solved": bool, "next_id": the IdSource's next id,
     "next_species": the next structure id, "rng": the exploration RNG's
     bit_generator.state, "population": [{"id", "born", "fitness", "sigmas",
     "genome": eantlang text[, "carried": a carried CMA-ES' start and log]}],
     "best": {"fitness", "genome"} or null,
     "history": [[generation, interactions, best_fitness, structures, mean_size,
     best_size, mean_fitness, median_fitness, std_fitness, evaluations, genes], ...]}

(a checkpoint of an older eantlang has history rows of the six first columns).

:class:`RunState` is what a run carries from one exploration generation to the next, and
its :meth:`RunState.to_json`/:meth:`RunState.from_json` are the checkpoint's content.
Genomes are eantlang text (:func:`eantlang.dumps`), which reads back exactly; numbers are
JSON numbers (Python writes the shortest repr of a float, which also reads back exactly);
NaN fitness is ``null``.  No pickle: a checkpoint is a plain document, safe to read.
Anything else — a file that is not JSON, another format or version, missing or ill-typed
fields, a checkpoint of another task or seed — raises :class:`CheckpointError`.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigurationError, EantError
from ..fileio import atomic_write
from ..limits import MAX_STEP_SIZE
from ..model import Genome
from .documents import (
    FORMAT_VERSION,
    CheckpointError,
    digest,
    loads_json,
    read_document,
    read_json_text,
    settings_fields,
)
from .records import (
    GenerationRecord,
    ProgressScan,
    Species,
    nan_to_none,
    none_to_nan,
)

__all__ = [
    "CHECKPOINT",
    "FORMAT_VERSION",
    "SETTINGS",
    "CheckpointError",
    "RunState",
    "digest",
    "read_checkpoint",
    "read_settings",
    "write_checkpoint",
    "write_settings",
]

SETTINGS = "settings.json"
CHECKPOINT = "checkpoint.json"
_RUN_FORMAT = "eantlang-run"
_CHECKPOINT_FORMAT = "eantlang-checkpoint"


def _dump(data: dict[str, Any]) -> str:
    return json.dumps(data, indent=1, allow_nan=False) + "\n"


def write_settings(
    directory: str | os.PathLike[str], settings: dict[str, Any], *, exclusive: bool = False
) -> None:
    """Write ``settings.json`` (format, version and digest added) into ``directory``;
    ``exclusive``: only if there is none yet (``FileExistsError`` otherwise)."""
    data = {"format": _RUN_FORMAT, "version": FORMAT_VERSION, **settings}
    data["digest"] = digest(data)
    atomic_write(Path(directory) / SETTINGS, _dump(data), exclusive=exclusive)


def read_settings(directory: str | os.PathLike[str]) -> dict[str, Any]:
    """The settings of a run directory, checked for the fields a run needs and against
    their digest (an edited ``settings.json`` is refused, naming the field when the
    checkpoint can tell)."""
    path = Path(directory) / SETTINGS
    if not Path(directory).is_dir():
        raise CheckpointError(f"{directory}: no such run directory")
    data = read_document(path, _RUN_FORMAT)
    checks = {
        "task": str,
        "task_options": dict,
        "seed": int,
        "config": dict,
    }
    for key, kind in checks.items():
        if not isinstance(data.get(key), kind) or isinstance(data.get(key), bool):
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not {kind.__name__})")
    from .config import ConfigError, EvolutionConfig

    try:  # the schema's checks first, naming the field (budget "abc", NaN, 1e400)
        EvolutionConfig.from_dict(data["config"])
    except ConfigError as exc:
        raise CheckpointError(f"{path}: corrupt settings: {exc}") from None
    if data.get("digest") != digest(data):
        changed = _changed_field(Path(directory), data)
        what = f"field {changed!r} was changed" if changed else "its content was changed"
        raise CheckpointError(
            f"{path}: edited or corrupt ({what}: it does not match the digest it was written "
            "with); a run resumes only under the settings it started with"
        )
    return data


def _changed_field(directory: Path, settings: dict[str, Any]) -> str | None:
    """The first settings field whose digest differs from the checkpoint's record of it."""
    try:
        recorded = loads_json(read_json_text(directory / CHECKPOINT))["settings"]
        now = settings_fields(settings)
        keys = list(dict.fromkeys([*recorded, *now]))
        return next((k for k in keys if recorded.get(k) != now.get(k)), None)
    except (OSError, ValueError, KeyError, TypeError, RecursionError, AttributeError):
        return None


def write_checkpoint(
    directory: str | os.PathLike[str],
    state: dict[str, Any],
    settings: dict[str, Any],
    *,
    fields: dict[str, str] | None = None,
) -> None:
    """Write ``checkpoint.json`` atomically (format and version added, the digests of the
    ``settings`` it was written under — ``fields``, when :func:`settings_fields` gave them
    already — and its own digest last)."""
    data = {"format": _CHECKPOINT_FORMAT, "version": FORMAT_VERSION, **state}
    data["settings"] = settings_fields(settings) if fields is None else fields
    data["digest"] = digest(data)
    atomic_write(Path(directory) / CHECKPOINT, _dump(data))


def read_checkpoint(
    directory: str | os.PathLike[str],
    *,
    task: str,
    seed: int,
    settings: dict[str, Any] | None = None,
) -> dict[str, Any] | None:
    """The checkpoint of a run directory (None when the run has none yet).

    The document's shape is checked here, then its digest, then (with ``settings``) that it
    was written under these settings; decoding genomes and checking every value is
    :meth:`RunState.from_json`'s.  ``task`` and ``seed`` must match.
    """
    path = Path(directory) / CHECKPOINT
    if not path.exists():
        return None
    data = read_document(path, _CHECKPOINT_FORMAT)
    ints = ("generation", "interactions", "next_id", "next_species")
    for key in ints:
        if type(data.get(key)) is not int or data[key] < 0:
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not an int >= 0)")
    for key in ("finished", "solved"):
        if type(data.get(key)) is not bool:
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not true/false)")
    for key in ("population", "history"):
        if not isinstance(data.get(key), list):
            raise CheckpointError(f"{path}: corrupt (field {key!r} missing or not a list)")
    if not isinstance(data.get("rng"), dict):
        raise CheckpointError(f"{path}: corrupt (field 'rng' missing or not an object)")
    if data.get("task") != task or data.get("seed") != seed:
        raise CheckpointError(
            f"{path}: belongs to another run (task {data.get('task')!r}, seed "
            f"{data.get('seed')!r}; the settings say task {task!r}, seed {seed!r})"
        )
    if data.get("digest") != digest(data):
        raise CheckpointError(
            f"{path}: corrupt checkpoint (edited: its content does not match its digest)"
        )
    if settings is not None:
        recorded = data.get("settings")
        now = settings_fields(settings)
        if not isinstance(recorded, dict):
            raise CheckpointError(f"{path}: corrupt (field 'settings' missing or not an object)")
        for key in dict.fromkeys([*recorded, *now]):
            if recorded.get(key) != now.get(key):
                raise CheckpointError(
                    f"{path}: written under other settings ({key!r} differs from "
                    f"{SETTINGS}'s); resume only under the settings the run started with"
                )
    return data


class RunState:
    """Everything a run carries from one exploration generation to the next."""

    def __init__(self, task: str, seed: int) -> None:
        self.task = task
        self.seed = seed
        self.generation = 0
        self.interactions = 0
        self.population: list[Species] = []
        self.rng: np.random.Generator = np.random.default_rng(0)
        self.next_id = 0
        self.next_species = 0
        self.history: list[GenerationRecord] = []
        self.best: Genome | None = None
        self.best_fitness = math.nan
        self.solved = False
        self.finished = False
        # restart_due's reading of the history (not checkpointed: rebuilt from it).
        self.progress = ProgressScan()
        # A frozen copy's length of the history it shares (None: all of it), and the state
        # of the generator it was made with (None: its own generator's).
        self._rows: int | None = None
        self._rng_state: dict[str, Any] | None = None
        #: A finished run's state that a run with a larger budget also passes through (the
        #: start of the generation the budget cut short, or where a stop was asked), from
        #: which ``resume(budget=...)`` continues it; None: none (a solved run).
        self.before: dict[str, Any] | None = None
        #: The interactions up to the first solving trial of a run that goes on past it
        #: (``keep_going``); None otherwise (a run that stops there: ``interactions``).
        self.solved_interactions: int | None = None

    def frozen(self) -> RunState:
        """This state as it is now, kept for a checkpoint written later at little cost: the
        history shared (it only grows; the copy keeps its length), the generator's state,
        the step sizes and the carried CMA-ES' logs copied (a phase run in this process
        extends a log in place); the genomes and fitness are immutable."""
        from .strategies.carried import CarriedCMAES

        st = object.__new__(RunState)  # no generator of its own to make: it keeps a state
        st.__dict__.update(self.__dict__)
        st._rng_state = self.rng.bit_generator.state  # a new dict, JSON-ready
        st._rows = len(self.history)
        st.population = [
            Species(
                sp.id,
                sp.genome,
                sp.sigmas.copy(),
                sp.fitness,
                sp.born,
                None
                if sp.carried is None
                else CarriedCMAES(
                    sp.carried.x0, sp.carried.sigma0, sp.carried.popsize, list(sp.carried.phases)
                ),
            )
            for sp in self.population
        ]
        return st

    def to_json(self) -> dict[str, Any]:
        """The content of ``checkpoint.json`` (without format and version)."""
        from ..language.printer import dumps

        history = self.history if self._rows is None else self.history[: self._rows]
        return {
            "task": self.task,
            "seed": self.seed,
            "generation": self.generation,
            "interactions": self.interactions,
            "finished": self.finished,
            "solved": self.solved,
            "next_id": self.next_id,
            "next_species": self.next_species,
            "rng": self.rng.bit_generator.state if self._rng_state is None else self._rng_state,
            "population": [
                {
                    "id": sp.id,
                    "born": sp.born,
                    "fitness": nan_to_none(sp.fitness),
                    "sigmas": [float(x) for x in sp.sigmas],
                    "genome": dumps([sp.genome]),
                }
                | ({} if sp.carried is None else {"carried": sp.carried.to_json()})
                for sp in self.population
            ],
            "best": None
            if self.best is None
            else {"fitness": nan_to_none(self.best_fitness), "genome": dumps([self.best])},
            "history": [r.row() for r in history],
        } | ({} if self.before is None else {"before": self.before}) | (
            {}
            if self.solved_interactions is None
            else {"solved_interactions": self.solved_interactions}
        )

    @classmethod
    def from_json(
        cls, data: dict[str, Any], where: str, *, fitness_bound: float = math.inf,
        keep_going: bool = False,
    ) -> RunState:
        """The state of a checkpoint document (as :func:`read_checkpoint` returns it);
        anything ill-formed raises :class:`CheckpointError` naming ``where``, a fitness
        above ``fitness_bound`` (the task's :attr:`~eantlang.tasks.base.Task.fitness_bound`:
        no trial of the task gives it) among them, naming its field."""
        from ..language.parser import loads
        from ..language.validate import validate

        def genome(text: Any) -> Genome:
            if not isinstance(text, str):
                raise TypeError("a genome is not text")
            (g,) = loads(text)
            validate(g)
            return g

        st = cls(data["task"], data["seed"])
        try:
            st.generation = data["generation"]
            st.interactions = data["interactions"]
            st.finished = data["finished"]
            st.solved = data["solved"]
            st.next_id = data["next_id"]
            st.next_species = data["next_species"]
            bg = np.random.PCG64()
            bg.state = data["rng"]
            st.rng = np.random.Generator(bg)
            for item in data["population"]:
                g = genome(item["genome"])
                sigmas = np.array([none_to_nan(x) for x in item["sigmas"]], dtype=np.float64)
                if sigmas.shape != (len(g),) or not np.all(sigmas > 0):
                    raise ValueError("step sizes do not fit the genome")
                if type(item["id"]) is not int or type(item["born"]) is not int:
                    raise TypeError("id and born must be ints")
                carried = None
                if "carried" in item:  # a carried CMA-ES (cmaes_carry)
                    from .strategies.carried import CarriedCMAES

                    carried = CarriedCMAES.from_json(item["carried"])
                fitness = none_to_nan(item["fitness"])
                st.population.append(Species(item["id"], g, sigmas, fitness, item["born"], carried))
            if "before" in data:
                if not isinstance(data["before"], dict):
                    raise TypeError("before is not an object")
                st.before = data["before"]
            if "solved_interactions" in data:
                at = data["solved_interactions"]
                if type(at) is not int or not 0 < at <= st.interactions or not st.solved:
                    raise ValueError("solved_interactions is out of range")
                st.solved_interactions = at
            if data.get("best") is not None:
                st.best = genome(data["best"]["genome"])
                st.best_fitness = none_to_nan(data["best"]["fitness"])
            for row in data["history"]:  # an older run's rows have six columns
                if not isinstance(row, list):
                    raise ValueError("a history row is not a list")
                st.history.append(GenerationRecord.from_row(row))
            st._check(keep_going)
            st._check_fitness(fitness_bound)
        except ConfigurationError:
            raise  # a broken installation, not a corrupt checkpoint
        except (KeyError, TypeError, ValueError, OverflowError, EantError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise CheckpointError(f"{where}: corrupt checkpoint ({first})") from None
        if not st.population and not st.finished:
            raise CheckpointError(f"{where}: corrupt checkpoint (empty population)")
        return st

    def _check_fitness(self, bound: float) -> None:
        """No recorded fitness above ``bound`` (ValueError naming the field)."""
        fields = [(f"population[{k}].fitness", sp.fitness) for k, sp in enumerate(self.population)]
        fields.append(("best.fitness", self.best_fitness))
        for j, name in ((2, "best_fitness"), (6, "mean_fitness"), (7, "median_fitness")):
            fields += [(f"history[{k}][{j}]", getattr(r, name)) for k, r in enumerate(self.history)]
        for field, value in fields:
            if value > bound:  # NaN compares False: the worst fitness, always possible
                raise ValueError(
                    f"field {field!r} is {value!r}, above {bound!r}, the largest fitness a "
                    f"trial of task {self.task!r} gives"
                )

    def _check(self, keep_going: bool = False) -> None:
        """Every value in its range and consistent with the others (ValueError naming the
        field): what an uninterrupted run can have written."""

        def finite_or_nan(x: float, field: str) -> None:
            if math.isinf(x):
                raise ValueError(f"{field} is infinite")

        if self.generation != len(self.history):
            raise ValueError("generation does not match the history's length")
        last = 0
        for k, rec in enumerate(self.history):
            if rec.generation != k or rec.interactions < last or rec.structures < 1:
                raise ValueError(f"history row {k} is out of order or out of range")
            if not math.isfinite(rec.mean_size) or rec.mean_size <= 0 or rec.best_size < 1:
                raise ValueError(f"history row {k} has a bad size")
            for name in ("best_fitness", "mean_fitness", "median_fitness", "std_fitness"):
                finite_or_nan(getattr(rec, name), f"history row {k}'s {name}")
            spent, genes = rec.evaluations, rec.genes
            # A trial of several episodes (gym) spends as many interactions.
            if (spent is not None and not 0 <= spent <= rec.interactions - last) or (
                genes is not None and genes < rec.structures
            ):
                raise ValueError(f"history row {k} has a bad count of evaluations or genes")
            last = rec.interactions
        if self.history and self.interactions != last:
            raise ValueError("interactions do not match the history")
        ids = [sp.id for sp in self.population]
        if len(set(ids)) != len(ids):
            raise ValueError("a species id repeats")
        for sp in self.population:
            if not 0 <= sp.id < self.next_species or not 0 <= sp.born <= self.generation:
                raise ValueError(f"species {sp.id} has an id or birth out of range")
            if not np.all(np.isfinite(sp.sigmas)) or np.any(sp.sigmas > MAX_STEP_SIZE):
                raise ValueError(
                    f"species {sp.id} has step sizes that are not finite or above "
                    f"{MAX_STEP_SIZE:g}"
                )
            finite_or_nan(sp.fitness, f"species {sp.id}'s fitness")
        finite_or_nan(self.best_fitness, "best fitness")
        if self.solved and not self.finished and not keep_going:  # keep_going: it goes on
            raise ValueError("solved but not finished")
        if self.generation and self.best is None:
            raise ValueError("no best controller after a generation")
